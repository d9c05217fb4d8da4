"""The wind triangle against the derivation (docs/wind.md, sections 2 and 5) and against fine integrations."""

from __future__ import annotations

import math

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from avoidd.errors import InputError
from avoidd.vehicle import VehicleState, wrap_angle
from avoidd.wind import (
    course_of,
    ground_arc,
    ground_speed_on_course,
    heading_for_course,
    heading_rate_for_curvature,
    predict_in_air_mass,
    turn_radius_in_wind_m,
)
from avoidd.wind.triangle import curvature_of, max_heading_rate_per_curvature
from tests.wind.fine import air_mass_flight, breaks, ground_speed, schedule, track_flight

angles = st.floats(-math.pi, math.pi)
airspeeds = st.floats(5.0, 300.0)
fractions = st.floats(0.0, 0.95)  # |W| / U


@settings(max_examples=100, deadline=None)
@given(angles, airspeeds, fractions, angles)
def test_heading_and_course_are_the_two_sides_of_one_triangle(course, u, f, wind_dir):
    wx, wy = f * u * math.cos(wind_dir), f * u * math.sin(wind_dir)
    theta = heading_for_course(course, u, wx, wy)
    chi, v = course_of(theta, u, wx, wy)
    assert wrap_angle(chi - course) == pytest.approx(0.0, abs=1e-9)
    assert v == pytest.approx(ground_speed_on_course(course, u, wx, wy), rel=1e-12)
    assert v == pytest.approx(ground_speed(course, wx, wy, u), rel=1e-12)
    assert u - f * u - 1e-9 <= v <= u + f * u + 1e-9  # the ground speed range [U - W, U + W]


@settings(max_examples=300, deadline=None)
@given(angles, airspeeds, st.floats(0.05, 1.5), fractions, angles, st.sampled_from((1, -1)))
def test_the_ground_circle_in_steady_wind_never_needs_more_than_omega_max(course, u, w_max, f, wind_dir, side):
    """(W2), (W3) with A = 0: R = (U + W)^2 / (U omega_max) is held on every course."""
    wind = f * u
    radius = turn_radius_in_wind_m(u, w_max, wind, 0.0)
    assert radius == pytest.approx((u + wind) ** 2 / (u * w_max))
    wx, wy = wind * math.cos(wind_dir), wind * math.sin(wind_dir)
    theta = heading_for_course(course, u, wx, wy)
    need = heading_rate_for_curvature(side / radius, theta, u, wx, wy)
    assert abs(need) <= w_max * (1.0 + 1e-12)
    assert need * side > 0.0


@settings(max_examples=100, deadline=None)
@given(airspeeds, st.floats(0.05, 1.5), fractions, angles)
def test_the_downwind_point_needs_exactly_omega_max(u, w_max, f, wind_dir):
    """(W2) is attained: the circle is set by its downwind point, so no smaller circle can be held."""
    wind = f * u
    radius = turn_radius_in_wind_m(u, w_max, wind, 0.0)
    wx, wy = wind * math.cos(wind_dir), wind * math.sin(wind_dir)
    theta = heading_for_course(wind_dir, u, wx, wy)  # flying downwind
    assert heading_rate_for_curvature(1.0 / radius, theta, u, wx, wy) == pytest.approx(w_max, rel=1e-9)
    assert max_heading_rate_per_curvature(u, wind) * (1.0 / radius) == pytest.approx(w_max, rel=1e-12)


@settings(max_examples=300, deadline=None)
@given(
    angles,
    airspeeds,
    st.floats(0.05, 1.5),
    st.floats(0.0, 0.9),
    st.floats(0.0, 1.0),
    angles,
    st.floats(0.0, 1.0),
    angles,
    st.floats(0.0, 0.9),
    st.sampled_from((1, -1)),
)
def test_with_gusts_of_bounded_rate_the_wind_radius_is_still_held(
    course, u, w_max, wind_f, size, wind_dir, rate_f, rate_dir, reserve_f, side
):
    """(W3): any wind |W| <= W_max changing at |dW/dt| <= A, on any course: |heading rate| <= omega_max."""
    wind_bound = wind_f * u
    most = w_max * math.sqrt(u * u - wind_bound * wind_bound)  # the largest A any curvature leaves room for
    a = reserve_f * most
    radius = turn_radius_in_wind_m(u, w_max, wind_bound, a)
    wx, wy = size * wind_bound * math.cos(wind_dir), size * wind_bound * math.sin(wind_dir)
    dwx, dwy = rate_f * a * math.cos(rate_dir), rate_f * a * math.sin(rate_dir)
    theta = heading_for_course(course, u, wx, wy)
    for kappa in (side / radius, 0.0, 0.37 * side / radius):
        assert abs(heading_rate_for_curvature(kappa, theta, u, wx, wy, dwx, dwy)) <= w_max * (1.0 + 1e-9)


@settings(max_examples=100, deadline=None)
@given(angles, airspeeds, st.floats(-0.05, 0.05), fractions, angles, st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_curvature_of_inverts_the_heading_rate_law(theta, u, kappa, f, wind_dir, dwx, dwy):
    wx, wy = f * u * math.cos(wind_dir), f * u * math.sin(wind_dir)
    w = heading_rate_for_curvature(kappa, theta, u, wx, wy, dwx, dwy)
    assert curvature_of(theta, w, u, wx, wy, dwx, dwy) == pytest.approx(kappa, abs=1e-12)


def test_the_heading_rate_law_holds_a_ground_circle_through_gusts_in_a_fine_integration():
    """(W1) flown by a fine integration of the raw model: the centre of the ground circle does not move."""
    u, w_max = 20.0, 0.3
    steady = (6.0, -2.0)
    big_g, a = 2.0, 1.0
    radius = turn_radius_in_wind_m(u, w_max, math.hypot(*steady) + big_g, a)

    def wind(t: float) -> tuple[float, float]:
        return steady[0] + big_g * math.sin(0.5 * t), steady[1] + big_g * math.cos(0.3 * t) * 0.5

    def wind_rate(t: float) -> tuple[float, float]:
        return 0.5 * big_g * math.cos(0.5 * t), -0.15 * big_g * math.sin(0.3 * t)

    course = 0.4
    wx, wy = wind(0.0)
    state = [0.0, 0.0, heading_for_course(course, u, wx, wy)]
    centre = (-radius * math.sin(course), radius * math.cos(course))
    n, t_end = 40000, 60.0  # more than a whole turn
    h = t_end / n
    worst = need = 0.0
    t = 0.0
    for _ in range(n):

        def rate(tt: float, th: float) -> float:
            return heading_rate_for_curvature(1.0 / radius, th, u, *wind(tt), *wind_rate(tt))

        x, y, th = state
        k1 = rate(t, th)
        k2 = rate(t + h / 2, th + h / 2 * k1)
        k3 = rate(t + h / 2, th + h / 2 * k2)
        k4 = rate(t + h, th + h * k3)
        need = max(need, abs(k1))
        vel = [
            (u * math.cos(a_) + wind(tt)[0], u * math.sin(a_) + wind(tt)[1])
            for a_, tt in ((th, t), (th + h / 2 * k1, t + h / 2), (th + h / 2 * k2, t + h / 2), (th + h * k3, t + h))
        ]
        state = [
            x + h / 6 * (vel[0][0] + 2 * vel[1][0] + 2 * vel[2][0] + vel[3][0]),
            y + h / 6 * (vel[0][1] + 2 * vel[1][1] + 2 * vel[2][1] + vel[3][1]),
            th + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4),
        ]
        t += h
        worst = max(worst, abs(math.hypot(state[0] - centre[0], state[1] - centre[1]) - radius))
    assert worst < 1e-6 * radius
    assert need <= w_max
    chi, _ = course_of(state[2], u, *wind(t))
    assert wrap_angle(chi - course) != pytest.approx(0.0, abs=0.1)  # it went round, not along


def test_a_full_heading_turn_drifts_two_pi_w_over_omega_downwind():
    """The issue's figure: 20 m/s at 0.3 rad/s in 8 m/s of wind drifts about 170 m a turn."""
    end = predict_in_air_mass(VehicleState(0.0, 0.0, 0.0), 0.3, (), 0.0, 2 * math.pi / 0.3, 20.0, 8.0, 0.0)
    assert (end.x_m, end.y_m) == pytest.approx((8.0 * 2 * math.pi / 0.3, 0.0), abs=1e-9)
    assert end.x_m == pytest.approx(167.55, abs=0.01)


@settings(max_examples=100, deadline=None)
@given(
    st.floats(-math.pi, math.pi),
    st.floats(-0.3, 0.3),
    st.lists(st.tuples(st.floats(0.001, 0.3), st.floats(-0.3, 0.3)), max_size=4),
    st.floats(0.0, 0.8),
    angles,
    st.floats(0.01, 3.0),
)
def test_the_air_mass_prediction_is_an_arc_plus_the_drift(theta, active, steps, f, wind_dir, span):
    u = 20.0
    wx, wy = f * u * math.cos(wind_dir), f * u * math.sin(wind_dir)
    t = 0.0
    pending = []
    for dt, w in steps:
        t += dt
        pending.append((t, w))
    pend = tuple(pending)
    got = predict_in_air_mass(VehicleState(1.0, 2.0, theta), active, pend, 0.0, span, u, wx, wy)
    rate = schedule(active, pend)
    x, y, th = 1.0, 2.0, theta
    cuts = breaks(0.0, span, pend)
    for a, b in zip(cuts, cuts[1:], strict=False):
        w = rate(0.5 * (a + b))  # one rate per piece: no Runge-Kutta stage sees the next piece's
        x, y, th = air_mass_flight(x, y, th, lambda _t, w=w: w, lambda _t: (wx, wy), u, a, b, 400)
    assert (got.x_m, got.y_m) == pytest.approx((x, y), abs=1e-6)  # vehicle.arc: ~1e-7 m at tiny rates
    assert wrap_angle(got.heading_rad - th) == pytest.approx(0.0, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(angles, st.floats(-0.02, 0.02), st.floats(0.01, 30.0), st.floats(0.0, 0.8), angles)
@example(course=-0.25, kappa=-0.015625, span=26.0, f=0.796875, wind_dir=0.53125)  # unguarded Newton lost its way
@example(course=1.0, kappa=2e-12, span=1.0, f=0.0, wind_dir=0.0)  # (sin chi1 - sin chi0) / kappa cancelled
def test_the_ground_arc_in_steady_wind_matches_a_fine_integration(course, kappa, span, f, wind_dir):
    u = 20.0
    wx, wy = f * u * math.cos(wind_dir), f * u * math.sin(wind_dir)
    got = ground_arc(VehicleState(0.0, 0.0, course), kappa, span, u, wx, wy)
    x, y, chi = track_flight(0.0, 0.0, course, lambda _t: kappa, lambda _t: (wx, wy), u, 0.0, span, 3000)
    assert (got.x_m, got.y_m) == pytest.approx((x, y), abs=1e-6 * max(1.0, u * span))
    assert wrap_angle(got.heading_rad - chi) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize(
    ("wind", "rate", "field", "words"),
    [
        (20.0, 0.0, "wind.speed_m_s", "at or above the airspeed"),
        (25.0, 0.0, "wind.speed_m_s", "at or above the airspeed"),
        (10.0, 6.0, "wind.gust_m_s", "no maneuver is feasible"),
    ],
)
def test_where_no_maneuver_is_feasible_it_says_so(wind, rate, field, words):
    with pytest.raises(InputError, match=words) as err:
        turn_radius_in_wind_m(20.0, 0.3, wind, rate)
    assert err.value.where == field
