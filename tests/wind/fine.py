"""Fine integrations of the unicycle in wind for the tests, written from the model alone (docs/wind.md, section 1).

They share no code with avoidd.wind's closed forms or with the simulator's plant: classical Runge-Kutta
on the raw equations, with many more steps than anything avoidd does.
"""

from __future__ import annotations

import math
from collections.abc import Callable

Wind = Callable[[float], tuple[float, float]]  # t -> (W_east, W_north)


def air_mass_flight(
    x: float,
    y: float,
    heading: float,
    rate: Callable[[float], float],
    wind: Wind,
    u: float,
    t0: float,
    t1: float,
    n: int,
) -> tuple[float, float, float]:
    """dp/dt = U e(theta) + W(t), dtheta/dt = omega(t): (x, y, heading) at t1."""
    h = (t1 - t0) / n

    def f(t: float, th: float) -> tuple[float, float, float]:
        wx, wy = wind(t)
        return u * math.cos(th) + wx, u * math.sin(th) + wy, rate(t)

    return _rk4(f, x, y, heading, t0, h, n)


def ground_speed(course: float, wx: float, wy: float, u: float) -> float:
    """|V| such that V e(chi) - W has length U, V > 0: from |V e(chi) - W|^2 = U^2."""
    along = wx * math.cos(course) + wy * math.sin(course)
    w2 = wx * wx + wy * wy
    return along + math.sqrt(along * along - w2 + u * u)


def track_flight(
    x: float,
    y: float,
    course: float,
    curvature: Callable[[float], float],
    wind: Wind,
    u: float,
    t0: float,
    t1: float,
    n: int,
) -> tuple[float, float, float]:
    """The track held exactly (assumption A3): dchi/dt = kappa(t) V, dp/dt = V e(chi), V from the wind triangle."""
    h = (t1 - t0) / n

    def f(t: float, chi: float) -> tuple[float, float, float]:
        v = ground_speed(chi, *wind(t), u)
        return v * math.cos(chi), v * math.sin(chi), curvature(t) * v

    return _rk4(f, x, y, course, t0, h, n)


def schedule(active: float, pending: tuple[tuple[float, float], ...]) -> Callable[[float], float]:
    """omega(t) of a delay line: `active` until the first effect time, then each pending rate."""

    def at(t: float) -> float:
        w = active
        for t_eff, omega in pending:
            if t >= t_eff:
                w = omega
        return w

    return at


def breaks(t0: float, t1: float, pending: tuple[tuple[float, float], ...]) -> list[float]:
    """[t0, the effect times inside (t0, t1), t1]: integrate piece by piece so no RK step straddles a switch."""
    return [t0] + [t for t, _ in pending if t0 < t < t1] + [t1]


def _rk4(
    f: Callable[[float, float], tuple[float, float, float]], x: float, y: float, angle: float, t0: float, h: float,
    n: int,
) -> tuple[float, float, float]:  # fmt: skip
    """n classical Runge-Kutta steps of h of (x, y, angle)' = f(t, angle), from t0."""
    t = t0
    for _ in range(n):
        a = f(t, angle)
        b = f(t + h / 2, angle + h / 2 * a[2])
        c = f(t + h / 2, angle + h / 2 * b[2])
        d = f(t + h, angle + h * c[2])
        x += h / 6 * (a[0] + 2 * b[0] + 2 * c[0] + d[0])
        y += h / 6 * (a[1] + 2 * b[1] + 2 * c[1] + d[1])
        angle += h / 6 * (a[2] + 2 * b[2] + 2 * c[2] + d[2])
        t += h
    return x, y, angle
