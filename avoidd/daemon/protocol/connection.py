"""One MAVLink peer (the autopilot) as a state machine over bytes: parsing, filtering, signing.

`Connection` owns pymavlink's generated codec (``pymavlink.dialects.v20.ardupilotmega``) and nothing
else: no socket, no clock. `receive_data` parses what a transport received (``datagrams=True`` when each
call is one UDP datagram), drops frames from anyone but the configured autopilot (system id and
component id) and counts them, counts malformed frames (never raised), and hands each message to
`avoidd.daemon.protocol.decode`; its `*_bytes` methods come from `avoidd.daemon.protocol.encode`.
"""

from __future__ import annotations

import hashlib
import struct
from dataclasses import dataclass, field
from struct import error as struct_error  # pymavlink lets struct.error through on some truncated frames

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.daemon.protocol.decode import Stats, decode
from avoidd.daemon.protocol.encode import Encoder
from avoidd.daemon.protocol.events import CommandRequest, Event
from avoidd.daemon.protocol.ranges import RANGE_MESSAGES, RangeDecoder
from avoidd.frames import GeoOrigin

MAV_COMP_ID_OBSTACLE_AVOIDANCE = mavlink.MAV_COMP_ID_OBSTACLE_AVOIDANCE  # 196


@dataclass
class Connection(Encoder):
    """One MAVLink peer (the autopilot), as a state machine over bytes.

    `receive_data(bytes) -> [events]`; the `*_bytes` methods (`Encoder`'s) return frames to send.
    `origin` is the geodetic point of the local frame; until it is set
    (configured, or from HOME_POSITION), GLOBAL_POSITION_INT is dropped and counted.
    """

    autopilot_sysid: int
    autopilot_compid: int
    own_sysid: int | None = None
    own_compid: int = MAV_COMP_ID_OBSTACLE_AVOIDANCE
    origin: GeoOrigin | None = None
    datagrams: bool = False  # each receive_data call is one datagram: a frame cut short at its end is malformed
    stats: Stats = field(default_factory=Stats)

    def __post_init__(self) -> None:
        src = self.autopilot_sysid if self.own_sysid is None else self.own_sysid
        self._mav = mavlink.MAVLink(None, srcSystem=src, srcComponent=self.own_compid)
        self._mav.robust_parsing = True
        self.ranges = RangeDecoder(self.autopilot_sysid)  # range sensors: the vehicle's system, any component

    # ------------------------------------------------------------ bytes in

    def receive_data(self, data: bytes) -> list[Event]:
        """Events decoded from `data` (any fragment of the stream, or one datagram)."""
        out: list[Event] = []
        try:
            msgs = self._mav.parse_buffer(data)
        except (
            mavlink.MAVError,
            IndexError,
            ValueError,
            TypeError,
            struct_error,
        ):
            self.stats.malformed += 1
            self._reset_parser()
            return out
        for m in msgs or ():
            if m.get_type() in RANGE_MESSAGES:  # scans and bad scans (avoidd.daemon.protocol.ranges)
                self.stats.frames += 1
                out.extend(self.ranges.decode(m.get_type(), m))
                continue
            ev = self._event(m)
            if ev is not None:
                out.append(ev)
        if self.datagrams and self._mav.buf_len() > 0:
            self.stats.malformed += 1
            self._reset_parser()
        return out

    def enable_signing(self, key: bytes, link_id: int, timestamp_10us: int, allow_unsigned: bool = False) -> None:
        """MAVLink 2 signing: sign every frame sent; accept unsigned frames only if `allow_unsigned` (counted).

        `timestamp_10us` is the first signing timestamp (`avoidd.files.signing.signing_timestamp` of the wall
        clock): the caller's, since this class reads no clock. pymavlink checks incoming signatures,
        their timestamps (a replayed frame is refused) and, for unsigned frames, asks `allow_unsigned`.
        """
        sig = self._mav.signing
        sig.secret_key, sig.link_id, sig.sign_outgoing = bytes(key), link_id, True
        sig.timestamp = timestamp_10us
        sig.allow_unsigned_callback = (lambda mav, msg_id: True) if allow_unsigned else None

    def sign_now(self, frame: bytes) -> bytes:
        """A signed frame with a fresh signature (the next timestamp), to be called as it is sent.

        Frames are packed when they are decided and sent from queues (a setpoint slot beside a control
        queue), so they leave in another order than they were signed; the receiver refuses a timestamp
        not above the last one of the stream (replay protection). Re-signing at send time keeps the
        timestamps in sending order. The signature covers everything before it, CRC included, so only
        the link id, timestamp and signature change. Unsigned frames come back as they are.
        """
        sig = self._mav.signing
        if sig.secret_key is None or len(frame) < 25 or frame[0] != 0xFD or not frame[2] & 0x01:
            return frame
        body = frame[:-13]
        tail = struct.pack("<BQ", sig.link_id, sig.timestamp)[:7]
        sig.timestamp += 1
        return body + tail + hashlib.sha256(sig.secret_key + body + tail).digest()[:6]

    def _reset_parser(self) -> None:
        self._mav.buf = bytearray()
        self._mav.buf_index = 0
        self._mav.expected_length = mavlink.HEADER_LEN_V1 + 2

    def _event(self, m: mavlink.MAVLink_message) -> Event | None:
        t = m.get_type()
        if t == "BAD_DATA":
            if "Invalid signature" in str(getattr(m, "reason", "")):
                self.stats.rejected_signature += 1
            else:
                self.stats.malformed += 1
            return None
        self.stats.frames += 1
        self.stats.unsigned_accepted = self._mav.signing.unsigned_count
        if t.startswith("UNKNOWN"):
            self.stats.ignored += 1
            return None
        if t == "COMMAND_LONG" and (m.target_system, m.target_component) == (self._mav.srcSystem, self.own_compid):
            self.stats.events += 1  # addressed to avoidd itself, by any system: the service judges it
            p = (m.param1, m.param2, m.param3, m.param4, m.param5, m.param6, m.param7)
            return CommandRequest(m.command, p, m.get_srcSystem(), m.get_srcComponent())
        if m.get_srcSystem() != self.autopilot_sysid or m.get_srcComponent() != self.autopilot_compid:
            self.stats.foreign += 1
            return None
        ev = decode(t, m, self.origin, self.stats)
        if ev is not None:
            self.stats.events += 1
        return ev
