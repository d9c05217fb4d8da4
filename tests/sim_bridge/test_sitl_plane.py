"""The realistic ArduPlane (``--realism ardupilot``) flies the SITL log's commands as ArduPlane did.

The recorder's frames of ``arduplane-guided-roll-heading-steps.tlog`` (2,400
SET_ATTITUDE_TARGET in masks 0x07, 0xC6 and 0x46, GUIDED_CHANGE_HEADING commands, the
stream rates and parameter reads) go through the emulator headless from 1 s before the
first roll step (level at 60 m, GUIDED's altitude, holding the settle heading) to the
end; the logged and the emulated telemetry (ATTITUDE, GLOBAL_POSITION_INT.relative_alt,
VFR_HUD, NAV_CONTROLLER_OUTPUT, SERVO_OUTPUT_RAW) are measured the same way and
compared within the tolerances below (``docs/emulator_fit.md``).
"""

from __future__ import annotations

import math
import os

import pytest

from sim_bridge.modes import VehicleType
from sim_bridge.telemetry import STREAMS
from tests.sim_bridge import sitl_metrics as m
from tests.sim_bridge.sitl_replay import PLANE_LOG, SITL, SITL_MISSING, Flight, Log, read_log, replay, requested_params

if SITL_MISSING and os.environ.get("CI"):
    raise RuntimeError(f"CI: the SITL logs are missing (looked in {SITL})")
pytestmark = pytest.mark.skipif(SITL_MISSING, reason="the SITL logs (../shared/data/sitl) are not here")

T_START = 42.0  # 1.1 s before the first SET_ATTITUDE_TARGET
ROLL_STEPS = (4, 5, 6, 7, 13, 16, 17, 20)
MASK_07, MASK_C6, MASK_46, RUDDER_TO_YAW = (3, 4, 5, 6, 7), (16, 17), (20,), (12, 13)
# Tolerances (emulated - logged), as docs/emulator_fit.md states them.
ROLL_DEG, ROLL_T63_S, ROLL_T90_S, ROLL_OVERSHOOT_DEG = 0.5, 0.06, 0.07, 1.5
TURN_RATE_REL = 0.04  # steady heading and track rate at a held bank
ALT_PITCH_HELD_M = 3.5  # altitude change over a 12 s step with pitch forced (0x07, 0x46): 9 to 17 m logged
ALT_TECS_M = 1.0  # with TECS holding it (0xC6, heading changes): 0.4 m at most logged
ALT_RUDDER_M = 1.5  # (c): the quaternion's yaw on the rudder
AIRSPEED_M_S, THROTTLE_PCT = 0.6, 3.0
HEADING_T63_S, HEADING_T90_S, HEADING_2DEG_S, HEADING_MAX_ROLL_DEG = 0.4, 0.5, 1.5, 2.0
LAPSE_S = 0.15  # the roll target's hold after the last setpoint (3.06 to 3.18 s logged, through a 5 Hz stream)


@pytest.fixture(scope="module")
def log() -> Log:
    return read_log(PLANE_LOG)


@pytest.fixture(scope="module")
def emulated(log: Log) -> Flight:
    return replay(log, VehicleType.PLANE, T_START, 60.0)


@pytest.fixture(scope="module")
def steps(log: Log, emulated: Flight) -> tuple[dict[int, dict[str, float]], dict[int, dict[str, float]]]:
    return m.plane_steps(log.flight, log.steps), m.plane_steps(emulated, log.steps)


def test_it_serves_the_parameters_the_log_read(log: Log, emulated: Flight) -> None:
    asked = requested_params(log)
    names = [n for n in asked if n in log.flight.params]
    assert len(names) >= 17 and "TRIM_ARSPD_CM" in asked  # no reply from ArduPlane 4.7: none from the emulator
    assert {n: emulated.params.get(n) for n in names} == pytest.approx({n: log.flight.params[n] for n in names})
    assert "TRIM_ARSPD_CM" not in emulated.params


def test_it_grants_the_20_hz_and_5_hz_streams_the_log_asked_for(log: Log, emulated: Flight) -> None:
    """Each SET_MESSAGE_INTERVAL of the log answered as ArduPlane answered it, for the messages the emulator sends."""
    asked = [int(msg.param1) for _, _, msg in log.recorder if msg.get_type() == "COMMAND_LONG" and msg.command == 511]
    logged = [r for _, c, r in log.flight.acks if c == 511]
    emu = [r for _, c, r in emulated.acks if c == 511]
    ours = [(i, r) for i, r in zip(asked, emu, strict=True) if i in STREAMS.values()]
    assert logged == [0] * len(asked)  # EKF_STATUS_REPORT, GPS_RAW_INT too: the emulator sends neither
    assert ours == [(i, 0) for i in (30, 32, 33, 74, 62, 168, 36)]  # WIND (168) at 5 Hz too, as ArduPlane


def test_roll_steps(steps) -> None:  # type: ignore[no-untyped-def]
    logged, emu = steps
    for i in ROLL_STEPS:
        lo, e = logged[i], emu[i]
        assert e["roll_deg"] == pytest.approx(lo["roll_deg"], abs=ROLL_DEG), i
        assert e["t63"] == pytest.approx(lo["t63"], abs=ROLL_T63_S), i
        assert e["t90"] == pytest.approx(lo["t90"], abs=ROLL_T90_S), i
        if i != 13:  # (c)'s +30 overshoots 8.5 deg with the rudder banging: not modelled
            assert e["overshoot_deg"] == pytest.approx(lo["overshoot_deg"], abs=ROLL_OVERSHOOT_DEG), i
        assert 0.3 <= e["t63"] <= 0.7, i


def test_the_turn_is_0_70_of_a_coordinated_one(steps, emulated: Flight) -> None:  # type: ignore[no-untyped-def]
    logged, emu = steps
    for i in (4, 5, 6, 7, 16, 17, 20):
        lo, e = logged[i], emu[i]
        assert e["heading_rate"] == pytest.approx(lo["heading_rate"], rel=TURN_RATE_REL), i
        assert e["track_rate"] == pytest.approx(lo["track_rate"], rel=TURN_RATE_REL), i
        coordinated = 9.80665 * math.tan(math.radians(e["roll_deg"])) / e["airspeed"]
        assert e["heading_rate"] / coordinated == pytest.approx(0.70, abs=0.02), i


def test_mask_0x07_holds_pitch_at_0_and_the_throttle_and_the_plane_climbs(steps) -> None:  # type: ignore[no-untyped-def]
    logged, emu = steps
    for i in MASK_07:
        lo, e = logged[i], emu[i]
        assert lo["alt_change"] > 10.0 and e["alt_change"] == pytest.approx(lo["alt_change"], abs=ALT_PITCH_HELD_M), i
        assert e["nav_pitch_deg"] == lo["nav_pitch_deg"] == 0.0, i
        assert e["throttle_pct"] == pytest.approx(lo["throttle_pct"], abs=THROTTLE_PCT), i  # thrust 0.5
        assert e["rudder_min"] == e["rudder_max"] == lo["rudder_min"] == lo["rudder_max"] == 1500.0, i  # q yaw 0
        assert e["airspeed"] == pytest.approx(lo["airspeed"], abs=AIRSPEED_M_S), i


def test_mask_0xc6_sets_the_roll_only(steps) -> None:  # type: ignore[no-untyped-def]
    logged, emu = steps
    for i in MASK_C6:
        lo, e = logged[i], emu[i]
        assert abs(lo["alt_change"]) < 0.5 and e["alt_change"] == pytest.approx(lo["alt_change"], abs=ALT_TECS_M), i
        assert e["nav_pitch_deg"] < -1.0 and lo["nav_pitch_deg"] < -1.0, i  # TECS's pitch, not 0
        assert e["throttle_pct"] == pytest.approx(lo["throttle_pct"], abs=THROTTLE_PCT), i
        assert e["airspeed"] == pytest.approx(lo["airspeed"], abs=AIRSPEED_M_S), i
        assert e["rudder_pwm"] == pytest.approx(1500.0, abs=10.0), i  # coordinated: no rudder command


def test_mask_0x46_holds_pitch_and_tecs_trades_airspeed_for_height(steps) -> None:  # type: ignore[no-untyped-def]
    logged, emu = steps
    for i in MASK_46:
        lo, e = logged[i], emu[i]
        assert e["alt_change"] == pytest.approx(lo["alt_change"], abs=1.5), i  # +9.1 m logged
        assert e["airspeed"] == pytest.approx(lo["airspeed"], abs=AIRSPEED_M_S), i  # 18.1 m/s logged
        assert e["throttle_pct"] == pytest.approx(lo["throttle_pct"], abs=THROTTLE_PCT), i  # 32 % logged
        assert e["nav_pitch_deg"] == 0.0, i


def test_the_quaternions_yaw_goes_to_the_rudder(steps) -> None:  # type: ignore[no-untyped-def]
    logged, emu = steps
    for i in RUDDER_TO_YAW:  # q yaw = the heading: full left rudder, then banging at 180 deg
        lo, e = logged[i], emu[i]
        assert (e["rudder_min"], e["rudder_max"]) == (lo["rudder_min"], lo["rudder_max"]) == (1100.0, 1900.0), i
        assert e["alt_change"] == pytest.approx(lo["alt_change"], abs=ALT_RUDDER_M), i
    assert abs(emu[13]["heading_rate"]) < 0.02 and abs(logged[13]["heading_rate"]) < 0.02  # held at 180 deg banked 30


def test_heading_changes_with_guided_p_and_the_lateral_acceleration(steps) -> None:  # type: ignore[no-untyped-def]
    logged, emu = steps
    for i in (10, 11):  # +90 and -90 deg at 5 m/s^2: nav_roll limited to atan(5 / g) = 27 deg
        lo, e = logged[i], emu[i]
        assert e["h63"] == pytest.approx(lo["h63"], abs=HEADING_T63_S), i
        assert e["h90"] == pytest.approx(lo["h90"], abs=HEADING_T90_S), i
        assert e["h_within_2deg"] == pytest.approx(lo["h_within_2deg"], abs=HEADING_2DEG_S), i
        assert e["max_roll_deg"] == pytest.approx(lo["max_roll_deg"], abs=HEADING_MAX_ROLL_DEG), i
        assert abs(e["alt_change"]) < ALT_TECS_M, i


def test_the_roll_target_lapses_3_s_after_the_last_setpoint(log: Log, emulated: Flight) -> None:
    sent = [t for t, _, msg in log.recorder if msg.get_type() == "SET_ATTITUDE_TARGET"]
    for s in log.steps:
        if "no setpoints" in s["name"]:
            last = max(t for t in sent if t < s["t"] + 0.01)
            lo, e = m.lapse_s(log.flight, last, s["end"]), m.lapse_s(emulated, last, s["end"])
            assert e == pytest.approx(lo, abs=LAPSE_S), s["name"]
            assert 3.0 <= e <= 3.25, s["name"]
