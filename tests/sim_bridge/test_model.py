"""The emulator's pure parts: the airframe model, the autopilot's behaviour, the mode table, parameters, fence."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from avoidd.errors import InputError
from avoidd.frames import GeoOrigin
from avoidd.vehicle import VehicleLimits, VehicleState, arc
from sim_bridge import autopilot as ap
from sim_bridge.fence import MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, fence_items
from sim_bridge.modes import Autopilot, Flavour, Mode, VehicleType, custom_mode, mode_from_custom, parse_mode
from sim_bridge.params import default_parameters, limits_from
from sim_bridge.simulated_vehicle import SimulatedVehicle
from sim_bridge.vehicle_model import (
    DRAG_TILT_PER_M,
    G_M_S2,
    Demand,
    Effects,
    ModelState,
    VehicleModelConfig,
    step,
    tilt_rad,
)
from tests.sim_bridge.worlds import fenced

LIM = VehicleLimits(10.0, 0.5, 0.0, 0.1, 5.0)
START = VehicleState(0.0, 0.0, 0.3)
PX4_COPTER = Flavour(Autopilot.PX4, VehicleType.COPTER)
ARDU_COPTER = Flavour(Autopilot.ARDUPILOT, VehicleType.COPTER)
ARDU_PLANE = Flavour(Autopilot.ARDUPILOT, VehicleType.PLANE)


def fly(demand: Demand, seconds: float, config: VehicleModelConfig, dt: float = 0.01, limits=LIM) -> ModelState:
    s = ModelState(START, speed_m_s=demand.speed_m_s)
    for _ in range(round(seconds / dt)):
        s = step(s, demand, dt, limits, config)
    return s


@given(omega=st.floats(-0.5, 0.5), seconds=st.floats(0.1, 20.0))
@settings(max_examples=60, deadline=None)
def test_ideal_integration_is_the_exact_arc(omega, seconds):
    s = fly(Demand(omega, 10.0), seconds, VehicleModelConfig(), dt=seconds / 37)
    want = arc(START, omega, seconds, 10.0)
    assert (s.pose.x_m, s.pose.y_m) == pytest.approx((want.x_m, want.y_m), abs=1e-6)
    assert math.remainder(s.pose.heading_rad - want.heading_rad, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_the_command_takes_effect_after_the_delay():
    lim = VehicleLimits(10.0, 0.5, 0.25, 0.1, 5.0)
    s = fly(Demand(0.4, 10.0), 1.0, VehicleModelConfig(), limits=lim)
    want = arc(arc(START, 0.0, 0.25, 10.0), 0.4, 0.75, 10.0)
    assert (s.pose.x_m, s.pose.y_m, s.pose.heading_rad) == pytest.approx((want.x_m, want.y_m, want.heading_rad))


@pytest.mark.parametrize(
    ("speed", "omega", "gain"),
    [
        (10.0, 0.0, 1.0),  # no turn, no gain
        (10.0, 0.2, 1.0 / math.cos(math.atan(math.hypot(DRAG_TILT_PER_M * 100, 2.0) / G_M_S2))),
        (0.0, 0.2, 1.0),  # hovering: upright
    ],
)
def test_tilt_coupling_turns_at_omega_over_cos_tilt(speed, omega, gain):
    cfg = VehicleModelConfig(Effects(tilt_coupling=True))
    s = step(ModelState(START, speed), Demand(omega, speed), 0.01, LIM, cfg)
    assert s.turn_rate_rad_s == pytest.approx(omega * gain)


def test_tilt_is_30_degrees_at_10_m_s_and_the_turn_15_percent_fast():
    assert math.degrees(tilt_rad(10.0, 0.0)) == pytest.approx(30.0)
    assert 1.0 / math.cos(tilt_rad(10.0, 0.05)) == pytest.approx(1.155, abs=0.01)


@pytest.mark.parametrize(
    ("omega", "a_max", "speed_after"),
    [
        (0.2, 2.5, 10.0),  # U omega = 2 <= 2.5: no change
        (0.5, 2.5, 5.0),  # U omega = 5 > 2.5: slows to a_max / omega
        (0.5, 4.0, 8.0),
    ],
)
def test_acceleration_limit_sheds_speed(omega, a_max, speed_after):
    s = fly(Demand(omega, 10.0), 5.0, VehicleModelConfig(Effects(accel_limit_m_s2=a_max)))
    assert s.speed_m_s == pytest.approx(speed_after, abs=1e-6)
    assert s.speed_m_s * abs(s.turn_rate_rad_s) <= a_max + 1e-6


def test_acceleration_limit_bounds_the_rate_of_slowing():
    s = fly(Demand(0.5, 10.0), 0.4, VehicleModelConfig(Effects(accel_limit_m_s2=2.5)))
    assert s.speed_m_s == pytest.approx(10.0 - 2.5 * 0.4)


@pytest.mark.parametrize("tau", [0.2, 0.5, 1.0])
def test_roll_lag_is_first_order(tau):
    cfg = VehicleModelConfig(Effects(roll_time_constant_s=tau), is_plane=True, is_copter=False)
    phi_cmd = math.atan(10.0 * 0.3 / G_M_S2)
    s = fly(Demand(0.3, 10.0), tau, cfg, dt=0.001)
    assert s.roll_rad == pytest.approx(phi_cmd * (1 - math.exp(-1.0)), rel=1e-3)
    s = fly(Demand(0.3, 10.0), 8 * tau, cfg, dt=0.001)
    assert s.turn_rate_rad_s == pytest.approx(0.3, rel=1e-3)


# -- the mode table ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("autopilot", "vtype", "mode", "number"),
    [
        (Autopilot.PX4, VehicleType.COPTER, Mode.GUIDED, 6 << 16),
        (Autopilot.PX4, VehicleType.COPTER, Mode.HOLD, 4 << 16 | 3 << 24),
        (Autopilot.PX4, VehicleType.PLANE, Mode.AUTO, 4 << 16 | 4 << 24),
        (Autopilot.PX4, VehicleType.ROVER, Mode.RTL, 4 << 16 | 5 << 24),
        (Autopilot.ARDUPILOT, VehicleType.COPTER, Mode.GUIDED, 4),
        (Autopilot.ARDUPILOT, VehicleType.COPTER, Mode.LOITER, 5),
        (Autopilot.ARDUPILOT, VehicleType.COPTER, Mode.AUTO, 3),
        (Autopilot.ARDUPILOT, VehicleType.COPTER, Mode.RTL, 6),
        (Autopilot.ARDUPILOT, VehicleType.PLANE, Mode.GUIDED, 15),
        (Autopilot.ARDUPILOT, VehicleType.PLANE, Mode.LOITER, 12),
        (Autopilot.ARDUPILOT, VehicleType.PLANE, Mode.AUTO, 10),
        (Autopilot.ARDUPILOT, VehicleType.ROVER, Mode.GUIDED, 15),
        (Autopilot.ARDUPILOT, VehicleType.ROVER, Mode.HOLD, 4),
    ],
)
def test_custom_modes_both_ways(autopilot, vtype, mode, number):
    f = Flavour(autopilot, vtype)
    assert custom_mode(f, mode) == number
    assert mode_from_custom(f, number) is mode


@pytest.mark.parametrize(
    ("text", "mode"), [("offboard", Mode.GUIDED), ("guided", Mode.GUIDED), ("AUTO.LOITER", Mode.HOLD)]
)
def test_parse_mode_takes_generic_and_own_names(text, mode):
    assert parse_mode(PX4_COPTER, text) is mode


def test_parse_mode_names_the_option_when_wrong():
    with pytest.raises(InputError, match="--mode: 'hold' is not a mode of ardupilot plane"):
        parse_mode(ARDU_PLANE, "hold")


# -- the autopilot's behaviour ----------------------------------------------------------------------------------
def test_setpoints_count_only_in_guided_and_armed():
    s = ap.AutopilotState(Mode.HOLD, armed=True)
    s = ap.offer_setpoint(s, ap.Setpoint(0.0, turn_rate_rad_s=0.2))
    assert s.setpoint is None and s.ignored_setpoints == 1
    s = ap.offer_setpoint(ap.AutopilotState(Mode.GUIDED, armed=False), ap.Setpoint(0.0, turn_rate_rad_s=0.2))
    assert s.setpoint is None and s.ignored_setpoints == 1
    s = ap.offer_setpoint(ap.AutopilotState(Mode.GUIDED, armed=True), ap.Setpoint(0.0, turn_rate_rad_s=0.2))
    assert s.setpoint is not None and s.ignored_setpoints == 0


def test_px4_enters_offboard_only_with_a_live_stream_and_a_refusal_changes_nothing():
    s = ap.AutopilotState(Mode.HOLD, armed=True)
    s2, out = ap.request_mode(s, Mode.GUIDED, 5.0, PX4_COPTER, 1.0)
    assert out is ap.Outcome.TEMPORARILY_REJECTED and s2 == s
    s = ap.offer_setpoint(s, ap.Setpoint(4.5, turn_rate_rad_s=0.1))
    s, out = ap.request_mode(s, Mode.GUIDED, 5.0, PX4_COPTER, 1.0)
    assert out is ap.Outcome.ACCEPTED and s.mode is Mode.GUIDED


@pytest.mark.parametrize(
    ("flavour", "timeout_s", "mode_after", "speed_after"),
    [
        (PX4_COPTER, 1.0, Mode.HOLD, 0.0),  # COM_OF_LOSS_T: offboard lost -> Hold, the copter stops
        (ARDU_COPTER, 3.0, Mode.GUIDED, 0.0),  # GUID_TIMEOUT: stays in GUIDED and stops
        (ARDU_PLANE, 3.0, Mode.GUIDED, 10.0),  # a plane cannot stop: wings level
    ],
)
def test_setpoint_timeout(flavour, timeout_s, mode_after, speed_after):
    v = SimulatedVehicle(fenced(), flavour)
    assert v.setpoint_timeout_s == timeout_s
    v.command_turn_rate(0.0, 0.3)
    v.advance_to(timeout_s - 0.05)
    assert v.mode is Mode.GUIDED and v.model.turn_rate_rad_s == pytest.approx(0.3)
    v.advance_to(timeout_s + 0.2)
    assert v.mode is mode_after
    assert v.model.turn_rate_rad_s == 0.0 and v.model.speed_m_s == speed_after


def test_a_stream_keeps_the_setpoint_alive():
    v = SimulatedVehicle(fenced(), PX4_COPTER)
    for k in range(50):
        v.command_turn_rate(k * 0.1, 0.2)
        v.advance_to((k + 1) * 0.1)
    assert v.mode is Mode.GUIDED and v.model.turn_rate_rad_s == pytest.approx(0.2)


def test_turn_rate_is_clamped_and_the_trajectory_has_a_row_per_step():
    v = SimulatedVehicle(fenced(), ARDU_COPTER)
    v.command_turn_rate(0.0, 5.0)
    v.advance_to(2.0)
    rows = v.trajectory
    assert len(rows) == 21 and rows[-1].time_s == pytest.approx(2.0)
    assert rows[-1].turn_rate_rad_s == pytest.approx(0.5) and rows[-1].command_rad_s == 5.0
    want = arc(fenced().start, 0.5, 2.0, 10.0)
    assert (rows[-1].x_m, rows[-1].y_m) == pytest.approx((want.x_m, want.y_m))


def test_heading_target_is_reached_at_the_capped_rate():
    v = SimulatedVehicle(fenced(), ARDU_PLANE)
    v.command_heading(0.0, math.pi / 2, max_turn_rate_rad_s=0.2)
    v.advance_to(1.0)
    assert v.model.turn_rate_rad_s == pytest.approx(0.2)
    for k in range(1, 30):
        v.command_heading(k * 0.5, math.pi / 2, 0.2)
        v.advance_to((k + 1) * 0.5)
    assert v.model.pose.heading_rad == pytest.approx(math.pi / 2, abs=1e-3)


def test_auto_flies_to_the_target_and_holds():
    v = SimulatedVehicle(fenced(), ARDU_COPTER, mode=Mode.AUTO)
    v.advance_to(70.0)
    assert math.hypot(v.model.pose.x_m - 600.0, v.model.pose.y_m) <= 100.0
    assert v.model.speed_m_s == 0.0


# -- parameters and fence -----------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("flavour", "name", "value"),
    [
        (ARDU_COPTER, "WPNAV_SPEED", 1000.0),
        (ARDU_COPTER, "ATC_RATE_Y_MAX", round(math.degrees(0.5), 6)),
        (ARDU_COPTER, "WPNAV_ACCEL", 500.0),  # does not bind: at least U omega_max
        (PX4_COPTER, "MPC_XY_VEL_MAX", 10.0),
        (PX4_COPTER, "COM_OF_LOSS_T", 1.0),
        (ARDU_PLANE, "ROLL_LIMIT_DEG", round(math.degrees(math.atan(5.0 / G_M_S2)), 6)),
    ],
)
def test_default_parameters(flavour, name, value):
    assert default_parameters(flavour, LIM).get(name) == pytest.approx(value)


def test_plane_bank_limit_gives_back_the_turn_rate_limit():
    assert limits_from(default_parameters(ARDU_PLANE, LIM), LIM).max_turn_rate_rad_s == pytest.approx(0.5)


def test_setting_a_parameter_changes_the_vehicle_and_a_bad_value_changes_nothing():
    v = SimulatedVehicle(fenced(), ARDU_COPTER)
    v.set_param("ATC_RATE_Y_MAX", 10.0)
    assert v.limits.max_turn_rate_rad_s == pytest.approx(math.radians(10.0))
    with pytest.raises(InputError, match="GUID_TIMEOUT"):
        v.set_param("GUID_TIMEOUT", -1.0)
    assert v.setpoint_timeout_s == 3.0


def test_fence_serves_polygons_vertex_by_vertex_and_circles():
    origin = GeoOrigin(47.0, 8.0, 400.0)
    items = fence_items(fenced().obstacles, origin)
    assert [i.command for i in items] == [MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION] * 4 + [
        MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
    ]
    assert [i.param1 for i in items] == [4.0, 4.0, 4.0, 4.0, 30.0]
    x, y = origin.to_local(items[0].lat_e7 * 1e-7, items[0].lon_e7 * 1e-7)
    assert (x, y) == pytest.approx((200.0, 100.0), abs=0.02)
