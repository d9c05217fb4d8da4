"""A simulated lidar: the real obstacles ray-cast into a `RangeScan`, with seeded noise, dropout and latency.

Pure: the same world, pose, time and scan index give the same scan, so the
headless simulator and the emulator (later) fly the same sensor.

Each sector reads the exact least distance from the sensor to the sensed
obstacles (`avoidd.mapping.sensor`: polygons as they are, circles and splines
through polygons that contain them, walls as their line) over every ray of the
sector: the minimum a dense lidar's OBSTACLE_DISTANCE sector stands for
(`Beam.SECTOR`), computed by clipping every front-facing edge to the
sector's wedge and taking its nearest point. With `beam = "ray"` each
sector reads one ray along its centre line, as ArduPilot's simulated
proximity does (an obstacle between two rays is not seen). A sector reads
nothing within range past max range, a value below min range where an
obstacle is nearer than that, and with probability `dropout` no
information; a return is moved by noise uniform in [-noise_m, noise_m], so
that the source's range error noise_m bounds it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from avoidd.errors import InputError
from avoidd.geometry.measurement import FloatArray
from avoidd.geometry.obstacles import Wall
from avoidd.sensing.pose import Pose
from avoidd.sensing.scan import RangeScan, ScanFrame
from avoidd.sensing.source import Beam, SourceModel

if TYPE_CHECKING:  # the caller builds it (avoidd.mapping imports this package, so not at run time)
    from avoidd.mapping.sensor import SensorModel

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class LidarModel:
    """The simulated sensor: `sectors` equal sectors from the nose, `rate_hz` scans a second, each `latency_s` late.

    The scan's time is stamped on the sensor's own clock, `clock_offset_s`
    ahead of the simulation's, so that placing it exercises the clock map.
    """

    sectors: int = 72
    rate_hz: float = 10.0
    range_m: float = 40.0
    noise_m: float = 0.05
    dropout: float = 0.02
    latency_s: float = 0.05
    min_range_m: float = 0.0
    beam: Beam = Beam.SECTOR
    seed: int = 0
    clock_offset_s: float = 1000.0
    source: str = "lidar"

    def __post_init__(self) -> None:
        if not isinstance(self.sectors, int) or isinstance(self.sectors, bool) or not 3 <= self.sectors <= 3600:
            raise InputError("sensing.sectors", f"must be a whole number from 3 to 3600, got {self.sectors!r}")
        for name, lo in (("rate_hz", 0.0), ("range_m", 0.0)):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > lo):
                raise InputError(f"sensing.{name}", f"must be a positive number, got {v!r}")
        for name in ("noise_m", "latency_s", "min_range_m"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise InputError(f"sensing.{name}", f"must be a number >= 0, got {v!r}")
        if not (math.isfinite(self.dropout) and 0.0 <= self.dropout < 1.0):
            raise InputError("sensing.dropout", f"must be a probability in [0, 1), got {self.dropout!r}")
        if self.min_range_m >= self.range_m:
            raise InputError("sensing.min_range_m", f"must be below range_m, got {self.min_range_m!r}")
        object.__setattr__(self, "beam", Beam(self.beam))

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz

    @property
    def increment_rad(self) -> float:
        return TWO_PI / self.sectors

    def source_model(self) -> SourceModel:
        """The semantics that are true of this sensor: the minimum over each sector (or one ray), noise_m bound."""
        return SourceModel(beam=self.beam, range_error_m=self.noise_m, min_latency_s=self.latency_s)

    def centres_rad(self, heading_rad: float) -> FloatArray:
        """The sectors' centre directions in the world frame, sector 0 along the nose."""
        return np.asarray(heading_rad + self.increment_rad * np.arange(self.sectors), dtype=np.float64)


def sector_minima(model: SensorModel, x: float, y: float, centres_rad: FloatArray, half_rad: float) -> FloatArray:
    """Per sector [c - h, c + h]: the least distance from (x, y) to a sensed obstacle in it (inf if none in range)."""
    edges = _front_edges(model, x, y)
    n = len(centres_rad)
    out = np.full(n, np.inf)
    if len(edges) == 0:
        return out
    ax, ay = edges[:, 0] - x, edges[:, 1] - y
    bx, by = edges[:, 2] - x, edges[:, 3] - y
    # Each edge's angular span from the sensor (shorter than pi: the sensor is off its line), then the
    # sectors it can meet: pairs (edge, sector) only where they overlap.
    ta = np.arctan2(ay, ax)
    span = np.mod(np.arctan2(by, bx) - ta + math.pi, TWO_PI) - math.pi
    lo = np.minimum(ta, ta + span)
    width = np.abs(span)
    inc = TWO_PI / n if n > 1 else TWO_PI
    base = float(centres_rad[0]) - 0.5 * inc
    k0 = np.floor((np.mod(lo - half_rad - base, TWO_PI)) / inc).astype(np.intp)
    count = np.minimum(np.floor((width + 2.0 * half_rad) / inc).astype(np.intp) + 2, n)
    e_idx = np.repeat(np.arange(len(edges)), count)
    s_idx = (np.repeat(k0, count) + (np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count))) % n
    d = _clipped_distance(ax[e_idx], ay[e_idx], bx[e_idx], by[e_idx], centres_rad[s_idx], half_rad)
    np.minimum.at(out, s_idx, d)
    return out


def _front_edges(model: SensorModel, x: float, y: float) -> FloatArray:
    """The sensed edges that can be a first hit from (x, y) within range: front-facing, near; walls as lines."""
    r = model.range_m
    eb = model.edge_bounds
    gap = np.hypot(
        np.maximum(np.maximum(eb[:, 0] - x, x - eb[:, 2]), 0.0), np.maximum(np.maximum(eb[:, 1] - y, y - eb[:, 3]), 0.0)
    )
    e = model.edges
    inner = model.edge_turn * ((e[:, 2] - e[:, 0]) * (y - e[:, 1]) - (e[:, 3] - e[:, 1]) * (x - e[:, 0]))
    rows = [e[(gap <= r) & (inner <= 0.0)]]
    for i in model.walls:
        w = model.obstacles[i]
        assert isinstance(w, Wall)
        if w.distance(x, y) > r:
            continue
        _, qx, qy = w.nearest(x, y)
        tx, ty = -w.normal[1] * 2.0 * r, w.normal[0] * 2.0 * r
        rows.append(np.array([[qx - tx, qy - ty, qx + tx, qy + ty]]))
    return np.vstack(rows)


def _clipped_distance(
    ax: FloatArray, ay: FloatArray, bx: FloatArray, by: FloatArray, centre: FloatArray, half: float
) -> FloatArray:
    """The least |p| over the part of segment [a, b] (sensor at the origin) inside the wedge [c - h, c + h].

    The wedge is the intersection of three half planes (the two edge rays'
    and "ahead of the centre line", which keeps the wedge below pi); each is
    linear along the segment, so the part inside is a parameter interval,
    and the nearest point is the projection of the origin clamped to it.
    """
    dx, dy = bx - ax, by - ay
    lo = np.zeros(len(ax))
    hi = np.ones(len(ax))
    c0, s0 = np.cos(centre - half), np.sin(centre - half)
    c1, s1 = np.cos(centre + half), np.sin(centre + half)
    cc, sc = np.cos(centre), np.sin(centre)
    for a0, b0 in (
        (c0 * ay - s0 * ax, c0 * dy - s0 * dx),  # left of the first ray: u0 x p >= 0
        (s1 * ax - c1 * ay, s1 * dx - c1 * dy),  # right of the second ray: p x u1 >= 0
        (cc * ax + sc * ay, cc * dx + sc * dy),  # ahead: u . p >= 0
    ):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -a0 / b0
        lo = np.where(b0 > 0.0, np.maximum(lo, t), lo)
        hi = np.where(b0 < 0.0, np.minimum(hi, t), hi)
        hi = np.where((b0 == 0.0) & (a0 < 0.0), -1.0, hi)
    den = dx * dx + dy * dy
    with np.errstate(divide="ignore", invalid="ignore"):
        tp = np.where(den > 0.0, -(ax * dx + ay * dy) / den, 0.0)
    tt = np.clip(tp, lo, np.maximum(hi, lo))
    d = np.hypot(ax + tt * dx, ay + tt * dy)
    return np.where(hi >= lo, d, np.inf)


def simulated_scan(model: SensorModel, lidar: LidarModel, pose: Pose, index: int) -> RangeScan:
    """Scan `index` of `lidar`, taken from `pose` (its time is the pose's, on the sensor's clock)."""
    x, y = pose.x_m, pose.y_m
    inc = lidar.increment_rad
    centres = lidar.centres_rad(pose.heading_rad)
    half = 0.5 * inc if lidar.beam is Beam.SECTOR else 0.0
    inside = any(o.contains(x, y) for o in model.obstacles)
    true = np.zeros(lidar.sectors) if inside else sector_minima(model, x, y, centres, half)
    rng = np.random.default_rng((lidar.seed, index))
    noise = rng.uniform(-lidar.noise_m, lidar.noise_m, lidar.sectors)
    dropped = rng.random(lidar.sectors) < lidar.dropout
    reported = np.maximum(true + noise, 0.0)
    out: list[float | None] = []
    for j in range(lidar.sectors):
        if dropped[j]:
            out.append(None)
        elif reported[j] > lidar.range_m or not math.isfinite(true[j]):
            out.append(math.inf)
        else:
            out.append(float(reported[j]))
    angles = tuple(inc * j for j in range(lidar.sectors))
    return RangeScan(
        lidar.source,
        pose.t_s + lidar.clock_offset_s,
        ScanFrame.BODY,
        angles,
        (inc,) * lidar.sectors,
        tuple(out),
        lidar.min_range_m,
        lidar.range_m,
    )
