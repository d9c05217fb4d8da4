"""Replay of a log's range scans (OBSTACLE_DISTANCE, DISTANCE_SENSOR): the knowledge rebuilt as the daemon builds it.

The messages of the followed autopilot's system, any component, are decoded by the daemon's boundary
(`avoidd.daemon.protocol.ranges`) and fed, with every position and ATTITUDE of the autopilot, to the
daemon's `RangeFeed` (the log's time as the arrival time, each source's default semantics: `sector` for
OBSTACLE_DISTANCE, a single ray for DISTANCE_SENSOR, docs/range_sensing.md). The feed starts at the
first scan, with that scan's max range as R; each new knowledge is handed to the supervisor before the
next tick, beside the world file's obstacles (none for a `sensing: {model: ranges}` scenario, whose
obstacles are what the sensor saw, not what the vehicle knew). `geojson()` is known_obstacles.geojson.
"""

from __future__ import annotations

from typing import Any

from avoidd.daemon.config.ranges import RangeSensingConfig
from avoidd.daemon.protocol import Attitude, Position, RangeDecoder, ScanReceived
from avoidd.daemon.protocol.ranges import RANGE_MESSAGES
from avoidd.daemon.range_feed import RangeFeed
from avoidd.frames import heading_from_yaw, turn_rate_from_yaw_rate
from avoidd.geometry.obstacles import Obstacle
from avoidd.vehicle import VehicleLimits
from avoidd.world import KnownWorld


class ReplayRanges:
    """A log's scans into a RangeFeed; `world()` the supervisor's world when the knowledge changed."""

    def __init__(self, sysid: int, limits: VehicleLimits) -> None:
        self.decoder = RangeDecoder(sysid)
        self.limits = limits
        self.feed: RangeFeed | None = None
        self._last: list[tuple[object, float]] = []  # the newest attitude and position, for the feed's start
        self.messages = 0

    @staticmethod
    def is_range(kind: str) -> bool:
        return kind in RANGE_MESSAGES

    def attitude(self, msg: Any, t_s: float) -> None:
        ev = Attitude(heading_from_yaw(msg.yaw), turn_rate_from_yaw_rate(msg.yawspeed), msg.roll, msg.pitch,
                      msg.time_boot_ms)  # fmt: skip
        self._event(ev, t_s, 0)

    def position(self, xy: tuple[float, float], msg: Any, t_s: float) -> None:
        ev = Position(xy[0], xy[1], 0.0, 0.0, int(msg.time_boot_ms), "global")
        self._event(ev, t_s, 1)

    def _event(self, ev: object, t_s: float, slot: int) -> None:
        if self.feed is not None:
            self.feed.on_event(ev, t_s)
            return
        while len(self._last) <= slot:
            self._last.append((None, 0.0))
        self._last[slot] = (ev, t_s)

    def message(self, kind: str, msg: Any, t_s: float) -> None:
        """A range message of the followed system (any component)."""
        self.messages += 1
        for ev in self.decoder.decode(kind, msg):
            if self.feed is None and isinstance(ev, ScanReceived):
                self.feed = RangeFeed(RangeSensingConfig(range_m=ev.scan.max_range_m, allow_short_range=True))
                self.feed.start(self.limits)
                for last, when in self._last:
                    if last is not None:
                        self.feed.on_event(last, when)
            if self.feed is not None:
                self.feed.on_event(ev, t_s)

    def world(self, known: tuple[Obstacle, ...], cell_m: float) -> KnownWorld | None:
        """The supervisor's new world (the known obstacles and the sensed knowledge), or None if unchanged."""
        if self.feed is None or not self.feed.queue:
            return None
        sensed = self.feed.drain()
        if sensed is None:
            return None
        return KnownWorld(known + tuple(sensed.obstacles), cell_m=cell_m)

    def summary(self) -> dict[str, Any] | None:
        if self.feed is None:
            return None if not self.messages else {"messages": self.messages, "applied": 0}
        return {"messages": self.messages, "range_m": self.feed.cfg.range_m, **self.feed.summary()}

    def geojson(self) -> dict[str, object] | None:
        return None if self.feed is None else self.feed.geojson()
