"""Wind at the MAVLink boundary: WIND and WIND_COV decoded once into the core's frame, the ground track in, the
heading rate out (docs/wind.md, sections 2 and 12)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.daemon.protocol import Connection, WindEstimate
from avoidd.daemon.wind_track import WindMeter, course_rate, ground_track, heading_rate_to_send
from avoidd.wind.model import Wind
from avoidd.wind.triangle import course_of, curvature_of, heading_for_course

VEHICLE = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)


def decoded(msg: mavlink.MAVLink_message) -> WindEstimate:
    (ev,) = Connection(1, 1).receive_data(msg.pack(VEHICLE))
    assert isinstance(ev, WindEstimate)
    return ev


@pytest.mark.parametrize(
    ("direction_deg", "east", "north"),
    [(270.0, 10.0, 0.0), (-90.0, 10.0, 0.0), (0.0, 0.0, -10.0), (180.0, 0.0, 10.0), (-180.0, 0.0, 10.0)],
)
def test_wind_direction_is_where_it_blows_from(direction_deg: float, east: float, north: float) -> None:
    """ArduPilot's WIND: direction FROM, degrees clockwise from north, in (-180, 180]; the core wants the velocity."""
    ev = decoded(VEHICLE.wind_encode(direction_deg, 10.0, 0.0))
    assert (ev.east_m_s, ev.north_m_s) == pytest.approx((east, north), abs=1e-5)
    assert ev.problem == "" and ev.message == "WIND" and math.isnan(ev.variance_m2_s2)


def test_wind_cov_is_north_east_velocity_with_its_variance() -> None:
    ev = decoded(VEHICLE.wind_cov_encode(0, 3.0, -4.0, 0.0, 0.25, 0.0, 50.0, 0.0, 0.0))
    assert (ev.east_m_s, ev.north_m_s, ev.variance_m2_s2) == pytest.approx((-4.0, 3.0, 0.25))


@pytest.mark.parametrize(
    ("msg", "problem"),
    [
        (VEHICLE.wind_encode(math.nan, 5.0, 0.0), "not finite"),
        (VEHICLE.wind_encode(90.0, math.nan, 0.0), "not finite"),
        (VEHICLE.wind_encode(90.0, -3.0, 0.0), "out of range"),
        (VEHICLE.wind_cov_encode(0, math.nan, math.nan, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), "not finite"),
        (VEHICLE.wind_cov_encode(0, 1.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0), "var_horiz"),
    ],
)
def test_bad_wind_is_an_event_with_its_problem_and_counted(msg: mavlink.MAVLink_message, problem: str) -> None:
    """A NaN wind is not dropped silently: the wind source must be able to refuse it aloud."""
    conn = Connection(1, 1)
    (ev,) = conn.receive_data(msg.pack(VEHICLE))
    assert problem in ev.problem and conn.stats.invalid == 1


def test_the_course_comes_from_the_ground_velocity_not_the_heading() -> None:
    # Nose north-east, drifting in an east wind: the ground track is the velocity's direction.
    s = ground_track(10.0, 20.0, 20.0, 5.0, math.pi / 4.0, 0.0, 20.0, 0.0)
    assert (s.x_m, s.y_m, s.heading_rad) == pytest.approx((10.0, 20.0, math.atan2(5.0, 20.0)))
    # Propagated over the telemetry's age along the ground at the ground speed.
    s = ground_track(0.0, 0.0, 30.0, 0.0, 0.0, 0.0, 20.0, 0.5)
    assert (s.x_m, s.y_m) == pytest.approx((15.0, 0.0))


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-math.pi, math.pi),
    st.floats(-0.3, 0.3),
    st.floats(0.0, 12.0),
    st.floats(-math.pi, math.pi),
)
def test_course_rate_is_the_inverse_of_w1_in_steady_wind(theta: float, omega: float, w: float, a: float) -> None:
    u, wx, wy = 20.0, w * math.cos(a), w * math.sin(a)
    vx, vy = u * math.cos(theta) + wx, u * math.sin(theta) + wy
    v = math.hypot(vx, vy)
    assert course_rate(theta, omega, u, vx, vy) == pytest.approx(curvature_of(theta, omega, u, wx, wy) * v, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-math.pi, math.pi),
    st.floats(-1.0 / 150.0, 1.0 / 150.0),
    st.floats(0.0, 10.0),
    st.floats(-math.pi, math.pi),
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
)
def test_heading_rate_sent_holds_the_curvature(
    chi: float, kappa: float, w: float, a: float, dx: float, dy: float
) -> None:
    """What the autopilot is sent, flown by the airframe in that wind, curves the ground track by kappa (W1)."""
    u, wx, wy = 20.0, w * math.cos(a), w * math.sin(a)
    omega = heading_rate_to_send(kappa, chi, u, (wx, wy), (dx, dy))
    theta = heading_for_course(chi, u, wx, wy)
    assert math.remainder(course_of(theta, u, wx, wy)[0] - chi, math.tau) == pytest.approx(0.0, abs=1e-9)
    assert curvature_of(theta, omega, u, wx, wy, dx, dy) == pytest.approx(kappa, abs=1e-12)


def test_wind_meter_measures_the_wind_and_its_rate_within_the_bound() -> None:
    flown = Wind(8.0, 0.0, 2.0, 2.0, 0.5)  # A = 1 m/s^2, |W - W_est| <= 2.5
    m = WindMeter()
    u = 20.0
    for k in range(20):  # the wind grows north at 0.5 m/s^2; the nose north, so v = (8, 20 + g)
        t = 0.02 * k
        m.observe(t, 8.0, u + 0.5 * t, math.pi / 2.0, u, flown)
    assert m.wind_m_s == pytest.approx((8.0, 0.5 * 0.38), abs=1e-9)
    assert m.rate_m_s2 == pytest.approx((0.0, 0.5), abs=1e-9)
    m.observe(1.0, 30.0, u, math.pi / 2.0, u, flown)  # 22 m/s east of the estimate: kept within the bound
    assert math.hypot(m.wind_m_s[0] - 8.0, m.wind_m_s[1]) == pytest.approx(2.5)
    assert math.hypot(*m.rate_m_s2) <= flown.max_rate_m_s2 + 1e-12
