"""The mapping task: the shadow-mapped world's knowledge updated off the tick, the newest world left in a slot.

Two sources of knowledge, one shape: `initial_world` (what is known when the controller is made) and
`run` (the updates, each in a worker thread through `asyncio.to_thread`, so that the tick is never blocked
by one; the world it yields waits in `Slots.world` for the next tick to swap it in, a newer one replacing
one not yet taken).

* `RangeSensing` (`world: {sensing: mavlink}`): the vehicle's own range sensors (`RangeFeed`). The
  controller is made only once the first scan was applied (assumption A4 of docs/range_sensing.md,
  section 5, is on the first scan's knowledge); no scan within `FIRST_SCAN_TIMEOUT_S` is a ServiceError,
  never a silent fall-back to the configured world.
* `ObjectSensing` (a scenario's `sensing: {range_m: R}`): the object-level model (chapter 6) of the
  configured obstacles, a stand-in for a sensor the daemon does not have.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.clock import Clock
from avoidd.daemon.announce import Say
from avoidd.daemon.config import Config
from avoidd.daemon.config.ranges import check_ranges, least_range_m
from avoidd.daemon.control import Telemetry
from avoidd.daemon.errors import ServiceError
from avoidd.daemon.protocol import Position
from avoidd.daemon.range_feed import RangeFeed
from avoidd.daemon.slots import Slots
from avoidd.mapping import ShadowMapping
from avoidd.vehicle import VehicleLimits, VehicleState
from avoidd.world import KnownWorld

log = logging.getLogger("avoidd.service")

FIRST_SCAN_TIMEOUT_S = 10.0  # service seconds from the limits being known to the first scan applied
STALE_PERIODS, STALE_MIN_S = 5, 1.0  # scans stopped: none applied for this many periods, and at least this long
INFO, WARNING = mavlink.MAV_SEVERITY_INFO, mavlink.MAV_SEVERITY_WARNING
SayTo = Callable[[Say], None]


async def _first_position(telemetry: Telemetry, clock: Clock) -> Position:
    while telemetry.position is None:
        await clock.sleep(0.05)
    p = telemetry.position.value
    assert isinstance(p, Position)
    return p


class ObjectSensing:
    """The object-level shadow mapping of the configured obstacles (a stand-in for a sensor)."""

    def __init__(self, mapping: ShadowMapping, slots: Slots, clock: Clock) -> None:
        self.mapping, self.slots, self.clock = mapping, slots, clock
        self._started = asyncio.Event()

    def on_event(self, ev: object, now_s: float) -> None:
        """Nothing: the stand-in senses the configured world, not the link."""

    async def initial_world(self, telemetry: Telemetry, limits: VehicleLimits) -> KnownWorld:
        """What the sensor sees from the first position (the knowledge update, eq. 6.1, of Obst_0)."""
        p = await _first_position(telemetry, self.clock)
        world = await asyncio.to_thread(self.mapping.initial_world, VehicleState(p.x_m, p.y_m, 0.0))
        log.info("shadow mapping: range %g m, %d obstacle parts known at the start",
                 self.mapping.model.range_m, len(world.obstacles))  # fmt: skip
        self._started.set()
        return world

    async def run(self, telemetry: Telemetry) -> None:
        """The knowledge update at the mapping's own rate on the latest position, in a worker thread.

        A late update is safe: knowledge only shrinks and always contains the real obstacles, so the
        world the tick flies meanwhile is a superset of the newer one.
        """
        await self._started.wait()
        seen = None
        while True:
            pos = telemetry.position
            if pos is not None and pos is not seen:
                seen = pos
                p = pos.value
                assert isinstance(p, Position)
                new = await asyncio.to_thread(self.mapping.update, VehicleState(p.x_m, p.y_m, 0.0), self.clock.now_s())
                if new is not None:
                    self.slots.world = new
                    log.debug("knowledge update: %d obstacle parts known", len(new.obstacles))
            await self.clock.sleep(self.mapping.period_s)


class RangeSensing:
    """The vehicle's range scans (OBSTACLE_DISTANCE, DISTANCE_SENSOR) into the knowledge, off the tick."""

    pessimistic = True  # its knowledge holds shadows where nothing may be: it proves no absence of a route

    def __init__(
        self, feed: RangeFeed, slots: Slots, clock: Clock, period_s: float, sysid: int, say: SayTo | None = None
    ) -> None:
        self.feed, self.slots, self.clock, self.period_s, self.sysid = feed, slots, clock, period_s, sysid
        self.say = say
        self.stale = False  # no scan applied for STALE_PERIODS scan periods (at least STALE_MIN_S)
        self._started = asyncio.Event()

    def on_event(self, ev: object, now_s: float) -> None:
        self.feed.on_event(ev, now_s)

    async def initial_world(self, telemetry: Telemetry, limits: VehicleLimits) -> KnownWorld:
        """The knowledge of the first scan; the (R1) check once the limits are known (from the autopilot too)."""

        def fail(key: str, message: str) -> ServiceError:
            return ServiceError(f"{key}: {message}")

        warning = check_ranges(self.feed.cfg, limits, fail)
        if warning is not None:
            log.warning("world.range_m: %s", warning)
        self.feed.start(limits)
        c = self.feed.cfg
        log.info("range sensing over MAVLink: range %g m (R1 asks %.1f m), %d configured source(s); waiting for a scan",
                 c.range_m, least_range_m(c, limits), len(c.sources))  # fmt: skip
        deadline = self.clock.now_s() + FIRST_SCAN_TIMEOUT_S
        world = None
        while self.feed.applied == 0:
            if self.clock.now_s() > deadline:
                raise ServiceError(
                    f"world.sensing is mavlink but no range scan was applied within {FIRST_SCAN_TIMEOUT_S:g} s "
                    f"(OBSTACLE_DISTANCE or DISTANCE_SENSOR from system {self.sysid}; {self.feed.summary()})"
                )
            world = await asyncio.to_thread(self.feed.drain) or world
            await self.clock.sleep(0.02)
        log.info("range sensing: first scan applied, %d known cells", self._cells())
        self._started.set()
        return world if world is not None else KnownWorld(())

    def _cells(self) -> int:
        m = self.feed.mapping
        return m.grid.known_count() if m is not None and m.grid is not None else 0

    async def run(self, telemetry: Telemetry) -> None:
        """Drain the queued poses and scans every period (a worker thread); the new world into the slot.

        Scans that stop (none applied for STALE_PERIODS scan periods, at least STALE_MIN_S) are said, in the
        log and to the ground station, and again when they resume: the knowledge is then frozen, and (A3)
        of docs/range_sensing.md, section 5, no longer holds.
        """
        await self._started.wait()
        stale_s = max(STALE_MIN_S, STALE_PERIODS * self.feed.cfg.period_s)
        applied, since = self.feed.applied, self.clock.now_s()
        while True:
            if self.feed.queue:
                new = await asyncio.to_thread(self.feed.drain, self.clock.now_s())
                if new is not None:
                    self.slots.world = new
            now = self.clock.now_s()
            if self.feed.applied > applied:
                applied, since = self.feed.applied, now
                if self.stale:
                    self.stale = False
                    self._tell(INFO, "range scans resumed")
            elif now - since > stale_s and not self.stale:
                self.stale = True
                self._tell(WARNING, f"range scans stopped: none applied for {now - since:.1f} s; knowledge frozen")
            await self.clock.sleep(self.period_s)

    def _tell(self, severity: int, text: str) -> None:
        (log.warning if severity == WARNING else log.info)("%s (%s)", text, self.feed.summary())
        if self.say is not None:
            self.say(Say(severity, "ranges", text))


def sensing_for(
    cfg: Config, world: KnownWorld, slots: Slots, clock: Clock, say: SayTo | None = None
) -> ObjectSensing | RangeSensing | None:
    """The configuration's source of knowledge: the vehicle's range sensors, the object-level stand-in, or none."""
    if cfg.world.ranges is not None:
        feed = RangeFeed(cfg.world.ranges, cfg.position_source)
        return RangeSensing(feed, slots, clock, cfg.tick_s, cfg.autopilot.sysid, say)
    sensing = cfg.scenario.sensing if cfg.scenario is not None else None
    if sensing is None:
        return None
    return ObjectSensing(ShadowMapping(world.obstacles, sensing.range_m, cell_m=world.cell_m), slots, clock)
