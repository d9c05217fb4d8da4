"""The wind triangle and the motion of the unicycle in a moving air mass (docs/wind.md, sections 1, 2 and 5).

    dp/dt = U e(theta) + W(t),  dtheta/dt = omega;   V e(chi) = U e(theta) + W  (course chi, ground speed V).

Pure functions of floats: the heading <-> course conversions, the heading rate that holds a
ground-track curvature (W1), its bound over every course (W2, W3), and the two exact
predictions: heading-rate commands (an arc in the air mass plus the drift W t) and curvature
commands in a steady wind (a ground arc with its time law dt = dchi / (kappa V(chi))).

>>> round(ground_speed_on_course(0.0, 20.0, 8.0, 0.0), 9)  # tailwind
28.0
>>> round(turn_radius_in_wind_m(20.0, 0.3, 8.0, 0.0), 6)  # (U + W)^2 / (U omega_max)
130.666667
"""

from __future__ import annotations

import math

import numpy as np

from avoidd.errors import InputError
from avoidd.vehicle import VehicleState, predict, wrap_angle

# Gauss-Legendre nodes and weights on [0, 1] (8 points: exact for polynomials of degree 15).
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)
_GL_X = tuple(float(0.5 * (1.0 + x)) for x in _GL_NODES)
_GL_W = tuple(float(0.5 * w) for w in _GL_WEIGHTS)
_GL_PIECE_RAD = 0.25  # the time law is integrated over pieces of at most this much turn


def ground_velocity(heading_rad: float, airspeed_m_s: float, wx: float, wy: float) -> tuple[float, float]:
    """v = U e(theta) + W."""
    return (airspeed_m_s * math.cos(heading_rad) + wx, airspeed_m_s * math.sin(heading_rad) + wy)


def course_of(heading_rad: float, airspeed_m_s: float, wx: float, wy: float) -> tuple[float, float]:
    """(chi, V) of the ground velocity U e(theta) + W."""
    vx, vy = ground_velocity(heading_rad, airspeed_m_s, wx, wy)
    return math.atan2(vy, vx), math.hypot(vx, vy)


def _cross_along(course_rad: float, wx: float, wy: float) -> tuple[float, float]:
    """(W_par, W_perp): the wind along e(chi) and across it, along e_perp(chi) = (-sin chi, cos chi)."""
    c, s = math.cos(course_rad), math.sin(course_rad)
    return wx * c + wy * s, -wx * s + wy * c


def ground_speed_on_course(course_rad: float, airspeed_m_s: float, wx: float, wy: float) -> float:
    """V(chi) = W_par + sqrt(U^2 - W_perp^2): the ground speed flying the course chi (|W| < U)."""
    par, perp = _cross_along(course_rad, wx, wy)
    return par + math.sqrt(airspeed_m_s * airspeed_m_s - perp * perp)


def heading_for_course(course_rad: float, airspeed_m_s: float, wx: float, wy: float) -> float:
    """theta = chi + eta with U sin(eta) = -W_perp: the heading that makes good the course chi (|W| < U)."""
    _, perp = _cross_along(course_rad, wx, wy)
    return wrap_angle(course_rad - math.asin(perp / airspeed_m_s))


def heading_rate_for_curvature(
    curvature_1_m: float,
    heading_rad: float,
    airspeed_m_s: float,
    wx: float,
    wy: float,
    dwx: float = 0.0,
    dwy: float = 0.0,
) -> float:
    """(W1): dtheta/dt = (kappa V^3 - v x dW/dt) / (U (v . e(theta))), which holds the ground curvature kappa.

    From d(V e(chi))/dt = U omega e_perp(theta) + dW/dt crossed with v = U e(theta) + W.
    """
    ct, st = math.cos(heading_rad), math.sin(heading_rad)
    vx, vy = airspeed_m_s * ct + wx, airspeed_m_s * st + wy
    v2 = vx * vx + vy * vy
    return (curvature_1_m * v2 * math.sqrt(v2) - (vx * dwy - vy * dwx)) / (airspeed_m_s * (vx * ct + vy * st))


def curvature_of(
    heading_rad: float,
    heading_rate_rad_s: float,
    airspeed_m_s: float,
    wx: float,
    wy: float,
    dwx: float = 0.0,
    dwy: float = 0.0,
) -> float:
    """The ground curvature kappa = dchi/dt / V that the heading rate omega flies (the inverse of W1)."""
    ct, st = math.cos(heading_rad), math.sin(heading_rad)
    vx, vy = airspeed_m_s * ct + wx, airspeed_m_s * st + wy
    v2 = vx * vx + vy * vy
    chi_dot = (airspeed_m_s * heading_rate_rad_s * (vx * ct + vy * st) + (vx * dwy - vy * dwx)) / v2
    return chi_dot / math.sqrt(v2)


def max_heading_rate_per_curvature(airspeed_m_s: float, wind_m_s: float) -> float:
    """(W2): max over courses of V^2 / sqrt(U^2 - W_perp^2) = (U + |W|)^2 / U, dead downwind."""
    return (airspeed_m_s + wind_m_s) ** 2 / airspeed_m_s


def heading_rate_reserve_rad_s(
    airspeed_m_s: float, max_turn_rate_rad_s: float, wind_m_s: float, rate_m_s2: float
) -> float:
    """omega_max - A / sqrt(U^2 - W_max^2): the heading rate left for the curvature once gusts are held (W3)."""
    return max_turn_rate_rad_s - rate_m_s2 / math.sqrt(airspeed_m_s * airspeed_m_s - wind_m_s * wind_m_s)


def turn_radius_in_wind_m(airspeed_m_s: float, max_turn_rate_rad_s: float, wind_m_s: float, rate_m_s2: float) -> float:
    """(W3): R_w = (U + W_max)^2 / (U (omega_max - A / sqrt(U^2 - W_max^2))), the tightest ground circle always held.

    InputError when none is: W_max >= U, or gusts changing faster than the airframe can follow.
    """
    u = airspeed_m_s
    if not wind_m_s < u:
        raise InputError(
            "wind.speed_m_s",
            f"the wind with its gusts and uncertainty, {wind_m_s:g} m/s, is at or above the airspeed "
            f"{u:g} m/s: no ground track can be held in every direction",
        )
    reserve = heading_rate_reserve_rad_s(u, max_turn_rate_rad_s, wind_m_s, rate_m_s2)
    if reserve <= 0.0:
        most = max_turn_rate_rad_s * math.sqrt(u * u - wind_m_s * wind_m_s)
        raise InputError(
            "wind.gust_m_s",
            f"gusts changing at {rate_m_s2:g} m/s^2 (gust_m_s / gust_rise_s) need more turn rate than "
            f"omega_max = {max_turn_rate_rad_s:g} rad/s holds in a {wind_m_s:g} m/s wind; at most "
            f"{most:.3g} m/s^2 can be held: no maneuver is feasible",
        )
    return max_heading_rate_per_curvature(u, wind_m_s) / reserve


def predict_in_air_mass(
    state: VehicleState,
    active_rad_s: float,
    pending: tuple[tuple[float, float], ...],
    t0_s: float,
    t1_s: float,
    airspeed_m_s: float,
    wx: float,
    wy: float,
) -> VehicleState:
    """Heading-rate commands in a steady wind: eq. 3.22's arcs in the air mass, plus the drift W (t1 - t0).

    `state` holds the heading; the answer is the ground position and the heading at t1.
    """
    air = predict(state, active_rad_s, pending, t0_s, t1_s, airspeed_m_s)
    dt = t1_s - t0_s
    return VehicleState(air.x_m + wx * dt, air.y_m + wy * dt, air.heading_rad)


def time_to_turn_s(
    course_rad: float, curvature_1_m: float, arc_m: float, airspeed_m_s: float, wx: float, wy: float
) -> float:
    """T(s) = integral_0^s dr / V(chi0 + kappa r): the time to fly `arc_m` of a ground arc in a steady wind."""
    n = max(1, math.ceil(abs(curvature_1_m * arc_m) / _GL_PIECE_RAD))
    h = arc_m / n
    total = 0.0
    for i in range(n):
        a = i * h
        for x, w in zip(_GL_X, _GL_W, strict=True):
            total += w / ground_speed_on_course(course_rad + curvature_1_m * (a + x * h), airspeed_m_s, wx, wy)
    return total * h


def ground_arc(
    state: VehicleState, curvature_1_m: float, duration_s: float, airspeed_m_s: float, wx: float, wy: float
) -> VehicleState:
    """A ground arc of curvature kappa flown for `duration_s` in a steady wind; `state` holds the course.

    The arc length s solves T(s) = duration: T increases with T'(s) = 1 / V(chi(s)), and
    V lies in [U - |W|, U + |W|], so s lies in [(U - |W|) duration, (U + |W|) duration];
    Newton's steps are kept inside that bracket (bisection when one would leave it). Then the
    circle's closed form, x1 = x0 + (sin chi1 - sin chi0) / kappa, y1 = y0 - (cos chi1 - cos chi0) / kappa,
    computed as the chord 2 sin(kappa s / 2) / kappa along the mean course (no cancellation for small kappa).
    """
    x0, y0, chi0 = state
    v0 = ground_speed_on_course(chi0, airspeed_m_s, wx, wy)
    s = v0 * duration_s
    if abs(curvature_1_m * s) < 1e-12:
        return VehicleState(x0 + s * math.cos(chi0), y0 + s * math.sin(chi0), chi0)
    w = math.hypot(wx, wy)
    lo, hi = (airspeed_m_s - w) * duration_s, (airspeed_m_s + w) * duration_s
    for _ in range(100):
        err = time_to_turn_s(chi0, curvature_1_m, s, airspeed_m_s, wx, wy) - duration_s
        if err > 0.0:
            hi = s
        else:
            lo = s
        nxt = s - err * ground_speed_on_course(chi0 + curvature_1_m * s, airspeed_m_s, wx, wy)
        if not lo < nxt < hi:
            nxt = 0.5 * (lo + hi)
        done = abs(nxt - s) <= 1e-12 * max(1.0, abs(s))
        s = nxt
        if done:
            break
    # the chord in its cancellation-free form: (sin chi1 - sin chi0) / kappa = s cos(chi_m) sinc(kappa s / 2)
    half = 0.5 * curvature_1_m * s
    chord = s * (math.sin(half) / half if half != 0.0 else 1.0)
    chi_m = chi0 + half
    return VehicleState(x0 + chord * math.cos(chi_m), y0 + chord * math.sin(chi_m), wrap_angle(chi0 + 2.0 * half))
