"""The range knowledge fed by poses and scans: what the daemon, replay and the headless lidar all drive.

`RangeMapping` is the one mutable object of the range model (like
`ShadowMapping` for the object-level one): it holds immutable values (the
`CellMap`, the `PoseHistory`, one `ClockMap` per source) and replaces them as
poses and scans come in. It does no I/O and reads no clock: the caller
passes every time. Per scan (docs/range_sensing.md, section 4): the source's
`SourceModel` is looked up (an unknown source is refused unless a default is
configured), the sensor time is mapped onto the telemetry clock, the pose
there is interpolated from the history (a scan older than the history is
*late* and dropped; one newer than the newest pose waits, at most
PENDING_SCANS of them), its claims are built, and the knowledge is updated by
eq. 6.1 (`avoidd.mapping.range_update`). `world()` gives the supervisor a new
`KnownWorld` when the known cells changed.

Every scan is counted by what became of it (`counts`): applied, late,
pending_dropped, unknown_source.
"""

from __future__ import annotations

import math
from collections import Counter, deque
from collections.abc import Mapping

import shapely
from shapely.geometry import mapping as geojson_of

from avoidd.errors import InputError
from avoidd.mapping.cell_grid import CellMap
from avoidd.mapping.known_cells import KnownCells, known_cells
from avoidd.mapping.range_update import observe_claims
from avoidd.sensing.claims import ScanClaims, ScanOutline, claims_of
from avoidd.sensing.guarantee import default_cell_m
from avoidd.sensing.pose import TIME_SLACK_S, ClockMap, Pose, PoseHistory
from avoidd.sensing.scan import RangeScan
from avoidd.sensing.source import SourceModel
from avoidd.vehicle import VehicleLimits
from avoidd.world import KnownWorld

PENDING_SCANS = 16  # scans newer than the newest pose, waiting for it
PLOT_SCANS = 60  # free spaces kept for the plot (thinned evenly over the flight)


class RangeMapping:
    """Poses and scans in, the supervisor's KnownWorld out (see the module's docstring)."""

    def __init__(
        self,
        sources: Mapping[str, SourceModel],
        limits: VehicleLimits,
        range_m: float,
        *,
        default_source: SourceModel | None = None,
        cell_m: float | None = None,
        keep_m: float | None = None,
        horizon_s: float = 2.0,
        world_cell_m: float = 2000.0,
    ) -> None:
        if not (math.isfinite(range_m) and range_m > 0.0):
            raise InputError("sensing.range_m", f"must be a positive number, got {range_m!r}")
        self.sources = dict(sources)
        self.default_source = default_source
        self.limits = limits
        self.range_m = range_m
        self.cell_m = cell_m if cell_m is not None else default_cell_m(range_m)
        self.keep_m = keep_m if keep_m is not None else 2.0 * range_m
        if self.keep_m < range_m:
            raise InputError("sensing.keep_m", f"must be at least the range {range_m:g} m, got {self.keep_m:g}")
        self.world_cell_m = world_cell_m
        self.history = PoseHistory(horizon_s)
        self.clocks: dict[str, ClockMap] = {}
        self.grid: CellMap | None = None
        self.counts: Counter[str] = Counter()
        self.pending: deque[tuple[RangeScan, SourceModel]] = deque()
        self.recent: list[ScanOutline] = []  # some scans' assertions, for the plot
        self._plot_every = 1
        self._published: CellMap | None = None
        self.cells: KnownCells | None = None

    def source_of(self, name: str) -> SourceModel | None:
        return self.sources.get(name, self.default_source)

    def add_pose(self, pose: Pose) -> None:
        """A new pose on the telemetry clock; scans that waited for it are applied."""
        self.history = self.history.with_pose(pose)
        if self.grid is None:
            self.grid = CellMap.empty(self.cell_m, self.keep_m, pose.x_m, pose.y_m)
        while self.pending and self._local_time(*self.pending[0]) <= self.history.newest_s + TIME_SLACK_S:
            scan, src = self.pending.popleft()
            self._place(scan, src)

    def add_scan(self, scan: RangeScan, arrival_s: float) -> str:
        """A scan that arrived at arrival_s (telemetry clock): 'applied', 'pending', 'late' or 'unknown_source'."""
        src = self.source_of(scan.source)
        if src is None:
            self.counts["unknown_source"] += 1
            return "unknown_source"
        clock = self.clocks.get(scan.source) or ClockMap(src.min_latency_s, identity=src.telemetry_clock)
        self.clocks[scan.source] = clock.observe(scan.time_s, arrival_s)
        t = self._local_time(scan, src)
        if self.history.poses and t < self.history.oldest_s - TIME_SLACK_S:
            self.counts["late"] += 1
            return "late"
        if t > self.history.newest_s + TIME_SLACK_S:
            if len(self.pending) >= PENDING_SCANS:
                self.pending.popleft()
                self.counts["pending_dropped"] += 1
            self.pending.append((scan, src))
            return "pending"
        self._place(scan, src)
        return "applied"

    def _local_time(self, scan: RangeScan, src: SourceModel) -> float:
        clock = self.clocks.get(scan.source) or ClockMap(src.min_latency_s, identity=src.telemetry_clock)
        return clock.to_local(scan.time_s)

    def _place(self, scan: RangeScan, src: SourceModel) -> None:
        pose = self.history.at(self._local_time(scan, src))
        if pose is None:  # fell out of the history while it waited
            self.counts["late"] += 1
            return
        lim = self.limits
        claims = claims_of(scan, src, pose, lim.speed_m_s, lim.max_turn_rate_rad_s)
        self.apply(claims)

    def apply(self, claims: ScanClaims) -> None:
        """Eq. 6.1 by one placed scan, in the window around the newest pose."""
        newest = self.history.poses[-1] if self.history.poses else Pose(0.0, claims.x_m, claims.y_m, 0.0)
        grid = self.grid or CellMap.empty(self.cell_m, self.keep_m, newest.x_m, newest.y_m)
        self.grid = observe_claims(grid.recentred(newest.x_m, newest.y_m), claims)
        self.counts["applied"] += 1
        if self.counts["applied"] % self._plot_every == 0:
            self.recent.append(claims.outline())
            if len(self.recent) >= PLOT_SCANS:
                self.recent = self.recent[::2]
                self._plot_every *= 2

    def world(self) -> KnownWorld | None:
        """A new KnownWorld for the supervisor when the known cells changed since the last call, else None."""
        g = self.grid
        if g is None:
            return None
        p = self._published
        if p is not None and (p.i0, p.j0) == (g.i0, g.j0) and (p.known is g.known or (p.known == g.known).all()):
            return None
        self._published = g
        self.cells = known_cells(g)
        return KnownWorld(() if self.cells is None else (self.cells,), cell_m=self.world_cell_m)

    def geojson(self) -> dict[str, object]:
        """known_obstacles.geojson: the known cells (one MultiPolygon, scenario x/y metres) and the counts."""
        g = self.grid
        cells = known_cells(g) if g is not None else None
        feats = []
        if g is not None and cells is not None:
            props = {"kind": "known_cells", "cell_m": self.cell_m, "cells": g.known_count()}
            geometry = geojson_of(shapely.normalize(cells.shape()))
            feats.append({"type": "Feature", "properties": props, "geometry": geometry})
        return {"type": "FeatureCollection", "features": feats, "properties": {"scans": dict(self.counts)}}
