"""The arming rule: when avoidd may command the vehicle at all (docs/arming.md).

GUIDED is not consent. ArduPilot users put the vehicle in GUIDED for "fly here" from the ground
station; a daemon that takes every GUIDED vehicle for its own mission flies off with it. So, with
``arming: {rule: command}`` (the default for ``mission: point_and_go``), avoidd starts *disarmed* and
commands nothing, whatever the vehicle's mode, until the ground station arms it:

    COMMAND_LONG MAV_CMD_COMPONENT_ARM_DISARM (400), param1 = 1 (0 disarms),
    to target_system = avoidd's system id, target_component = 196 (MAV_COMP_ID_OBSTACLE_AVOIDANCE),
    from the ground station's system id (``arming.gcs_sysid``, 255 by default, ArduPilot's SYSID_MYGCS).

Only a command addressed to component 196 itself counts: the ground station's arm command for the
vehicle (component 1, or 0 for every component) is the vehicle's, never avoidd's. The autopilot (or
mavlink-router) routes the command to avoidd's link, as it routes every targeted message; avoidd answers
COMMAND_ACK (ACCEPTED, DENIED from another system or with a param1 other than 0 or 1,
TEMPORARILY_REJECTED while it is not ready yet, UNSUPPORTED for any other command) and says what it did in
a STATUSTEXT the ground station shows. The vehicle disarming (landing) disarms avoidd too, so that every
flight is armed on purpose. ``rule: auto`` (the default for ``mission: autopilot``, which only ever takes
over to avoid, and gives the mode back) is armed from the start; the same command disarms and re-arms it.

The STATUSTEXT and COMMAND_ACK frames are packed here with the connection's codec (a minimal sender,
beside `avoidd.daemon.protocol.encode`, which other work extends with its own messages).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Protocol

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.daemon.protocol import CommandRequest, Connection

log = logging.getLogger("avoidd.arming")

MAV_CMD_COMPONENT_ARM_DISARM = mavlink.MAV_CMD_COMPONENT_ARM_DISARM  # 400
RULES = ("command", "auto")
DEFAULT_RULE = {"point_and_go": "command", "route": "command", "autopilot": "auto"}


@dataclass(frozen=True)
class ArmingConfig:
    """``arming: {rule: command | auto, gcs_sysid: 255}``; rule None: the mission's default (DEFAULT_RULE)."""

    rule: str | None = None
    gcs_sysid: int = 255

    def rule_for(self, mission: str) -> str:
        return self.rule if self.rule is not None else DEFAULT_RULE[mission]

    def armed_at_start(self, mission: str) -> bool:
        return self.rule_for(mission) == "auto"


@dataclass(frozen=True, slots=True)
class Answer:
    """What to do with a command: its MAV_RESULT, the new arming state (None: unchanged), what to tell."""

    result: int
    arm: bool | None
    text: str
    severity: int = mavlink.MAV_SEVERITY_NOTICE


def judge(cfg: ArmingConfig, req: CommandRequest, ready: bool) -> Answer:
    """The answer to a COMMAND_LONG addressed to avoidd (`ready`: the controller exists, the link is up)."""
    if req.command != MAV_CMD_COMPONENT_ARM_DISARM:
        return Answer(mavlink.MAV_RESULT_UNSUPPORTED, None, "")
    src = f"{req.source_sysid}/{req.source_compid}"
    if req.source_sysid != cfg.gcs_sysid:
        text = f"arming by {src} refused (GCS is {cfg.gcs_sysid})"
        return Answer(mavlink.MAV_RESULT_DENIED, None, text, mavlink.MAV_SEVERITY_WARNING)
    p1 = req.params[0]
    if not math.isfinite(p1) or p1 not in (0.0, 1.0):
        return Answer(mavlink.MAV_RESULT_DENIED, None, f"param1 {p1:g} is not 1 (arm) or 0 (disarm)")
    if not ready:
        return Answer(mavlink.MAV_RESULT_TEMPORARILY_REJECTED, None, "not ready yet (limits, fence)")
    arm = p1 == 1.0
    return Answer(mavlink.MAV_RESULT_ACCEPTED, arm, f"{'armed' if arm else 'disarmed'} by {src}")


class Armable(Protocol):
    """What holds the arming state (`avoidd.daemon.control.Controller`)."""

    armed: bool

    def set_armed(self, armed: bool, why: str) -> None: ...


def answer_command(
    conn: Connection, cfg: ArmingConfig, holder: Armable | None, req: CommandRequest
) -> tuple[bytes, tuple[int, str] | None]:
    """Judge `req`, arm or disarm `holder`: the COMMAND_ACK to send, and what to tell the ground station as
    (MAV_SEVERITY, text), if anything: the service says it through its announcer (`avoidd.daemon.announce`)."""
    a = judge(cfg, req, holder is not None)
    if a.arm is not None and holder is not None:
        holder.set_armed(a.arm, f"avoidd {a.text}")
    elif a.text:
        log.warning("%s (MAV_RESULT %d)", a.text, a.result)
    ack = conn.command_ack_bytes(req.command, a.result, req.source_sysid, req.source_compid)
    return ack, ((a.severity, a.text) if a.text else None)
