"""What the sans-I/O MAVLink layer hands out: one frozen value per message it understands.

Every value is in the core's frame (x east, y north, heading counter-clockwise from east, turn rate
positive to the left), converted once by the decoder (`avoidd.daemon.protocol.decode`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.daemon.protocol.ranges import BadScan, ScanReceived
from avoidd.frames import GeoOrigin


@dataclass(frozen=True, slots=True)
class Heartbeat:
    custom_mode: int
    base_mode: int
    mav_type: int
    autopilot: int
    system_status: int

    @property
    def armed(self) -> bool:
        return bool(self.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)


@dataclass(frozen=True, slots=True)
class Position:
    """Position (x east, y north, m) and ground velocity (m/s, same axes), at the vehicle's time_boot_ms."""

    x_m: float
    y_m: float
    vx_m_s: float
    vy_m_s: float
    time_boot_ms: int
    source: str

    @property
    def speed_m_s(self) -> float:
        return math.hypot(self.vx_m_s, self.vy_m_s)


@dataclass(frozen=True, slots=True)
class Attitude:
    """Heading (rad, CCW from east), the heading's rate (rad/s, CCW positive; from the body rates), roll and pitch.

    Roll and pitch are MAVLink's (rad; roll positive right wing down).
    """

    heading_rad: float
    turn_rate_rad_s: float
    roll_rad: float
    pitch_rad: float
    time_boot_ms: int


@dataclass(frozen=True, slots=True)
class Home:
    """HOME_POSITION: where home is, geodetic, and its place in the local frame (x east, y north)."""

    lat_deg: float
    lon_deg: float
    alt_m: float
    x_m: float
    y_m: float

    def local_origin(self) -> GeoOrigin:
        """The geodetic point of the local frame's (0, 0): home moved back by its local position."""
        at_home = GeoOrigin(self.lat_deg, self.lon_deg, self.alt_m)
        lat, lon, alt = at_home.to_geodetic(-self.x_m, -self.y_m)
        return GeoOrigin(lat, lon, alt)


@dataclass(frozen=True, slots=True)
class WindEstimate:
    """The autopilot's wind: the air mass's velocity over the ground (east, north, m/s), as WIND or WIND_COV said.

    ArduPilot's WIND gives the direction the wind blows FROM (degrees clockwise from north) and the speed; PX4's
    WIND_COV the velocity (north, east) and its variance (m^2/s^2, nan when not given). `problem` is "" for a
    usable estimate and says what is wrong otherwise (a NaN, a negative speed): such a message becomes an event
    all the same, so that the daemon's wind source can refuse it aloud (avoidd.daemon.wind_source).
    """

    east_m_s: float
    north_m_s: float
    variance_m2_s2: float
    message: str  # "WIND" or "WIND_COV"
    problem: str = ""


@dataclass(frozen=True, slots=True)
class ParamValue:
    name: str
    value: float


@dataclass(frozen=True, slots=True)
class CommandAck:
    command: int
    result: int


@dataclass(frozen=True, slots=True)
class MissionCount:
    """MISSION_COUNT: how many items the autopilot holds of `mission_type` (MAV_MISSION_TYPE_FENCE = 1)."""

    count: int
    mission_type: int


@dataclass(frozen=True, slots=True)
class MissionItem:
    """MISSION_ITEM_INT (or the legacy MISSION_ITEM, its point scaled to 1e-7 degrees): one item as sent."""

    seq: int
    command: int
    frame: int
    param1: float
    x: int  # latitude, 1e-7 degrees
    y: int  # longitude, 1e-7 degrees
    mission_type: int


@dataclass(frozen=True, slots=True)
class MissionAck:
    result: int  # MAV_MISSION_RESULT
    mission_type: int


@dataclass(frozen=True, slots=True)
class CommandRequest:
    """A COMMAND_LONG addressed to avoidd itself (its system id, component 196), from whoever sent it.

    The only frames of other systems that become events: a ground station's, routed to avoidd by the
    autopilot or a router (MAVLink routing by target). The service judges them (`avoidd.daemon.arming`).
    """

    command: int
    params: tuple[float, float, float, float, float, float, float]
    source_sysid: int
    source_compid: int


Event = (
    CommandRequest
    | Heartbeat
    | Position
    | Attitude
    | Home
    | ParamValue
    | CommandAck
    | MissionCount
    | MissionItem
    | MissionAck
    | WindEstimate
    | ScanReceived
    | BadScan
)
