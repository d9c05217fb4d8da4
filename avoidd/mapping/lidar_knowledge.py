"""The headless lidar: simulate's Knowledge protocol over a simulated lidar and `RangeMapping`.

Scan k is taken at k P (P = 1 / rate_hz) from where the vehicle really was
then (the plant's pose, interpolated from the poses of the ticks, exact for
the unicycle's arcs), stamped on the sensor's own clock, and delivered
latency_s later; the mapping applies it at the first tick after it arrived,
placing it by its own clock map and pose history (docs/range_sensing.md,
section 4), as the daemon will. The vehicle is taken to have scanned from
its start pose before the flight: the first scan is in the initial world.
"""

from __future__ import annotations

from collections import deque

from avoidd.geometry.obstacles import Obstacle
from avoidd.mapping.range_mapping import RangeMapping
from avoidd.mapping.sensor import SensorModel
from avoidd.sensing.lidar import LidarModel, simulated_scan
from avoidd.sensing.pose import Pose, PoseHistory
from avoidd.sensing.scan import RangeScan
from avoidd.vehicle import VehicleLimits, VehicleState
from avoidd.world import KnownWorld


class LidarKnowledge:
    """simulate's Knowledge protocol: the simulated lidar's scans, with their latency, into a RangeMapping."""

    pessimistic = True  # its knowledge holds shadows where nothing may be: it proves no absence of a route

    def __init__(
        self,
        obstacles: tuple[Obstacle, ...],
        lidar: LidarModel,
        limits: VehicleLimits,
        *,
        world_cell_m: float = 2000.0,
        cell_m: float | None = None,
        keep_m: float | None = None,
    ) -> None:
        self.lidar = lidar
        self.sensor = SensorModel(tuple(obstacles), lidar.range_m + lidar.noise_m + 1.0)
        horizon = max(2.0, 4.0 * (lidar.period_s + lidar.latency_s))
        self.mapping = RangeMapping(
            {lidar.source: lidar.source_model()},
            limits,
            lidar.range_m,
            cell_m=cell_m,
            keep_m=keep_m,
            horizon_s=horizon,
            world_cell_m=world_cell_m,
        )
        self.truth = PoseHistory(horizon)  # where the vehicle really was (the lidar casts from there)
        self.in_flight: deque[tuple[float, RangeScan]] = deque()
        self.index = 0
        self.scans = 0

    def _take(self, t_s: float) -> RangeScan | None:
        pose = self.truth.at(t_s)
        if pose is None:
            return None
        scan = simulated_scan(self.sensor, self.lidar, pose, self.index)
        self.index += 1
        self.scans += 1
        return scan

    def initial_world(self, state: VehicleState) -> KnownWorld:
        p = Pose(0.0, state.x_m, state.y_m, state.heading_rad)
        self.truth = self.truth.with_pose(p)
        self.mapping.add_pose(p)
        scan = self._take(0.0)
        assert scan is not None
        self.mapping.add_scan(scan, self.lidar.latency_s)  # scanned before the start: in the first world
        world = self.mapping.world()
        return world if world is not None else KnownWorld((), cell_m=self.mapping.world_cell_m)

    def update(self, state: VehicleState, t_s: float) -> KnownWorld | None:
        p = Pose(t_s, state.x_m, state.y_m, state.heading_rad)
        self.truth = self.truth.with_pose(p)
        self.mapping.add_pose(p)
        period = self.lidar.period_s
        while self.index * period <= t_s + 1e-9:
            when = self.index * period
            scan = self._take(when)
            if scan is None:
                break
            self.in_flight.append((when + self.lidar.latency_s, scan))
        changed = False
        while self.in_flight and self.in_flight[0][0] <= t_s + 1e-9:
            arrival, scan = self.in_flight.popleft()
            self.mapping.add_scan(scan, arrival)
            changed = True
        return self.mapping.world() if changed else None

    def geojson(self) -> dict[str, object]:
        return self.mapping.geojson()
