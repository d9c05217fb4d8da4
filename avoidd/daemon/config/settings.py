"""What a configuration file becomes: one frozen dataclass per section, and `Config`, which holds them.

`Config.limits` is the supervisor's `VehicleLimits` from the vehicle section, with the tick period as
the sampling time tau and eps (when not given) `VehicleLimits.default_tolerance_m(U, T_d, tau)`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from avoidd.daemon.arming import ArmingConfig
from avoidd.daemon.config.ranges import RangeSensingConfig
from avoidd.daemon.protocol import Autopilot, VehicleType
from avoidd.daemon.recording import RecordingConfig
from avoidd.daemon.transport import Endpoint
from avoidd.errors import InputError
from avoidd.files.scenario import Scenario
from avoidd.files.signing import SigningConfig
from avoidd.files.worldfiles import GeoWorld
from avoidd.frames import GeoOrigin
from avoidd.geometry.obstacles import Obstacle
from avoidd.vehicle import VehicleLimits
from avoidd.wind.model import Wind

FROM_AUTOPILOT = "from_autopilot"
# The daemon's missions: point-and-go to the target, the planner's route to it (#11), the autopilot's own.
MISSIONS = ("point_and_go", "route", "autopilot")


@dataclass(frozen=True)
class AutopilotConfig:
    flavour: Autopilot = Autopilot.ARDUPILOT
    type: VehicleType = VehicleType.COPTER
    sysid: int = 1
    compid: int = 1


@dataclass(frozen=True)
class VehicleConfig:
    """U, omega_max (None: from the autopilot's acceleration limit), T_d, eps (None: auto)."""

    speed_m_s: float
    max_turn_rate_rad_s: float | None
    delay_s: float = 0.0
    tolerance_m: float | None = None


DEFAULT_TICK_HZ = 50.0
ARDUPLANE_TICK_HZ = 25.0  # ArduPlane streams at most 0.8 SCHED_LOOP_RATE (50): 25 Hz is the regular rate below


@dataclass(frozen=True)
class Rates:
    tick_hz: float = DEFAULT_TICK_HZ  # not given: 50 Hz, on ArduPlane 25 Hz (the loader decides)
    heartbeat_hz: float = 1.0


@dataclass(frozen=True)
class SetpointConfig:
    profile: str = "velocity_yaw_rate"  # velocity_yaw_rate | bank_angle | heading
    frame: str = "body_ned"  # body_ned | local_ned (velocity_yaw_rate only)
    backend: str = "pymavlink"  # pymavlink | mavsdk (PX4 offboard, VelocityBodyYawspeed)
    mavsdk_address: str = "udpin://0.0.0.0:14541"
    turn_efficiency: float | None = None  # planes: psi_dot / (g tan(phi) / V); None (auto): 0.70 ArduPlane, 1 PX4
    guided_p: float | None = None  # heading profile: ArduPlane's GUIDED_P (cdeg/rad); None: read from the autopilot


@dataclass(frozen=True)
class Failsafe:
    telemetry_timeout_s: float = 0.5
    heartbeat_timeout_s: float = 3.0
    send_failure_timeout_s: float = 10.0
    takeover_timeout_s: float = 3.0
    latency_budget_s: float | None = None  # None: what epsilon leaves, (eps - U tau / 2) / U


@dataclass(frozen=True)
class Conformance:
    speed_tolerance: float = 0.15  # |U_measured - U| / U
    turn_rate_tolerance: float = 0.2  # |omega_measured - omega_commanded| / omega_max, averaged over window_s
    crab_tolerance_rad: float = 0.1  # |track - heading|: the unicycle flies along its heading
    window_s: float = 2.0
    on_departure: str = "widen"  # widen | refuse
    close_rate_loop: bool = True
    recover_below: float = 0.7  # conforms again once both deviations are below this fraction of their tolerance
    recover_time_constant_s: float = 10.0  # a widened margin returns to epsilon with this time constant
    accel_m_s2: float | None = None  # the speed a vehicle can reach: None (auto) from the autopilot, else U omega_max
    position_noise_m: float = 5.0  # jumps (docs/link.md): how far a position may wander between two samples
    heading_noise_rad: float = 0.1  # jumps: how far a heading may wander between two samples


@dataclass(frozen=True)
class LoggingConfig:
    level: str = "info"
    file: Path | None = None


@dataclass(frozen=True)
class WorldConfig:
    """`world: {scenario: FILE, files: [{path, origin: [lat, lon]}], fence: true, fence_refresh_s: 30}`.

    `files` are GeoJSON or QGroundControl .plan files (avoidd.files.worldfiles); each origin is the geodetic
    point at the local frame's (0, 0), by default the configuration's `origin`. `obstacles` are the
    files' own, in the local frame (the scenario's are `Config.scenario`'s). With `fence` the
    autopilot's fence is downloaded over MAVLink and added to them (avoidd.daemon.fence).
    """

    scenario: Scenario | None = None
    files: tuple[tuple[str, GeoWorld, GeoOrigin | None], ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    fence: bool = False
    fence_refresh_s: float = 30.0
    ranges: RangeSensingConfig | None = None  # sensing: mavlink (avoidd.daemon.config.ranges): no scenario then


@dataclass(frozen=True)
class WindConfig:
    """`wind:` (avoidd.daemon.config.wind): the source, the configured wind (None: none), the gusts and the
    autopilot estimate's error bound, hysteresis and staleness (docs/wind.md, section 12)."""

    source: str = "autopilot"  # autopilot | configured
    configured: Wind | None = None
    gust_m_s: float = 0.0
    gust_rise_s: float = 2.0
    estimate_uncertainty_m_s: float = 1.0
    hysteresis_m_s: float = 0.5
    stale_s: float = 2.0


@dataclass(frozen=True)
class Config:
    connection: str
    endpoint: Endpoint
    autopilot: AutopilotConfig = field(default_factory=AutopilotConfig)
    own_sysid: int | None = None
    vehicle: VehicleConfig | None = None  # None: the world scenario's vehicle
    mission: str = "route"  # a file without the key: world.scenario's mission, or route (loader.py)
    arming: ArmingConfig = field(default_factory=ArmingConfig)  # who lets avoidd command (avoidd.daemon.arming)
    target: tuple[float, float] | None = None
    scenario: Scenario | None = None
    world: WorldConfig = field(default_factory=WorldConfig)
    signing: SigningConfig | None = None
    origin: tuple[float, float, float] | None = None  # (lat, lon, alt); None: the vehicle's home
    position_source: str = "global"
    rates: Rates = field(default_factory=Rates)
    setpoint: SetpointConfig = field(default_factory=SetpointConfig)
    failsafe: Failsafe = field(default_factory=Failsafe)
    conformance: Conformance = field(default_factory=Conformance)
    logging: LoggingConfig = field(default_factory=LoggingConfig)
    recording: RecordingConfig = field(default_factory=RecordingConfig)
    wind: WindConfig | None = None  # None: calm air (refused when the world scenario is windy)
    source: str = "<config>"

    @property
    def tick_s(self) -> float:
        return 1.0 / self.rates.tick_hz

    def vehicle_config(self) -> VehicleConfig:
        """The vehicle section, or the scenario's vehicle (`vehicle: from_scenario`): its U, omega_max, T_d, and
        its eps when the file gives one; a scenario's `tolerance_m: auto` is auto here too, the rule applied at
        the daemon's own tick, not at the file's step_s (docs/timing.md)."""
        if self.vehicle is not None:
            return self.vehicle
        assert self.scenario is not None
        sc = self.scenario
        lim = sc.limits
        return VehicleConfig(
            lim.speed_m_s, lim.max_turn_rate_rad_s, lim.delay_s, None if sc.tolerance_auto else lim.tolerance_m
        )

    def limits(self, max_turn_rate_rad_s: float | None = None) -> VehicleLimits:
        """The supervisor's limits: tau is the tick period; omega_max the configured one or the one given."""
        v = self.vehicle_config()
        w = max_turn_rate_rad_s if max_turn_rate_rad_s is not None else v.max_turn_rate_rad_s
        if w is None:
            raise InputError(f"{self.source}: vehicle.max_turn_rate_rad_s", "is from_autopilot and not known yet")
        tau = self.tick_s
        eps = (
            v.tolerance_m
            if v.tolerance_m is not None
            else VehicleLimits.default_tolerance_m(v.speed_m_s, v.delay_s, tau)
        )
        try:
            return VehicleLimits(float(v.speed_m_s), float(w), float(v.delay_s), tau, float(eps))
        except InputError as e:
            raise InputError(
                f"{self.source}: {e.where}", f"{e.message} (with tick_hz {self.rates.tick_hz:g})"
            ) from None
