"""The emulated vehicle without any I/O: airframe + autopilot + parameters, stepped in simulated time.

`SimulatedVehicle.advance_to(t)` integrates in fixed steps of
step_s / n (n = ceil(step_s * physics_hz)), so that one trajectory row falls
on every scenario step_s, and applies the setpoint timeout at each step. The
commands (`command_turn_rate`, `command_velocity`, `command_attitude`,
`command_heading`, `request_mode`, `set_armed`, `set_param`) are in the core
frame and SI units; `sim_bridge.vehicle_link` converts MAVLink into them.

What flies is an airframe (`sim_bridge.airframes`): the ideal unicycle, or with
``realism="ardupilot"`` ArduCopter or ArduPlane as fitted to their SITL, which
take a guided setpoint COMMAND_LATENCY_S after it arrives (the autopilot's own
latency, fitted) and serve their parameters as logged (`sim_bridge.realism`).

A vehicle that waits at rest at its start pose (a copter in HOLD until the daemon
takes it) begins its flight when it enters GUIDED: its trajectory and its step grid
start there, so the first row is the start pose and the first step a whole one
(it was a run of 0 m steps, and a partial one).

In wind (the scenario's ``wind:`` block) the airframe flies in a moving air mass
(`sim_bridge.wind`): the start's angle is the course, the trajectory is the ground track
with the heading, the course and the wind, and the autopilot reports its wind estimate
(`reported_wind`, which a test may change or make NaN).

This is the one mutable object of the emulator (the shell around the pure
airframes and `autopilot`); it never reads a clock: callers pass times.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass

from avoidd.errors import InputError
from avoidd.files.scenario import Scenario
from avoidd.vehicle import VehicleLimits, VehicleState
from sim_bridge import autopilot as ap
from sim_bridge.airframes import Airframe, Context, IdealAirframe, Kinematics, realistic_copter, realistic_plane
from sim_bridge.modes import Flavour, Mode, VehicleType, mode_name
from sim_bridge.params import Parameters, default_parameters, limits_from, setpoint_timeout_s
from sim_bridge.realism import Realism, default_realism, logged_parameters, parse_realism
from sim_bridge.vehicle_model import Effects, ModelState, VehicleModelConfig, turn_for_bank_rad_s
from sim_bridge.wind import WindyAirframe, air_mass, check_wind_fits, reported_wind, start_pose

DEFAULT_PHYSICS_HZ = 100.0
FLIGHT_ALTITUDE_M = {VehicleType.COPTER: 20.0, VehicleType.PLANE: 50.0, VehicleType.ROVER: 0.0}
# From a setpoint's arrival to its effect, fitted to the SITL logs (the yaw and the roll steps).
COMMAND_LATENCY_S = {VehicleType.COPTER: 0.059, VehicleType.PLANE: 0.059}


@dataclass(frozen=True, slots=True)
class TrajectoryRow:
    """The vehicle at one scenario step: pose (core frame), speed, heading rate flown, last command received."""

    time_s: float
    x_m: float
    y_m: float
    heading_rad: float
    speed_m_s: float
    turn_rate_rad_s: float
    command_rad_s: float  # the last turn-rate command received (core frame), nan before the first
    mode: str  # the autopilot's own name of its mode
    armed: bool
    course_rad: float = math.nan  # wind: the direction of the ground velocity (CCW from east; nan at rest)
    wind_east_m_s: float = 0.0  # wind: the air mass's velocity over the ground
    wind_north_m_s: float = 0.0


class SimulatedVehicle:
    """One vehicle flying `scenario` from its start pose, as `flavour` would."""

    def __init__(
        self,
        scenario: Scenario,
        flavour: Flavour,
        *,
        mode: Mode = Mode.GUIDED,
        armed: bool = True,
        effects: Effects | None = None,
        physics_hz: float = DEFAULT_PHYSICS_HZ,
        delay_s: float | None = None,
        realism: Realism | str | None = Realism.IDEAL,  # None: `default_realism` (the emulator's default)
        altitude_m: float | None = None,
    ) -> None:
        if not (math.isfinite(physics_hz) and physics_hz > 0.0):
            raise InputError("physics_hz", f"must be a positive number, got {physics_hz!r}")
        self.scenario = scenario
        self.flavour = flavour
        self.effects = effects or Effects()
        if realism is None:  # an ArduPilot plane is ArduPlane, unless effects of the ideal unicycle are asked for
            plain = self.effects.ideal and delay_s is None
            realism = default_realism(flavour) if plain else Realism.IDEAL
        self.realism = parse_realism(realism, flavour)
        if self.realistic and (not self.effects.ideal or delay_s is not None):
            raise InputError(
                "--realism ardupilot",
                "brings its own fitted dynamics: --tilt-coupling, --accel-limit, --roll-lag and --delay-s "
                "apply to --realism ideal only",
            )
        base = scenario.limits
        if delay_s is not None:
            base = VehicleLimits(
                base.speed_m_s, base.max_turn_rate_rad_s, float(delay_s), base.step_s, base.tolerance_m
            )
        self._base_limits = base
        vtype = flavour.vehicle_type
        if self.realistic:
            self.params: Parameters = logged_parameters(vtype)
        else:
            self.params = default_parameters(flavour, base, self.effects.accel_limit_m_s2)
        self.limits = limits_from(self.params, base)
        self.substeps = max(1, math.ceil(base.step_s * physics_hz - 1e-9))
        self.dt_s = base.step_s / self.substeps
        self.autopilot = ap.AutopilotState(mode, armed)
        self.latency_s = COMMAND_LATENCY_S.get(vtype, 0.0) if self.realistic else 0.0
        alt = FLIGHT_ALTITUDE_M[vtype] if altitude_m is None else float(altitude_m)
        check_wind_fits(scenario, flavour, self.realistic)
        self.start_pose = start_pose(scenario)  # in wind the nose is turned into it: the start's angle is the course
        self.airframe: Airframe = self._airframe(self.start_pose, mode, armed, alt)
        air = air_mass(scenario)
        if air is not None:
            self.airframe = WindyAirframe(self.airframe, air)
        self.reported_wind = reported_wind(scenario)  # what WIND / WIND_COV say (east, north, m/s)
        self.last_command_rad_s: float | None = None
        self.last_heading_target_rad: float | None = None
        self._pending: collections.deque[tuple[float, ap.Setpoint]] = collections.deque()
        self._t0_s = 0.0  # the step grid's origin: 0, or when a vehicle waiting at its start entered GUIDED
        self._k = 0
        self._waiting = mode is not Mode.GUIDED  # at rest at the start, the flight not begun
        self._rows: list[TrajectoryRow] = [self._row()]

    def _airframe(self, start: VehicleState, mode: Mode, armed: bool, altitude_m: float) -> Airframe:
        vtype = self.flavour.vehicle_type
        if self.realism is Realism.ARDUPILOT and vtype is VehicleType.COPTER:
            return realistic_copter(start, self.params, mode, altitude_m)
        if self.realism is Realism.ARDUPILOT:
            return realistic_plane(start, self.params, mode, armed, altitude_m)
        config = VehicleModelConfig(
            self.effects, is_plane=vtype is VehicleType.PLANE, is_copter=vtype is VehicleType.COPTER
        )
        sc = self.scenario
        first = ap.demand(
            self.autopilot, self.flavour, start, self.limits, sc.target, self._home(), sc.arrival_radius_m
        )
        return IdealAirframe(ModelState(start, speed_m_s=first.speed_m_s), config, altitude_m)

    # -- reading ------------------------------------------------------------------------------------
    @property
    def realistic(self) -> bool:
        return self.realism is not Realism.IDEAL

    @property
    def model(self) -> ModelState:
        """Pose, speed, heading rate and bank as the unicycle's state (the realistic airframes' too)."""
        return self.airframe.model

    @property
    def kinematics(self) -> Kinematics:
        return self.airframe.kinematics

    @property
    def time_s(self) -> float:
        return self._t0_s + self._k * self.dt_s

    @property
    def mode(self) -> Mode:
        return self.autopilot.mode

    @property
    def armed(self) -> bool:
        return self.autopilot.armed

    @property
    def mode_name(self) -> str:
        return mode_name(self.flavour, self.autopilot.mode)

    @property
    def ignored_setpoints(self) -> int:
        return self.autopilot.ignored_setpoints

    @property
    def trajectory(self) -> tuple[TrajectoryRow, ...]:
        """One row per scenario step_s from t = 0, as integrated."""
        return tuple(self._rows)

    @property
    def setpoint_timeout_s(self) -> float:
        return setpoint_timeout_s(self.params, self.flavour)

    # -- time ---------------------------------------------------------------------------------------
    def advance_to(self, t_s: float) -> None:
        """Integrate in whole fixed steps up to simulated time `t_s` (a partial step waits for the next call)."""
        timeout = self.setpoint_timeout_s
        sc = self.scenario
        target, home, arrival = sc.target, self._home(), sc.arrival_radius_m
        t0, dt = self._t0_s, self.dt_s
        while t0 + (self._k + 1) * dt <= t_s + 1e-9:
            now = t0 + self._k * dt
            while self._pending and self._pending[0][0] <= now + 1e-9:
                self.airframe = self.airframe.take(self._pending.popleft()[1], now)
            self.autopilot = ap.check_timeout(self.autopilot, now, timeout, self.flavour)
            self._k += 1
            ctx = Context(self.autopilot, self.flavour, now, t0 + self._k * dt, self.limits, target, home, arrival)
            self.airframe = self.airframe.step(self.dt_s, ctx)
            if self._k % self.substeps == 0:
                self._rows.append(self._row())

    def kinematics_at(self, t_s: float) -> Kinematics:
        """The vehicle at `t_s`, between its last physics step (`time_s`) and the next, without stepping it.

        What the telemetry reports at `t_s`, as an autopilot's estimator predicts its state to the time it
        sends it (ArduPilot's EKF output predictor): the ideal unicycle flown exactly from its last step
        (its delay line and setpoints included, eq. 3.22), the fitted airframes extrapolated by their ground
        velocity and heading rate (second order in the step: U omega dt^2 / 2, 0.1 mm at 22 m/s). The last
        step's pose reported at `t_s` lagged its stamp by up to one physics step (docs/timing.md)."""
        k = self.kinematics
        dt = t_s - self.time_s
        if abs(dt) <= 1e-9:
            return k
        if dt > 0.0 and isinstance(self.airframe, IdealAirframe):
            sc, now = self.scenario, self.time_s
            ctx = Context(self.autopilot, self.flavour, now, t_s, self.limits, sc.target, self._home(),
                          sc.arrival_radius_m)  # fmt: skip
            return self.airframe.step(dt, ctx).kinematics
        p = k.pose
        pose = VehicleState(p.x_m + k.v_east_m_s * dt, p.y_m + k.v_north_m_s * dt,
                            p.heading_rad + k.turn_rate_rad_s * dt)  # fmt: skip
        return k._replace(pose=pose, altitude_m=k.altitude_m + k.climb_m_s * dt)

    # -- commands (core frame, SI) ------------------------------------------------------------------
    def command_turn_rate(self, now_s: float, turn_rate_rad_s: float) -> bool:
        """A turn-rate setpoint (CCW positive); True if taken (GUIDED and armed)."""
        self.last_command_rad_s = turn_rate_rad_s
        return self._offer(ap.Setpoint(now_s, turn_rate_rad_s=turn_rate_rad_s))

    def command_velocity(
        self, now_s: float, v_east_m_s: float, v_north_m_s: float, turn_rate_rad_s: float | None
    ) -> bool:
        """A velocity (and yaw-rate, if given) setpoint, as ArduCopter takes it in GUIDED; True if taken."""
        if turn_rate_rad_s is not None:
            self.last_command_rad_s = turn_rate_rad_s
        sp = ap.Setpoint(now_s, turn_rate_rad_s=turn_rate_rad_s or 0.0, velocity_en_m_s=(v_east_m_s, v_north_m_s),
                         turn_rate_given=turn_rate_rad_s is not None)  # fmt: skip
        return self._offer(sp)

    def command_attitude(self, now_s: float, attitude: ap.AttitudeSetpoint, roll_rad: float) -> bool:
        """A SET_ATTITUDE_TARGET as ArduPlane takes it (`roll_rad`: its roll, right wing down); True if taken."""
        self.last_command_rad_s = -turn_for_bank_rad_s(max(self.kinematics.airspeed_m_s, 1e-3), roll_rad)
        return self._offer(ap.Setpoint(now_s, turn_rate_rad_s=self.last_command_rad_s, attitude=attitude))

    def command_heading(
        self, now_s: float, heading_rad: float, max_turn_rate_rad_s: float | None = None,
        lateral_accel_m_s2: float | None = None,
    ) -> bool:  # fmt: skip
        """A heading target (CCW from east), turned to at most `max_turn_rate_rad_s`; True if taken."""
        self.last_heading_target_rad = heading_rad
        return self._offer(ap.Setpoint(now_s, heading_rad=heading_rad, max_turn_rate_rad_s=max_turn_rate_rad_s,
                                       lateral_accel_m_s2=lateral_accel_m_s2))  # fmt: skip

    def ignore_setpoint(self) -> None:
        """A setpoint this vehicle does not take in any mode (e.g. velocity for a plane): counted."""
        self.autopilot = ap.count_ignored(self.autopilot)

    def request_mode(self, now_s: float, mode: Mode) -> ap.Outcome:
        self.autopilot, outcome = ap.request_mode(self.autopilot, mode, now_s, self.flavour, self.setpoint_timeout_s)
        if outcome is ap.Outcome.ACCEPTED:
            self._pending.clear()  # a setpoint still in flight belongs to the mode left
            if mode is Mode.GUIDED and self._waiting:
                self._begin(now_s)
        return outcome

    def set_armed(self, armed: bool) -> None:
        self.autopilot = ap.set_armed(self.autopilot, armed)

    def set_param(self, name: str, value: float) -> None:
        """Set a parameter; InputError (nothing changed) if unknown, out of range, or the limits it gives are bad."""
        params = self.params.with_value(name, value)
        limits = limits_from(params, self._base_limits)
        self.airframe = self.airframe.with_parameters(params)
        self.params, self.limits = params, limits

    # -- internals ----------------------------------------------------------------------------------
    def _begin(self, now_s: float) -> None:
        """The flight begins now if the vehicle still stands at its start: the trajectory and its grid start here."""
        self._waiting = False
        k = self.kinematics
        if k.speed_m_s == 0.0 and k.pose == self.start_pose:
            # on a whole millisecond (at most 1 ms before now): the telemetry's time_boot_ms of a
            # physics step is then exact, not rounded, when the step is a whole number of ms
            self._t0_s, self._k = math.floor(now_s * 1000.0 + 1e-6) / 1000.0, 0
            if isinstance(self.airframe, WindyAirframe):
                self.airframe = self.airframe.restarted(now_s)
            self._rows = [self._row()]

    def _home(self) -> tuple[float, float]:
        return (self.scenario.start.x_m, self.scenario.start.y_m)

    def _offer(self, setpoint: ap.Setpoint) -> bool:
        before = self.autopilot.ignored_setpoints
        self.autopilot = ap.offer_setpoint(self.autopilot, setpoint)
        taken = self.autopilot.ignored_setpoints == before
        if taken and self.realistic:
            self._pending.append((setpoint.received_s + self.latency_s, setpoint))
        return taken

    @property
    def windy(self) -> bool:
        return isinstance(self.airframe, WindyAirframe)

    def _row(self) -> TrajectoryRow:
        m = self.airframe.model
        cmd = self.last_command_rad_s
        k = self.kinematics
        course = math.atan2(k.v_north_m_s, k.v_east_m_s) if k.speed_m_s > 0.0 else math.nan
        wind = self.airframe.wind_m_s if isinstance(self.airframe, WindyAirframe) else (0.0, 0.0)
        return TrajectoryRow(
            self.time_s,
            m.pose.x_m,
            m.pose.y_m,
            m.pose.heading_rad,
            m.speed_m_s,
            m.turn_rate_rad_s,
            math.nan if cmd is None else cmd,
            self.mode_name,
            self.autopilot.armed,
            course,
            *wind,
        )
