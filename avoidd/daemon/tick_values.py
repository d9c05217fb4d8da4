"""What a control tick reads and returns: the latest telemetry, the command to send, and the tick's report.

`avoidd.daemon.control` decides with them; the service's receive task fills `Telemetry`, its send path
encodes `Command`, and its reporter reads `TickReport`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from avoidd.daemon.engage import Phase
from avoidd.daemon.protocol import Attitude, Heartbeat, Position, WindEstimate
from avoidd.daemon.streams import Arrivals
from avoidd.supervisor import Decision
from avoidd.vehicle import VehicleState


@dataclass(frozen=True, slots=True)
class Sample:
    """A telemetry value and the time (service clock, s) it was received."""

    value: Position | Attitude | Heartbeat | WindEstimate
    rx_s: float


@dataclass
class Telemetry:
    """The latest-value slots the receive task fills."""

    position: Sample | None = None
    attitude: Sample | None = None
    heartbeat: Sample | None = None
    wind: Sample | None = None  # WIND (ArduPilot) or WIND_COV (PX4)
    arrivals: Arrivals = field(default_factory=Arrivals)  # when positions and attitudes were received


@dataclass(frozen=True, slots=True)
class Command:
    """What to send this tick: a turn-rate setpoint (core frame) or nothing, and mode requests."""

    turn_rate_rad_s: float | None
    heading_rad: float
    set_mode: int | None = None


@dataclass
class TickReport:
    phase: Phase
    decision: Decision | None
    state: VehicleState | None
    telemetry_age_s: float
    event: str | None = None  # the phase's event this tick (engage's table), if one applied
    command_rad_s: float | None = None  # the turn rate sent this tick (core frame), None: no setpoint
    blockers: tuple[str, ...] = ()  # why the daemon does not engage (empty: it may)
    tolerance_m: float = math.nan  # epsilon now (widened while the vehicle departs from the model)
    departed: bool = False
    vehicle_mode: str = "unknown"  # the autopilot's mode, by name
