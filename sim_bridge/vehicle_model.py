"""The airframe: the unicycle of eq. 3.22 integrated at a fixed step, with the departures real vehicles show.

Ideal (no `Effects`): x' = U cos(theta), y' = U sin(theta), theta' = omega(t - T_d),
integrated exactly by `avoidd.vehicle.DelayLine.advance` (arcs, no Euler error).

The effects of issue 4 item 5, each off unless asked for:

* tilt coupling (copters): a multicopter yaws about its tilted thrust axis; in
  ArduCopter's SITL the heading then turns at omega / cos(tilt), 15 % faster
  than commanded at 10 m/s. We take tan(tilt) = |a| / g with a the horizontal
  acceleration the rotors carry: drag, c_d U^2, and the centripetal U omega, so
  tan(tilt) = hypot(c_d U^2, U omega) / g, with c_d = g tan(30 deg) / (10 m/s)^2
  (30 degrees at 10 m/s, as measured). The heading rate is omega / cos(tilt).
* acceleration limit: a vehicle asked for U omega > a_max cannot hold both; it
  keeps the turn rate and sheds speed, U -> min(U_set, a_max / |omega|), changing
  speed by at most a_max per second (and regaining it at a_max when the turn ends).
* roll lag (planes): a plane turns by banking, omega = g tan(phi) / U; the bank
  follows its command phi_cmd = atan(U omega_cmd / g) as a first-order lag,
  phi' = (phi_cmd - phi) / T_roll, discretised exactly per step.

Pure: values in, values out, no clock.

>>> from avoidd.vehicle import VehicleLimits, VehicleState
>>> lim = VehicleLimits(10.0, 0.5, 0.0, 0.1, 5.0)
>>> s = ModelState(VehicleState(0.0, 0.0, 0.0), speed_m_s=10.0)
>>> s = step(s, Demand(0.0, 10.0), 1.0, lim, VehicleModelConfig())
>>> round(s.pose.x_m, 9), s.time_s
(10.0, 1.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from avoidd.errors import InputError
from avoidd.vehicle import DelayLine, VehicleLimits, VehicleState, arc

G_M_S2 = 9.80665
# Drag tilt coefficient: tan(30 deg) g at 10 m/s, as measured in ArduCopter SITL (issue 4, item 5).
DRAG_TILT_PER_M = G_M_S2 * math.tan(math.radians(30.0)) / 10.0**2


@dataclass(frozen=True, slots=True)
class Effects:
    """Departures from the ideal unicycle; all off by default."""

    tilt_coupling: bool = False
    accel_limit_m_s2: float | None = None
    roll_time_constant_s: float | None = None

    def __post_init__(self) -> None:
        for name, opt in (("accel_limit_m_s2", "--accel-limit"), ("roll_time_constant_s", "--roll-lag")):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InputError(opt, f"must be a positive number of {'m/s^2' if 'accel' in name else 's'}, got {v!r}")

    @property
    def ideal(self) -> bool:
        return not self.tilt_coupling and self.accel_limit_m_s2 is None and self.roll_time_constant_s is None


@dataclass(frozen=True, slots=True)
class VehicleModelConfig:
    """The airframe: which effects, and whether it banks to turn (a plane)."""

    effects: Effects = field(default_factory=Effects)
    is_plane: bool = False
    is_copter: bool = True


@dataclass(frozen=True, slots=True)
class Demand:
    """What the autopilot asks of the airframe: omega_cmd (before the delay T_d) and the speed.

    `issued_s`: when the command was given (a setpoint's arrival); None: at the step's start. A setpoint
    that arrives inside a physics step is issued then, so it acts at arrival + T_d exactly, not at the
    step's start (up to one physics step early, docs/timing.md)."""

    turn_rate_rad_s: float
    speed_m_s: float
    issued_s: float | None = None


@dataclass(frozen=True, slots=True)
class ModelState:
    """Pose, speed, the heading rate flown over the last step, bank angle, and the commands in flight."""

    pose: VehicleState
    speed_m_s: float
    turn_rate_rad_s: float = 0.0
    roll_rad: float = 0.0
    delay: DelayLine = field(default_factory=DelayLine)
    time_s: float = 0.0


def tilt_rad(speed_m_s: float, turn_rate_rad_s: float) -> float:
    """tan(tilt) = hypot(c_d U^2, U omega) / g: the thrust axis' tilt from vertical."""
    return math.atan(math.hypot(DRAG_TILT_PER_M * speed_m_s**2, speed_m_s * turn_rate_rad_s) / G_M_S2)


def bank_for_turn_rad(speed_m_s: float, turn_rate_rad_s: float) -> float:
    """phi = atan(U omega / g), the coordinated-turn bank."""
    return math.atan(speed_m_s * turn_rate_rad_s / G_M_S2)


def turn_for_bank_rad_s(speed_m_s: float, roll_rad: float) -> float:
    """omega = g tan(phi) / U (0 when not moving)."""
    return G_M_S2 * math.tan(roll_rad) / speed_m_s if speed_m_s > 1e-6 else 0.0


def _last_issued(line: DelayLine) -> float:
    return line.pending[-1][1] if line.pending else line.active_rad_s


def step(
    state: ModelState,
    demand: Demand,
    dt_s: float,
    limits: VehicleLimits,
    config: VehicleModelConfig,
    end_s: float | None = None,
) -> ModelState:
    """One fixed step of duration `dt_s` with `demand` held; T_d from `limits.delay_s`; ending at `end_s` if given."""
    t0 = state.time_s
    t1 = t0 + dt_s if end_s is None else end_s
    line = state.delay
    if demand.turn_rate_rad_s != _last_issued(line):
        issued = t0 if demand.issued_s is None else min(max(t0, demand.issued_s), t1)
        line = line.issue(issued, demand.turn_rate_rad_s, limits.delay_s)
    fx = config.effects
    v0 = state.speed_m_s
    if fx.ideal:  # exact arcs; a new speed holds from the step's start (a step flown at U, not at U / 2)
        v1 = demand.speed_m_s
        pose, line = line.advance(state.pose, t0, t1, v1)
        omega = line.active_rad_s
        return ModelState(pose, v1, omega, bank_for_turn_rad(v1, omega), line, t1)
    _, line = line.advance(state.pose, t0, t1, v0)
    omega_cmd = line.active_rad_s
    # Speed: the set speed, unless the acceleration limit says otherwise.
    v_target = demand.speed_m_s
    a_max = fx.accel_limit_m_s2
    if a_max is not None:
        if abs(omega_cmd) > 1e-9:
            v_target = min(v_target, a_max / abs(omega_cmd))
        dv = max(-a_max * dt_s, min(a_max * dt_s, v_target - v0))
        v1 = v0 + dv
        v_mid = 0.5 * (v0 + v1)  # constant acceleration over the step: the mean speed is exact
    else:
        v1 = v_mid = v_target  # no limit: the new speed holds from the step's start
    # Turn rate: the command, through the bank lag for planes, scaled by the tilt for copters.
    roll = state.roll_rad
    if config.is_plane and fx.roll_time_constant_s is not None:
        phi_cmd = bank_for_turn_rad(v_mid, omega_cmd)
        roll = phi_cmd + (roll - phi_cmd) * math.exp(-dt_s / fx.roll_time_constant_s)
        omega = turn_for_bank_rad_s(v_mid, 0.5 * (roll + state.roll_rad))
    else:
        omega = omega_cmd
        roll = bank_for_turn_rad(v_mid, omega)
    if config.is_copter and fx.tilt_coupling:
        omega = omega / math.cos(tilt_rad(v_mid, omega))
    pose = arc(state.pose, omega, dt_s, v_mid)
    return ModelState(pose, v1, omega, roll, line, t1)
