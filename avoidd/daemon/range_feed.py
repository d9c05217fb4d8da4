"""The vehicle's range scans into the knowledge (docs/range_sensing.md, section 9): poses and scans in, worlds out.

`RangeFeed` is the sans-I/O half, shared by the daemon and replay: `on_event` takes every position,
attitude, scan and bad scan as the receive task decodes them (cheap: a pose or a scan appended to a
queue), and `drain` (in a worker thread in the daemon) applies what was queued to a `RangeMapping` and
returns the new `KnownWorld` when the known cells changed.

Clocks. The poses are placed on the vehicle's boot clock (the position's time_boot_ms; the heading is
the newest ATTITUDE's, carried to the position's time by its turn rate). A scan's arrival on that clock
is the newest position's time_boot_ms plus the local time since that position was received; its own
time is mapped onto the boot clock by its source's ClockMap (or is on it already: `telemetry_clock`).

Counting. Every scan is counted by what became of it (RangeMapping's applied, late, pending_dropped),
every bad scan by its kind; each kind of bad scan is logged once (warning), the counts every
`LOG_EVERY_S` (info).
"""

from __future__ import annotations

import logging
import math
from collections import Counter, deque
from dataclasses import dataclass

from avoidd.daemon.config.ranges import RangeSensingConfig
from avoidd.daemon.protocol import Attitude, BadScan, Position, ScanReceived
from avoidd.mapping.range_mapping import RangeMapping
from avoidd.sensing.pose import Pose
from avoidd.sensing.scan import RangeScan
from avoidd.vehicle import VehicleLimits
from avoidd.world import KnownWorld

log = logging.getLogger("avoidd.ranges")

QUEUE_MAX = 4096  # inputs waiting for the worker (a stalled worker drops the oldest, counted)
ATTITUDE_MAX_AGE_S = 0.5  # an older heading is not carried to a position's time
LOG_EVERY_S = 10.0


@dataclass(frozen=True, slots=True)
class _ScanIn:
    scan: RangeScan
    component: int
    message: str
    arrival_s: float  # on the vehicle's boot clock


class RangeFeed:
    """Poses and scans from the link into a RangeMapping; see the module's docstring."""

    def __init__(self, cfg: RangeSensingConfig, position_source: str = "global") -> None:
        self.cfg = cfg
        self.position_source = position_source
        self.queue: deque[Pose | _ScanIn] = deque()  # appended by the receive task, popped by the worker
        self.mapping: RangeMapping | None = None
        self.bad: Counter[str] = Counter()
        self.dropped_inputs = 0
        self.poses = 0
        self._attitude: Attitude | None = None
        self._last_pos: tuple[float, float] | None = None  # (boot s, local rx s) of the newest position
        self._said: set[str] = set()
        self._logged_s = -math.inf

    # ---------------------------------------------------------------- the receive side (cheap)

    def on_event(self, ev: object, now_s: float) -> None:
        """A decoded event received at local time now_s: a pose, a scan or a bad scan queued or counted."""
        if isinstance(ev, Attitude):
            self._attitude = ev
        elif isinstance(ev, Position) and ev.source == self.position_source:
            t = ev.time_boot_ms * 1e-3
            self._last_pos = (t, now_s)
            a = self._attitude
            if a is None:
                return
            age = t - a.time_boot_ms * 1e-3
            if abs(age) > ATTITUDE_MAX_AGE_S:
                return
            self._put(Pose(t, ev.x_m, ev.y_m, a.heading_rad + a.turn_rate_rad_s * age))
        elif isinstance(ev, ScanReceived):
            if self._last_pos is None:
                self._bad(BadScan(ev.message, "no_pose", "a scan before the first position", ev.scan.source))
                return
            t_pos, rx_pos = self._last_pos
            comp = int(ev.scan.source.split(" ", 1)[0].split(":")[1])
            self._put(_ScanIn(ev.scan, comp, ev.message.lower(), t_pos + (now_s - rx_pos)))
        elif isinstance(ev, BadScan):
            self._bad(ev)

    def _put(self, item: Pose | _ScanIn) -> None:
        if len(self.queue) >= QUEUE_MAX:
            self.queue.popleft()
            self.dropped_inputs += 1
        self.queue.append(item)

    def _bad(self, ev: BadScan) -> None:
        self.bad[ev.kind] += 1
        if ev.kind not in self._said:  # once per kind: a sensor that is wrong is wrong at its rate
            self._said.add(ev.kind)
            log.warning("range scan dropped (%s, %s from %s): %s; further ones counted", ev.kind, ev.message,
                        ev.source, ev.reason)  # fmt: skip

    # ---------------------------------------------------------------- the worker side

    def start(self, limits: VehicleLimits) -> None:
        """The knowledge, once the vehicle's limits are known (they bound the placing errors)."""
        c = self.cfg
        horizon = max(2.0, 4.0 * (c.period_s + c.max_latency_s))
        self.mapping = RangeMapping({}, limits, c.range_m, cell_m=c.cell_m, horizon_s=horizon)

    def drain(self, now_s: float | None = None) -> KnownWorld | None:
        """Apply what was queued (in order); the new world when the known cells changed, else None."""
        m = self.mapping
        assert m is not None, "start() first"
        while self.queue:
            item = self.queue.popleft()
            if isinstance(item, Pose):
                m.add_pose(item)
                self.poses += 1
                continue
            src = item.scan.source
            if src not in m.sources:
                m.sources[src] = model = self.cfg.model_for(item.component, item.message)
                log.info("range source %s (%s): beam %s, range error %g m", src, self.cfg.name_of(item.component),
                         model.beam.value, model.range_error_m)  # fmt: skip
            m.add_scan(item.scan, item.arrival_s)
        if now_s is not None and now_s - self._logged_s >= LOG_EVERY_S:
            self._logged_s = now_s
            log.info("range scans: %s", self.summary())
        return m.world()

    @property
    def applied(self) -> int:
        return self.mapping.counts["applied"] if self.mapping is not None else 0

    def summary(self) -> dict[str, object]:
        """What became of the scans: RangeMapping's counts, the bad scans by kind, the inputs dropped."""
        counts = dict(self.mapping.counts) if self.mapping is not None else {}
        return {**counts, "bad": dict(self.bad), "poses": self.poses, "inputs_dropped": self.dropped_inputs}

    def geojson(self) -> dict[str, object]:
        if self.mapping is None:
            return {"type": "FeatureCollection", "features": [], "properties": {"scans": {}}}
        out = self.mapping.geojson()
        props = out["properties"]
        assert isinstance(props, dict)
        props["bad"] = dict(self.bad)
        return out
