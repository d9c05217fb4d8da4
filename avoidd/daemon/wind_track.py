"""The ground track at the MAVLink boundary: what the supervisor is given in wind, and what the autopilot is sent.

In wind the supervisor reasons about the ground track (x, y, course chi) and commands a curvature
kappa = omega_s / U (docs/wind.md, section 4). The autopilot flies a heading rate (a bank angle, a
yaw rate), so the daemon is the track controller of assumption A3, and converts once, here:

* in: the course is the direction of the ground velocity (GLOBAL_POSITION_INT or
  LOCAL_POSITION_NED's vx, vy), never the heading; its rate comes from the heading rate by the
  wind triangle, dchi/dt = U omega (v . e(theta)) / V^2 + v x dW/dt / V^2 (section 2), and the
  state is propagated over the telemetry's age along that ground arc at the measured ground speed V;
* the wind the track is held against is measured, W_m = v - U e(theta) (ground velocity less the
  air velocity), kept within the bound the supervisor flies (|W_m - W_est| <= delta + G), with its
  rate of change from a least-squares slope over `RATE_WINDOW_S`, kept within A;
* out: the heading rate that holds kappa from the effect state (W1),
  omega = (kappa V^3 - v x dW/dt) / (U (v . e(theta))), with theta = heading_for_course(chi_e) and
  v = U e(theta) + W_m.

What this does not give exactly (docs/wind.md, section 12): the wind between the sample and the
effect time T_d later (it changes by at most A (T_d + tau)), the heading rate held constant over a
tick while (W1) varies along it, and any error in the measured airspeed U.
"""

from __future__ import annotations

import collections
import math

from avoidd.vehicle import VehicleState, arc
from avoidd.wind.model import Wind
from avoidd.wind.triangle import heading_for_course, heading_rate_for_curvature

RATE_WINDOW_S = 0.2  # dW/dt is the slope of the measured wind over this long (quantised velocities: 1 cm/s)
MIN_GROUND_SPEED_FRACTION = 0.05  # below this share of U the course is the heading (W >= U is refused anyway)


def course_rate(heading_rad: float, heading_rate_rad_s: float, airspeed_m_s: float, vx: float, vy: float) -> float:
    """dchi/dt = U omega (v . e(theta)) / V^2 from the heading rate (the wind's own change left out)."""
    v2 = vx * vx + vy * vy
    if v2 <= 0.0:
        return heading_rate_rad_s
    along = vx * math.cos(heading_rad) + vy * math.sin(heading_rad)
    return airspeed_m_s * heading_rate_rad_s * along / v2


def ground_track(
    x_m: float, y_m: float, vx: float, vy: float, heading_rad: float, heading_rate_rad_s: float,
    airspeed_m_s: float, age_s: float,
) -> VehicleState:  # fmt: skip
    """(x, y, chi) `age_s` after a sample at (x, y) with ground velocity (vx, vy) and the nose at `heading_rad`."""
    v = math.hypot(vx, vy)
    if v < MIN_GROUND_SPEED_FRACTION * airspeed_m_s:
        return arc(VehicleState(x_m, y_m, heading_rad), heading_rate_rad_s, age_s, v)
    chi = math.atan2(vy, vx)
    rate = course_rate(heading_rad, heading_rate_rad_s, airspeed_m_s, vx, vy)
    return arc(VehicleState(x_m, y_m, chi), rate, age_s, v)


def clip_to_disc(x: float, y: float, cx: float, cy: float, r: float) -> tuple[float, float]:
    """(x, y) moved onto the disc of radius r around (cx, cy) if it lies outside."""
    dx, dy = x - cx, y - cy
    d = math.hypot(dx, dy)
    if d <= r or d == 0.0:
        return x, y
    return cx + dx * r / d, cy + dy * r / d


class WindMeter:
    """The wind the track is held against: W_m = v - U e(theta) per position sample, and its rate of change."""

    def __init__(self) -> None:
        self.samples: collections.deque[tuple[float, float, float]] = collections.deque(maxlen=64)  # (t, wx, wy)
        self.wind_m_s = (0.0, 0.0)
        self.rate_m_s2 = (0.0, 0.0)

    def observe(self, t_s: float, vx: float, vy: float, heading_rad: float, airspeed_m_s: float, flown: Wind) -> None:
        """A position sample at `t_s` (its ground velocity) with the nose at `heading_rad` then; `flown` bounds it."""
        wx = vx - airspeed_m_s * math.cos(heading_rad)
        wy = vy - airspeed_m_s * math.sin(heading_rad)
        cx, cy = flown.steady_m_s
        wx, wy = clip_to_disc(wx, wy, cx, cy, flown.uncertainty_m_s + flown.gust_m_s)
        wx, wy = clip_to_disc(wx, wy, 0.0, 0.0, 0.99 * airspeed_m_s)
        s = self.samples
        if s and t_s <= s[-1][0]:
            return
        s.append((t_s, wx, wy))
        while s and s[0][0] < t_s - RATE_WINDOW_S:
            s.popleft()
        self.wind_m_s = (wx, wy)
        self.rate_m_s2 = clip_to_disc(*_slope(s), 0.0, 0.0, flown.max_rate_m_s2)


def _slope(s: collections.deque[tuple[float, float, float]]) -> tuple[float, float]:
    """Least-squares d(wx)/dt, d(wy)/dt over the samples (0 with fewer than three)."""
    n = len(s)
    if n < 3:
        return 0.0, 0.0
    tm = sum(t for t, _, _ in s) / n
    xm = sum(x for _, x, _ in s) / n
    ym = sum(y for _, _, y in s) / n
    stt = sum((t - tm) ** 2 for t, _, _ in s)
    if stt <= 0.0:
        return 0.0, 0.0
    return (
        sum((t - tm) * (x - xm) for t, x, _ in s) / stt,
        sum((t - tm) * (y - ym) for t, _, y in s) / stt,
    )


def heading_rate_to_send(
    curvature_1_m: float, course_rad: float, airspeed_m_s: float, wind_m_s: tuple[float, float],
    rate_m_s2: tuple[float, float],
) -> float:  # fmt: skip
    """(W1) at the course `course_rad`: the heading rate that holds the ground curvature kappa in the wind measured."""
    wx, wy = wind_m_s
    theta = heading_for_course(course_rad, airspeed_m_s, wx, wy)
    return heading_rate_for_curvature(curvature_1_m, theta, airspeed_m_s, wx, wy, *rate_m_s2)
