"""The autopilot's behaviour, pure: modes, arming, guided setpoints, their timeout, and what to fly.

What the vehicle flies in each mode (`demand`):

============  ==========================================================
GUIDED        the last setpoint: a turn rate (clamped to omega_max) or a
              heading target (turned to at HEADING_GAIN_1_S, at most the
              rate the setpoint allows); straight ahead before the first
              setpoint; after a timeout (ArduPilot) copters and rovers stop,
              planes fly wings level
HOLD, LOITER  copters and rovers stop; planes circle clockwise at omega_max
AUTO          fly to the scenario's target (pursuit at HEADING_GAIN_1_S), then hold
RTL           fly back to the start, then hold
MANUAL        straight ahead at the set speed (the pilot holds the course)
disarmed      stand still
============  ==========================================================

Setpoints count only in GUIDED (PX4: OFFBOARD) while armed; others are
ignored and counted. The timeout (PX4 COM_OF_LOSS_T, ArduPilot
GUID_TIMEOUT) runs from the last accepted setpoint: PX4 then falls back to
Hold (COM_OBL_ACT), ArduPilot stays in GUIDED and stops commanding.
PX4 enters OFFBOARD only while a setpoint stream is alive, as PX4 does.

>>> from sim_bridge.modes import Autopilot, Flavour, VehicleType
>>> px4 = Flavour(Autopilot.PX4, VehicleType.COPTER)
>>> s = AutopilotState(Mode.HOLD, armed=True)
>>> request_mode(s, Mode.GUIDED, 0.0, px4, 1.0)[1]
<Outcome.TEMPORARILY_REJECTED: 'temporarily rejected'>
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import Enum

from avoidd.vehicle import VehicleLimits, VehicleState, clamp_turn_rate, wrap_angle
from sim_bridge.modes import FAILSAFE_MODE, Flavour, Mode, VehicleType, modes_of
from sim_bridge.vehicle_model import Demand

HEADING_GAIN_1_S = 2.0  # omega = K (theta_target - theta), saturated


class Outcome(Enum):
    ACCEPTED = "accepted"
    DENIED = "denied"
    TEMPORARILY_REJECTED = "temporarily rejected"


@dataclass(frozen=True, slots=True)
class AttitudeSetpoint:
    """SET_ATTITUDE_TARGET as sent (MAVLink frame): which fields to ignore, the quaternion, the thrust."""

    type_mask: int
    q: tuple[float, float, float, float]
    thrust: float


@dataclass(frozen=True, slots=True)
class Setpoint:
    """A guided setpoint in the core frame: a turn rate, or a heading target with a rate cap.

    The realistic vehicles (`sim_bridge.airframes`) read more of it: the velocity wanted
    (a copter's, east and north, m/s) and whether the turn rate was given at all, the
    attitude target (a plane's), the lateral acceleration a heading change may use.
    """

    received_s: float
    turn_rate_rad_s: float = 0.0
    heading_rad: float | None = None
    max_turn_rate_rad_s: float | None = None
    velocity_en_m_s: tuple[float, float] | None = None
    turn_rate_given: bool = True
    attitude: AttitudeSetpoint | None = None
    lateral_accel_m_s2: float | None = None


@dataclass(frozen=True, slots=True)
class AutopilotState:
    mode: Mode
    armed: bool
    setpoint: Setpoint | None = None  # the last accepted one in this GUIDED spell
    stream_seen_s: float | None = None  # the last setpoint received in any mode
    timed_out: bool = False
    ignored_setpoints: int = 0


def request_mode(
    state: AutopilotState, mode: Mode, now_s: float, flavour: Flavour, timeout_s: float
) -> tuple[AutopilotState, Outcome]:
    """A mode change asked for over MAVLink; the state is unchanged unless ACCEPTED."""
    if mode not in modes_of(flavour):
        return state, Outcome.DENIED
    if (
        flavour.is_px4
        and mode is Mode.GUIDED
        and state.mode is not Mode.GUIDED
        and (state.stream_seen_s is None or now_s - state.stream_seen_s > timeout_s)
    ):
        return state, Outcome.TEMPORARILY_REJECTED
    if mode is state.mode:
        return state, Outcome.ACCEPTED
    return replace(state, mode=mode, setpoint=None, timed_out=False), Outcome.ACCEPTED


def set_armed(state: AutopilotState, armed: bool) -> AutopilotState:
    return replace(state, armed=armed, setpoint=None if not armed else state.setpoint, timed_out=False)


def offer_setpoint(state: AutopilotState, setpoint: Setpoint) -> AutopilotState:
    """A setpoint received: taken in GUIDED while armed, otherwise ignored and counted."""
    state = replace(state, stream_seen_s=setpoint.received_s)
    if state.mode is Mode.GUIDED and state.armed:
        return replace(state, setpoint=setpoint, timed_out=False)
    return replace(state, ignored_setpoints=state.ignored_setpoints + 1)


def count_ignored(state: AutopilotState) -> AutopilotState:
    return replace(state, ignored_setpoints=state.ignored_setpoints + 1)


def check_timeout(state: AutopilotState, now_s: float, timeout_s: float, flavour: Flavour) -> AutopilotState:
    """The state after the setpoint timeout, if it has run out by `now_s`."""
    sp = state.setpoint
    if state.mode is not Mode.GUIDED or sp is None or state.timed_out or now_s - sp.received_s <= timeout_s:
        return state
    fallback = FAILSAFE_MODE[flavour.autopilot]
    if fallback is Mode.GUIDED:
        return replace(state, timed_out=True)
    return replace(state, mode=fallback, setpoint=None, timed_out=False)


def _steer(pose: VehicleState, heading_rad: float, cap_rad_s: float) -> float:
    w = HEADING_GAIN_1_S * wrap_angle(heading_rad - pose.heading_rad)
    return max(-cap_rad_s, min(cap_rad_s, w))


def _hold(flavour: Flavour, limits: VehicleLimits) -> Demand:
    if flavour.vehicle_type is VehicleType.PLANE:
        return Demand(-limits.max_turn_rate_rad_s, limits.speed_m_s)
    return Demand(0.0, 0.0)


def _go_to(
    pose: VehicleState, goal: tuple[float, float], arrival_m: float, flavour: Flavour, limits: VehicleLimits
) -> Demand:
    dx, dy = goal[0] - pose.x_m, goal[1] - pose.y_m
    if math.hypot(dx, dy) <= arrival_m:
        return _hold(flavour, limits)
    return Demand(_steer(pose, math.atan2(dy, dx), limits.max_turn_rate_rad_s), limits.speed_m_s)


def demand(
    state: AutopilotState,
    flavour: Flavour,
    pose: VehicleState,
    limits: VehicleLimits,
    target: tuple[float, float],
    home: tuple[float, float],
    arrival_m: float,
) -> Demand:
    """What the airframe is asked to fly now (the table in the module docstring)."""
    u = limits.speed_m_s
    if not state.armed:
        return Demand(0.0, 0.0)
    mode = state.mode
    if mode is Mode.GUIDED:
        sp = state.setpoint
        if sp is None:
            return Demand(0.0, u)
        if state.timed_out:
            return Demand(0.0, u) if flavour.is_plane else Demand(0.0, 0.0)
        if sp.heading_rad is not None:
            cap = min(sp.max_turn_rate_rad_s or limits.max_turn_rate_rad_s, limits.max_turn_rate_rad_s)
            return Demand(_steer(pose, sp.heading_rad, cap), u, sp.received_s)
        return Demand(clamp_turn_rate(sp.turn_rate_rad_s, limits), u, sp.received_s)
    if mode in (Mode.HOLD, Mode.LOITER):
        return _hold(flavour, limits)
    if mode is Mode.AUTO:
        return _go_to(pose, target, arrival_m, flavour, limits)
    if mode is Mode.RTL:
        return _go_to(pose, home, arrival_m, flavour, limits)
    return Demand(0.0, u)
