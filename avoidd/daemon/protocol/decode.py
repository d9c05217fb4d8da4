"""Bytes in, events out: one pymavlink message from the configured autopilot made an event, or nothing.

`decode` is the message-by-message half of `Connection.receive_data` (which parses the bytes and drops
foreign and malformed frames): telemetry converted to the core's frame with `avoidd.frames`, once.
ATTITUDE's turn rate is the heading's own rate (`heading_rate_rad_s`), not the body-axis yawspeed.
Values that are not finite or out of range become no event and are counted in `Stats.invalid`;
messages it does not use are counted in `Stats.ignored`; a GLOBAL_POSITION_INT before the local
frame's origin is known is dropped and counted in `Stats.no_origin`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.daemon.protocol.events import (
    Attitude,
    CommandAck,
    Event,
    Heartbeat,
    Home,
    MissionAck,
    MissionCount,
    MissionItem,
    ParamValue,
    Position,
    WindEstimate,
)
from avoidd.frames import GeoOrigin, heading_from_yaw, local_from_ned, turn_rate_from_yaw_rate
from avoidd.wind.model import air_velocity_from_meteorological

MAX_SPEED_M_S = 1000.0
MAX_LOCAL_M = 1.0e7
MAX_PITCH_RAD = math.radians(85.0)  # steeper, the heading is not defined well enough to fly by


@dataclass
class Stats:
    """Counters of what came in: accepted events, foreign frames, malformed frames, invalid values."""

    frames: int = 0
    events: int = 0
    foreign: int = 0
    malformed: int = 0
    invalid: int = 0
    ignored: int = 0
    no_origin: int = 0
    sent: int = 0
    rejected_signature: int = 0  # signing required: unsigned (or badly signed) frames dropped
    unsigned_accepted: int = 0  # signing with allow_unsigned: unsigned frames let through


def decode(t: str, m: mavlink.MAVLink_message, origin: GeoOrigin | None, stats: Stats) -> Event | None:  # noqa: C901
    """The event of message `m` of type `t` (one case per message), positions around `origin`; counted in `stats`."""
    if t == "HEARTBEAT":
        if m.type == mavlink.MAV_TYPE_GCS:
            stats.ignored += 1
            return None
        return Heartbeat(m.custom_mode, m.base_mode, m.type, m.autopilot, m.system_status)
    if t == "GLOBAL_POSITION_INT":
        lat, lon = m.lat * 1e-7, m.lon * 1e-7
        vn, ve = m.vx * 0.01, m.vy * 0.01
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0) or (m.lat == 0 and m.lon == 0):
            return _invalid(stats)
        if math.hypot(vn, ve) > MAX_SPEED_M_S:
            return _invalid(stats)
        if origin is None:
            stats.no_origin += 1
            return None
        x, y = origin.to_local(lat, lon, m.alt * 1e-3)
        vx, vy = local_from_ned(vn, ve)
        return Position(x, y, vx, vy, m.time_boot_ms, "global")
    if t == "LOCAL_POSITION_NED":
        if not _finite(m.x, m.y, m.vx, m.vy) or max(abs(m.x), abs(m.y)) > MAX_LOCAL_M:
            return _invalid(stats)
        if math.hypot(m.vx, m.vy) > MAX_SPEED_M_S:
            return _invalid(stats)
        x, y = local_from_ned(m.x, m.y)
        vx, vy = local_from_ned(m.vx, m.vy)
        return Position(x, y, vx, vy, m.time_boot_ms, "local")
    if t == "ATTITUDE":
        rates = (m.pitchspeed, m.yawspeed)
        if not _finite(m.yaw, m.roll, m.pitch, *rates) or abs(m.yaw) > 2 * math.pi or max(map(abs, rates)) > 100.0:
            return _invalid(stats)
        if abs(m.pitch) > MAX_PITCH_RAD or abs(m.roll) > math.pi:
            return _invalid(stats)
        psi_dot = heading_rate_rad_s(m.roll, m.pitch, m.pitchspeed, m.yawspeed)
        return Attitude(heading_from_yaw(m.yaw), turn_rate_from_yaw_rate(psi_dot), m.roll, m.pitch, m.time_boot_ms)
    if t == "HOME_POSITION":
        lat, lon = m.latitude * 1e-7, m.longitude * 1e-7
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0) or not _finite(m.x, m.y):
            return _invalid(stats)
        hx, hy = local_from_ned(m.x, m.y)
        return Home(lat, lon, m.altitude * 1e-3, hx, hy)
    if t == "PARAM_VALUE":
        if not math.isfinite(m.param_value):
            return _invalid(stats)
        name = m.param_id if isinstance(m.param_id, str) else m.param_id.decode("ascii", "replace")
        return ParamValue(name.rstrip("\x00"), float(m.param_value))
    if t == "COMMAND_ACK":
        return CommandAck(m.command, m.result)
    if t == "MISSION_COUNT":
        return MissionCount(m.count, m.mission_type)
    if t in ("MISSION_ITEM_INT", "MISSION_ITEM"):
        if not _finite(m.param1, float(m.x), float(m.y)):
            return _invalid(stats)
        scale = 1 if t == "MISSION_ITEM_INT" else 10_000_000
        x, y = round(m.x * scale), round(m.y * scale)
        return MissionItem(m.seq, m.command, m.frame, float(m.param1), x, y, m.mission_type)
    if t == "MISSION_ACK":
        return MissionAck(m.type, m.mission_type)
    if t in ("WIND", "WIND_COV"):
        return _wind(t, m, stats)
    stats.ignored += 1
    return None


def heading_rate_rad_s(roll_rad: float, pitch_rad: float, q_rad_s: float, r_rad_s: float) -> float:
    """The rate of the Euler yaw (clockwise): psi_dot = (q sin(phi) + r cos(phi)) / cos(theta).

    ATTITUDE's yawspeed is the body-axis rate r, not the heading's rate: a plane banked 30 deg
    reports r = 0.866 psi_dot (ArduPlane SITL: 0.160 rad/s while its heading turned at 0.184), a
    copter pitched 29 deg forward reports psi_dot cos(29 deg) (ArduCopter SITL: heading rate 1.15 x
    the commanded yaw rate, yawspeed 1.0 x). The kinematics of the Z-Y-X Euler angles give the
    heading's own rate from the body rates q (pitchspeed) and r.

    >>> round(heading_rate_rad_s(math.radians(30.0), 0.0, 0.091, 0.160), 3)
    0.184
    """
    return (q_rad_s * math.sin(roll_rad) + r_rad_s * math.cos(roll_rad)) / math.cos(pitch_rad)


def _wind(t: str, m: mavlink.MAVLink_message, stats: Stats) -> WindEstimate:
    """WIND (direction FROM, deg clockwise from north; speed) or WIND_COV (wind_x north, wind_y east) as the air
    mass's velocity (east, north); an estimate that is not finite or out of range carries its `problem` (counted)."""
    if t == "WIND":
        speed, direction = float(m.speed), float(m.direction)
        bad = "" if _finite(speed, direction) else "speed or direction not finite"
        bad = bad or ("" if 0.0 <= speed <= MAX_SPEED_M_S else f"speed {speed:g} m/s out of range")
        east, north = air_velocity_from_meteorological(speed, direction % 360.0) if not bad else (math.nan, math.nan)
        var = math.nan
    else:
        east, north = local_from_ned(float(m.wind_x), float(m.wind_y))
        var = float(m.var_horiz)
        bad = "" if _finite(east, north) else "wind_x or wind_y not finite"
        bad = bad or ("" if math.hypot(east, north) <= MAX_SPEED_M_S else "wind out of range")
        bad = bad or ("" if math.isnan(var) or (math.isfinite(var) and var >= 0.0) else f"var_horiz {var:g}")
    if bad:
        stats.invalid += 1
    return WindEstimate(east, north, var, t, bad)


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _invalid(stats: Stats) -> Event | None:
    """Nothing: the value was not finite or out of range (counted)."""
    stats.invalid += 1
    return None
