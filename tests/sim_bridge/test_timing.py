"""The emulator's timing (docs/timing.md): a setpoint acts from its arrival, and a pose is the state at its stamp."""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.frames import GeoOrigin, heading_from_yaw, local_from_ned
from avoidd.vehicle import arc
from sim_bridge.modes import Autopilot, Flavour, VehicleType
from sim_bridge.simulated_vehicle import SimulatedVehicle
from sim_bridge.telemetry import Telemetry, stamp_s
from tests.sim_bridge.worlds import fenced

ARDU_COPTER = Flavour(Autopilot.ARDUPILOT, VehicleType.COPTER)
U = 10.0


class Frames:
    """A pymavlink codec's file: keeps what it writes, decoded."""

    def __init__(self) -> None:
        self.parser = mavlink.MAVLink(None)
        self.messages: list[mavlink.MAVLink_message] = []

    def write(self, buf: bytes) -> None:
        self.messages.extend(self.parser.parse_buffer(bytes(buf)) or ())


@pytest.mark.parametrize("delay_s", [0.0, 0.05])
def test_a_setpoint_acts_from_its_arrival_not_from_its_physics_step(delay_s: float) -> None:
    """Received 3 ms into a 10 ms physics step, a turn rate acts from 3 ms + T_d (it acted from the step's start)."""
    v = SimulatedVehicle(fenced(delay_s=delay_s), ARDU_COPTER)
    start = v.kinematics.pose
    v.advance_to(0.503)  # integrated to 0.50: the next step holds the arrival
    assert v.time_s == pytest.approx(0.50)
    v.command_turn_rate(0.503, 0.4)
    v.advance_to(1.0)
    want = arc(arc(start, 0.0, 0.503 + delay_s, U), 0.4, 1.0 - 0.503 - delay_s, U)
    got = v.kinematics.pose
    assert (got.x_m, got.y_m, got.heading_rad) == pytest.approx((want.x_m, want.y_m, want.heading_rad), abs=1e-9)


def test_the_pose_sent_is_the_state_at_its_stamp() -> None:
    """Sent 7.8 ms after the last physics step, LOCAL_POSITION_NED and ATTITUDE are stamped at 457 ms (the
    millisecond they are in) and carry the state there: it was the step's (450 ms) under the send time's stamp."""
    origin = GeoOrigin(47.0, 8.0, 400.0)
    v = SimulatedVehicle(fenced(), ARDU_COPTER)
    start = v.kinematics.pose
    v.command_turn_rate(0.0, 0.3)
    now = 0.4578
    v.advance_to(now)
    assert v.time_s == pytest.approx(0.45) and stamp_s(now) == pytest.approx(0.457)
    out = Frames()
    tel = Telemetry(mavlink.MAVLink(out, srcSystem=1, srcComponent=1), v, origin, 1)
    tel.send("LOCAL_POSITION_NED", now)
    tel.send("ATTITUDE", now)
    pos, att = out.messages
    assert pos.time_boot_ms == att.time_boot_ms == 457
    want = arc(start, 0.3, 0.457, U)
    x, y = local_from_ned(pos.x, pos.y)
    assert (x, y) == pytest.approx((want.x_m, want.y_m), abs=1e-4)  # float32 metres
    assert heading_from_yaw(att.yaw) == pytest.approx(want.heading_rad, abs=1e-6)
    here, step = v.kinematics.pose, arc(start, 0.3, 0.45, U)  # reading it stepped nothing
    assert v.time_s == pytest.approx(0.45) and (here.x_m, here.y_m) == pytest.approx((step.x_m, step.y_m))
