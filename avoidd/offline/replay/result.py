"""What a replay found (summary.json)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from avoidd.files.tlog import TlogStats
from avoidd.frames import GeoOrigin
from avoidd.geometry.obstacles import Obstacle
from avoidd.offline.replay.world import ReplayWorld
from avoidd.supervisor.modes import Mode
from avoidd.vehicle import VehicleLimits


@dataclass
class ReplayResult:
    """The replay's findings; `summary()` is summary.json."""

    stats: TlogStats
    world: ReplayWorld
    autopilot: tuple[int, int] | None = None
    autopilot_kind: tuple[int, int] | None = None  # HEARTBEAT (type, autopilot)
    systems: dict[str, list[int]] = field(default_factory=dict)  # "sys,comp" -> [type, autopilot]
    origin: GeoOrigin | None = None
    origin_source: str = ""
    position_source: str = ""
    positions_used: int = 0
    positions_without_fix: int = 0
    ticks: int = 0
    restarts: int = 0
    flight_modes: Counter[int] = field(default_factory=Counter)
    # "KIND: why" -> how many samples were skipped as no vehicle's (NaN, latitude past 90 degrees, ...)
    skipped_samples: Counter[str] = field(default_factory=Counter)
    armed_heartbeats: int = 0
    track: list[tuple[float, float, float, str]] = field(default_factory=list)  # t, x, y, mode
    commands: list[tuple[float, float, float, float, str, float]] = field(default_factory=list)
    transitions: list[dict[str, Any]] = field(default_factory=list)
    mode_time_s: dict[str, float] = field(default_factory=dict)
    obstacles: tuple[Obstacle, ...] = ()
    ranges: Any = None  # the logged range scans and their knowledge (avoidd.offline.replay.ranges.ReplayRanges)
    wind: Any = None  # the logged wind and the limits flown in it (avoidd.offline.replay.wind.ReplayWind)

    @property
    def usable(self) -> bool:
        return self.ticks > 0

    @property
    def interventions(self) -> int:
        return sum(1 for tr in self.transitions if Mode(tr["to"]).avoiding)

    def summary(self) -> dict[str, Any]:
        t0 = self.stats.first_t_s or 0.0
        return {
            "world": self.world.source,
            "tlog": self.stats.as_dict(),
            "systems_seen": self.systems,
            "autopilot": None
            if self.autopilot is None
            else {
                "sysid": self.autopilot[0],
                "compid": self.autopilot[1],
                "mav_type": self.autopilot_kind[0] if self.autopilot_kind else None,
                "mav_autopilot": self.autopilot_kind[1] if self.autopilot_kind else None,
                "custom_modes": {str(k): v for k, v in sorted(self.flight_modes.items())},
                "armed_heartbeats": self.armed_heartbeats,
            },
            "origin": None if self.origin is None else [self.origin.lat_deg, self.origin.lon_deg],
            "origin_source": self.origin_source,
            "position_source": self.position_source,
            "positions_used": self.positions_used,
            "positions_without_fix": self.positions_without_fix,
            "skipped_samples": dict(sorted(self.skipped_samples.items())),
            "usable": self.usable,
            "ticks": self.ticks,
            "restarts_after_gaps": self.restarts,
            "limits": {k: getattr(self.world.limits, k) for k in VehicleLimits.__slots__},
            "limit_sources": dict(self.world.limit_sources or {k: "the scenario" for k in VehicleLimits.__slots__}),
            "obstacles": len(self.obstacles),
            "transitions": [{**tr, "t_s": round(tr["t_s"] - t0, 3)} for tr in self.transitions],
            "interventions": self.interventions,
            "mode_time_s": {m.value: round(self.mode_time_s.get(m.value, 0.0), 3) for m in Mode},
            "wind": None if self.wind is None else self.wind.summary(),
            "ranges": None if self.ranges is None else self.ranges.summary(),
        }
