"""Knowledge-update latency (observe, eq. 6.1) with 1, 5 and 20 obstacles of ~100 vertices in range; prints p50/p99.

`observe` (the visibility fan) beside `observe_reference` (shapely overlays, the
previous method) on the same flights in the same process, and their ratio.
Not a test. Goal: p99 <= 5 ms at 20 obstacles (a 100 Hz loop).

Then the range sensors' update (docs/range_sensing.md): one 72-sector scan of
the simulated lidar over the same worlds, placed and applied (claims_of +
observe_claims, eq. 6.1 on the cells), and separately the supervisor's
obstacle rebuilt from the known cells (known_cells + KnownWorld), beside
`observe` on the same flight. Goal: the update p99 <= 2 ms at 20 obstacles in
view. Run:
    python benchmarks/bench_mapping.py            # both
    python benchmarks/bench_mapping.py --ranges   # the range update only
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from avoidd.geometry.obstacles import Polygon
from avoidd.mapping import CellMap, MapState, SensorModel, known_cells, observe, observe_claims, observe_reference
from avoidd.sensing import DENSE_LIDAR, LidarModel, Pose, SourceModel, claims_of, default_cell_m, simulated_scan
from avoidd.world import KnownWorld


def star(cx: float, cy: float, r: float, n: int, rng: np.random.Generator) -> Polygon:
    """A convex-ish 100-vertex obstacle (a smooth wobble, so its convex partition stays affordable)."""
    ph = rng.uniform(0, 2 * math.pi)
    pts = [
        (
            cx + r * (1.0 + 0.08 * math.sin(3 * 2 * math.pi * i / n + ph)) * math.cos(2 * math.pi * i / n),
            cy + r * (1.0 + 0.08 * math.sin(3 * 2 * math.pi * i / n + ph)) * math.sin(2 * math.pi * i / n),
        )
        for i in range(n)
    ]
    return Polygon(tuple(pts))


def world(count: int) -> tuple[Polygon, ...]:
    """`count` obstacles of 100 vertices, 900 to 2300 m from the origin, 700 m apart (in view of a 2500 m sensor)."""
    rng = np.random.default_rng(count)
    obs: list[Polygon] = []
    while len(obs) < count:
        a, d = rng.uniform(0, 2 * math.pi), rng.uniform(900, 2300)
        cx, cy = d * math.cos(a), d * math.sin(a)
        if all(math.hypot(cx - o.points[0][0] + 120, cy - o.points[0][1]) > 700 for o in obs):
            obs.append(star(cx, cy, 110.0, 100, rng))
    return tuple(obs)


def run(
    count: int, updates: int = 150, clock: Callable[[], float] = time.perf_counter
) -> tuple[list[float], list[float]]:
    """Latencies (ms) of `observe` and `observe_reference` along one flight, interleaved: both see the same load."""
    obs = world(count)
    model = SensorModel(obs, 2500.0)
    fast = ref = MapState(tuple(None for _ in obs))
    lat: tuple[list[float], list[float]] = ([], [])
    for k in range(updates):
        x, y = 30.0 * k - 2250.0, 0.0  # the vehicle flies 30 m (0.1 s at 300 m/s) between updates
        if any(o.contains(x, y) for o in obs):
            continue
        t = clock()
        fast = observe(model, fast, x, y)
        lat[0].append(1e3 * (clock() - t))
        t = clock()
        ref = observe_reference(model, ref, x, y)
        lat[1].append(1e3 * (clock() - t))
    return lat


def run_ranges(
    count: int, updates: int = 150, clock: Callable[[], float] = time.perf_counter, source: SourceModel = DENSE_LIDAR
) -> tuple[list[float], list[float], list[float], list[int]]:
    """Latencies (ms) along one flight: the range update by one scan, the obstacle rebuilt, `observe` beside them;
    and the obstacles each scan returned from (in view)."""
    obs = world(count)
    model = SensorModel(obs, 2600.0)
    lidar = LidarModel(range_m=2500.0, noise_m=1.0, dropout=0.02)
    src = SourceModel(beam=source.beam, range_error_m=lidar.noise_m)
    grid = CellMap.empty(default_cell_m(2500.0), 5000.0, -2250.0, 0.0)
    fast = MapState(tuple(None for _ in obs))
    lat: tuple[list[float], list[float], list[float], list[int]] = ([], [], [], [])
    for k in range(updates):
        x, y = 30.0 * k - 2250.0, 0.0  # 30 m (0.1 s at 300 m/s) between scans
        if any(o.contains(x, y) for o in obs):
            continue
        pose = Pose(0.1 * k, x, y, 0.3 * math.sin(0.05 * k))
        scan = simulated_scan(model, lidar, pose, k)
        t = clock()
        grid = observe_claims(grid.recentred(x, y), claims_of(scan, src, pose, 300.0, 0.3))
        lat[0].append(1e3 * (clock() - t))
        t = clock()
        cells = known_cells(grid)
        KnownWorld(() if cells is None else (cells,), cell_m=2000.0)
        lat[1].append(1e3 * (clock() - t))
        t = clock()
        fast = observe(model, fast, x, y)
        lat[2].append(1e3 * (clock() - t))
        seen = {i for i, o in enumerate(obs) if o.distance(x, y) <= 2500.0}
        lat[3].append(len(seen))
    return lat


def report_ranges() -> None:
    run_ranges(3, updates=20)  # warm-up
    for name, clock in (("wall", time.perf_counter), ("cpu ", time.thread_time)):
        for n in (1, 5, 20):
            upd, pub, old, seen = run_ranges(n, clock=clock)
            p50, p99 = np.percentile(upd, [50, 99])
            q50, q99 = np.percentile(pub, [50, 99])
            b50, b99 = np.percentile(old, [50, 99])
            print(
                f"{name} ranges, {n:2d} obstacles (in view: {min(seen)}-{max(seen)}): update p50 {p50:5.2f} ms "
                f"p99 {p99:5.2f} ms (first scan {upd[0]:5.2f}); obstacle rebuilt p50 {q50:5.2f} p99 {q99:5.2f}; "
                f"observe beside it p50 {b50:5.2f} p99 {b99:5.2f} (ratio p99 {b99 / p99:4.1f}x)"
            )


if __name__ == "__main__":
    import sys

    if "--ranges" in sys.argv:
        report_ranges()
        raise SystemExit(0)
    run(3, updates=20)  # warm-up (first calls into numpy and GEOS), for both methods alike; not reported
    # Wall time is the latency; the thread's CPU time is printed too, as it is less disturbed by other load.
    for name, clock in (("wall", time.perf_counter), ("cpu ", time.thread_time)):
        for n in (1, 5, 20):
            new, old = run(n, clock=clock)
            p50, p99 = np.percentile(new, [50, 99])
            b50, b99 = np.percentile(old, [50, 99])
            print(
                f"{name} {n:2d} obstacles x 100 vertices in range: p50 {p50:6.2f} ms  p99 {p99:6.2f} ms"
                f"  (reference p50 {b50:6.2f} p99 {b99:6.2f}; ratio p50 {b50 / p50:4.1f}x p99 {b99 / p99:4.1f}x)"
            )
    report_ranges()
