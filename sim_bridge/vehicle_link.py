"""The emulator's MAVLink side, sans I/O: bytes in -> replies out, and the telemetry due at a time.

`VehicleLink.receive(data, source, now_s)` decodes with pymavlink's generated
codec (one parser per source, so interleaved streams do not mix), applies each
message to the `SimulatedVehicle` and returns the encoded replies;
`VehicleLink.poll(now_s)` returns the periodic telemetry due by `now_s`. The
caller owns the sockets and the clock (`sim_bridge.emulator`). What is sent is
encoded by `sim_bridge.telemetry`; parameters, the fence and FTP are
`sim_bridge.microservices`; setpoints, commands and stream rates are here.

Setpoints are converted here, once (with `avoidd.frames`): MAVLink yaw is
clockwise from north, the core's heading counter-clockwise from east; a
positive MAVLink yaw rate is a right turn, a negative core turn rate. With
``realism="ardupilot"`` the vehicle takes them as ArduPilot does: a copter the
velocity (rotated from the body frame by the heading at arrival) with the yaw
rate, a plane SET_ATTITUDE_TARGET by its type_mask (`sim_bridge.plane_guided`);
and stream intervals shorter than 1 / (0.8 SCHED_LOOP_RATE) are refused
(MAV_RESULT_DENIED and a STATUSTEXT naming the message), the stream unchanged.

Malformed bytes, messages for other systems and messages it has no use for
are dropped and counted in `counters`.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.errors import InputError
from avoidd.frames import GeoOrigin, heading_from_yaw, local_from_ned, turn_rate_from_yaw_rate
from sim_bridge.autopilot import AttitudeSetpoint, Outcome
from sim_bridge.microservices import Microservices
from sim_bridge.modes import mode_from_custom
from sim_bridge.plane_guided import euler_from_quaternion, forced_axes
from sim_bridge.realism import min_interval_s
from sim_bridge.routing import for_the_vehicle
from sim_bridge.simulated_vehicle import SimulatedVehicle
from sim_bridge.telemetry import ONE_SHOT, OWN_STREAMS, STREAMS, Telemetry, default_intervals
from sim_bridge.vehicle_model import turn_for_bank_rad_s

RESULT = {
    Outcome.ACCEPTED: mavlink.MAV_RESULT_ACCEPTED,
    Outcome.DENIED: mavlink.MAV_RESULT_DENIED,
    Outcome.TEMPORARILY_REJECTED: mavlink.MAV_RESULT_TEMPORARILY_REJECTED,
}
# SET_POSITION_TARGET_*.type_mask bits, SET_ATTITUDE_TARGET.type_mask bits
POS_TM_VELOCITY_IGNORE = 0x38
POS_TM_YAW_RATE_IGNORE = 0x800
ATT_TM_YAW_RATE_IGNORE = 0x04
SETPOINT_FRAMES = (mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_BODY_NED, mavlink.MAV_FRAME_BODY_OFFSET_NED)
MSG_SET_MODE = 11
QUIET = {"HEARTBEAT", "MISSION_ACK", "TIMESYNC", "SYSTEM_TIME", "PING", "REQUEST_DATA_STREAM"}


class _Outbox:
    """The file pymavlink's MAVLink.send writes into; we hand the bytes to the transport."""

    def __init__(self) -> None:
        self.chunks: list[bytes] = []

    def write(self, data: bytes) -> None:
        self.chunks.append(bytes(data))

    def take(self) -> list[bytes]:
        out, self.chunks = self.chunks, []
        return out


@dataclass(frozen=True, slots=True)
class LinkConfig:
    origin: GeoOrigin
    rate_hz: float = 50.0
    system_id: int = 1
    component_id: int = 1

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rate_hz) and 0.0 < self.rate_hz <= 1000.0):
            raise InputError("--rate-hz", f"must be a number in (0, 1000], got {self.rate_hz!r}")


class VehicleLink:
    """MAVLink for one `SimulatedVehicle` (system 1, component 1, like an autopilot)."""

    def __init__(self, vehicle: SimulatedVehicle, config: LinkConfig) -> None:
        self.vehicle = vehicle
        self.config = config
        self.flavour = vehicle.flavour
        self._outbox = _Outbox()
        self._mav = mavlink.MAVLink(self._outbox, srcSystem=config.system_id, srcComponent=config.component_id)
        self._parsers: dict[object, mavlink.MAVLink] = {}
        self._signing: tuple[bytes, bool] | None = None  # (key, allow_unsigned) once enable_signing was called
        self.intervals_s: dict[str, float | None] = default_intervals(vehicle, config.rate_hz)
        self._defaults = dict(self.intervals_s)
        self._due_s: dict[str, float] = {}
        self.counters: Counter[str] = Counter()
        self.telemetry = Telemetry(self._mav, vehicle, config.origin, config.system_id)
        self._services = Microservices(self._mav, vehicle, config.origin, self.counters)

    def enable_signing(
        self, key: bytes, timestamp_10us: int, *, link_id: int = 0, allow_unsigned: bool = False
    ) -> None:
        """MAVLink 2 signing: sign what the vehicle sends; drop unsigned frames unless `allow_unsigned`."""
        sig = self._mav.signing
        sig.secret_key, sig.link_id, sig.sign_outgoing, sig.timestamp = bytes(key), link_id, True, timestamp_10us
        self._signing = (bytes(key), allow_unsigned)
        for p in self._parsers.values():
            self._sign_parser(p)

    def _sign_parser(self, p: mavlink.MAVLink) -> mavlink.MAVLink:
        if self._signing is not None:
            p.signing.secret_key = self._signing[0]
            p.signing.timestamp = self._mav.signing.timestamp
            p.signing.allow_unsigned_callback = (lambda mav, msg_id: True) if self._signing[1] else None
        return p

    # -- the two entry points -------------------------------------------------------------------------
    def receive(self, data: bytes, source: object, now_s: float, *, datagram: bool = False) -> list[bytes]:
        """Decode `data` from `source`, act on it at `now_s`, and return the encoded replies.

        With `datagram` (UDP) a message never spans two packets, so bytes left
        over at the end of one are dropped (counted as bad_data) instead of
        swallowing the start of the next.
        """
        parser = self._parsers.get(source)
        if parser is None:
            parser = self._parsers[source] = self._sign_parser(_parser())
        try:
            msgs = parser.parse_buffer(data) or []
        except mavlink.MAVError:
            self.counters["bad_data"] += 1
            msgs = []
        if datagram and parser.buf_len() > 0:
            self.counters["bad_data"] += 1
            self._parsers[source] = self._sign_parser(_parser())
        for msg in msgs:
            self._dispatch(msg, now_s)
        return self._outbox.take()

    def poll(self, now_s: float) -> list[bytes]:
        """The periodic messages due by `now_s`, encoded."""
        for name, interval in self.intervals_s.items():
            if interval is None:
                continue
            due = self._due_s.get(name, now_s)
            if now_s + 1e-9 >= due:
                self.telemetry.send(name, now_s)
                due += interval
                self._due_s[name] = due if due > now_s else now_s + interval
        return self._outbox.take()

    def next_due_s(self, now_s: float) -> float:
        """When the next periodic message is due (`now_s` for a stream not yet scheduled; inf for none)."""
        dues = [self._due_s.get(n, now_s) for n, i in self.intervals_s.items() if i is not None]
        return min(dues, default=math.inf)

    # -- dispatch ---------------------------------------------------------------------------------------
    def _dispatch(self, msg: mavlink.MAVLink_message, now_s: float) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            self.counters["bad_data"] += 1
            return
        if not for_the_vehicle(msg, self.config.system_id, self.config.component_id):  # another's (routing)
            self.counters["not_for_us"] += 1
            return
        handler = getattr(self, f"_on_{kind.lower()}", None)
        service = self._services.handler(kind) if handler is None else None
        if handler is None and service is None:
            self.counters["quiet" if kind in QUIET else "unhandled"] += 1
            return
        self.counters[kind] += 1
        if handler is not None:
            handler(msg, now_s)
        elif service is not None:
            service(msg)

    # setpoints
    def _on_set_position_target_local_ned(self, m: mavlink.MAVLink_message, now_s: float) -> None:
        v = self.vehicle
        if v.flavour.is_plane or m.coordinate_frame not in SETPOINT_FRAMES:
            v.ignore_setpoint()  # ArduPlane takes no velocity setpoints
            return
        yaw_rate = m.yaw_rate if not m.type_mask & POS_TM_YAW_RATE_IGNORE and math.isfinite(m.yaw_rate) else None
        velocity = None
        if not m.type_mask & POS_TM_VELOCITY_IGNORE and math.isfinite(m.vx) and math.isfinite(m.vy):
            if m.coordinate_frame == mavlink.MAV_FRAME_LOCAL_NED:
                velocity = local_from_ned(m.vx, m.vy)
            else:  # body x forward, y right, rotated by the heading now (as ArduCopter does at arrival)
                h = v.kinematics.pose.heading_rad
                velocity = (m.vx * math.cos(h) + m.vy * math.sin(h), m.vx * math.sin(h) - m.vy * math.cos(h))
        turn = None if yaw_rate is None else turn_rate_from_yaw_rate(yaw_rate)
        if v.realistic:
            if velocity is None:
                v.ignore_setpoint()
            else:
                v.command_velocity(now_s, velocity[0], velocity[1], turn)
        elif turn is not None:
            v.command_turn_rate(now_s, turn)
        elif velocity is not None and math.hypot(*velocity) > 1e-3:
            # Velocity alone: a unicycle cannot fly sideways, so it turns towards the velocity's direction.
            v.command_heading(now_s, math.atan2(velocity[1], velocity[0]))
        else:
            v.ignore_setpoint()

    def _on_set_attitude_target(self, m: mavlink.MAVLink_message, now_s: float) -> None:
        v = self.vehicle
        q = (float(m.q[0]), float(m.q[1]), float(m.q[2]), float(m.q[3]))
        if v.flavour.is_plane:
            # the mask read as ArduPlane reads it (plane_guided): the roll is taken when ~mask & 0x81 (0xC6, 0x07)
            if not all(math.isfinite(c) for c in q) or (not v.realistic and not forced_axes(m.type_mask)[0]):
                v.ignore_setpoint()
                return
            roll = euler_from_quaternion(q)[0]
            if v.realistic:
                v.command_attitude(now_s, AttitudeSetpoint(m.type_mask, q, float(m.thrust)), roll)
                return
            speed = max(v.model.speed_m_s, 1e-3)
            v.command_turn_rate(now_s, turn_rate_from_yaw_rate(turn_for_bank_rad_s(speed, roll)))
        elif not v.realistic and not m.type_mask & ATT_TM_YAW_RATE_IGNORE and math.isfinite(m.body_yaw_rate):
            v.command_turn_rate(now_s, turn_rate_from_yaw_rate(m.body_yaw_rate))
        else:
            v.ignore_setpoint()  # the realistic copter flies velocity setpoints only

    # commands
    def _on_command_long(self, m: mavlink.MAVLink_message, now_s: float) -> None:
        self._command(m, now_s, (m.param1, m.param2, m.param3, m.param4))

    def _on_command_int(self, m: mavlink.MAVLink_message, now_s: float) -> None:
        self._command(m, now_s, (m.param1, m.param2, m.param3, m.param4))

    def _command(self, m: mavlink.MAVLink_message, now_s: float, p: tuple[float, float, float, float]) -> None:
        cmd = m.command
        result = mavlink.MAV_RESULT_UNSUPPORTED
        after: str | None = None
        v = self.vehicle
        if cmd == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
            v.set_armed(p[0] > 0.5)
            result = mavlink.MAV_RESULT_ACCEPTED
        elif cmd == mavlink.MAV_CMD_DO_SET_MODE:
            if int(p[0]) & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
                number = (int(p[1]) << 16 | int(p[2]) << 24) if self.flavour.is_px4 else int(p[1])
                result = self._set_mode(number, now_s)
            else:
                result = mavlink.MAV_RESULT_DENIED
        elif cmd == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL:
            result = self._set_interval(int(p[0]), p[1])
        elif cmd == mavlink.MAV_CMD_REQUEST_MESSAGE:
            name = ONE_SHOT.get(int(p[0])) or self._stream_name(int(p[0]))
            result, after = (mavlink.MAV_RESULT_ACCEPTED, name) if name else (mavlink.MAV_RESULT_DENIED, None)
        elif cmd == mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
            result, after = mavlink.MAV_RESULT_ACCEPTED, "AUTOPILOT_VERSION"
        elif cmd == mavlink.MAV_CMD_GET_HOME_POSITION:
            result, after = mavlink.MAV_RESULT_ACCEPTED, "HOME_POSITION"
        elif cmd == mavlink.MAV_CMD_GUIDED_CHANGE_HEADING and self.flavour.is_plane and not self.flavour.is_px4:
            result = self._change_heading(p, now_s)
        self._mav.send(self._mav.command_ack_encode(cmd, result, 0, 0, m.get_srcSystem(), m.get_srcComponent()))
        if after is not None:
            self.telemetry.send(after, now_s)

    def _change_heading(self, p: tuple[float, float, float, float], now_s: float) -> int:
        """MAV_CMD_GUIDED_CHANGE_HEADING: param1 heading type, param2 heading (deg CW from north), param3 a_lat."""
        if int(p[0]) not in (mavlink.HEADING_TYPE_COURSE_OVER_GROUND, mavlink.HEADING_TYPE_HEADING) or not all(
            math.isfinite(x) for x in p[1:3]
        ):
            return mavlink.MAV_RESULT_DENIED
        v = self.vehicle
        cap = p[2] / max(v.model.speed_m_s, 1e-3) if p[2] > 0.0 else None
        taken = v.command_heading(now_s, heading_from_yaw(math.radians(p[1])), cap, p[2])
        return mavlink.MAV_RESULT_ACCEPTED if taken else mavlink.MAV_RESULT_DENIED

    def _set_mode(self, number: int, now_s: float) -> int:
        mode = mode_from_custom(self.flavour, number)
        if mode is None:
            return mavlink.MAV_RESULT_DENIED
        return RESULT[self.vehicle.request_mode(now_s, mode)]

    def _stream_name(self, msg_id: int) -> str | None:
        """The stream of `msg_id`, if this autopilot has it (WIND is ArduPilot's, WIND_COV PX4's)."""
        name = next((n for n, i in STREAMS.items() if i == msg_id), None)
        own = OWN_STREAMS.get(name or "")
        return None if own is not None and own is not self.flavour.autopilot else name

    def _set_interval(self, msg_id: int, interval_us: float) -> int:
        name = self._stream_name(msg_id)
        if name is None or not math.isfinite(interval_us):
            return mavlink.MAV_RESULT_DENIED
        if self.vehicle.realistic and 0 < interval_us < 1e6 * min_interval_s(self.vehicle.params) - 1e-6:
            self.telemetry.statustext(mavlink.MAV_SEVERITY_WARNING, f"Requested rate for message ID {msg_id} too fast")
            return mavlink.MAV_RESULT_DENIED  # as ArduPilot: the stream stays as it was
        before = self.intervals_s[name]
        if interval_us < 0:
            self.intervals_s[name] = None
        elif interval_us == 0:
            self.intervals_s[name] = self._defaults[name]
        else:
            self.intervals_s[name] = max(interval_us * 1e-6, 1e-3)
        if self.intervals_s[name] != before:  # a new rate starts now; the same rate asked again keeps its phase
            self._due_s.pop(name, None)
        return mavlink.MAV_RESULT_ACCEPTED

    def _on_set_mode(self, m: mavlink.MAVLink_message, now_s: float) -> None:
        result = (
            self._set_mode(m.custom_mode, now_s)
            if m.base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            else mavlink.MAV_RESULT_DENIED
        )
        self._mav.send(
            self._mav.command_ack_encode(MSG_SET_MODE, result, 0, 0, m.get_srcSystem(), m.get_srcComponent())
        )


def _parser() -> mavlink.MAVLink:
    p = mavlink.MAVLink(None, srcSystem=255, srcComponent=0)
    p.robust_parsing = True
    return p
