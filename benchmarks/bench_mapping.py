"""Knowledge-update latency (observe, eq. 6.1) with 1, 5 and 20 obstacles of ~100 vertices in range; prints p50/p99.

`observe` (the visibility fan) beside `observe_reference` (shapely overlays, the
previous method) on the same flights in the same process, and their ratio.
Not a test. Goal: p99 <= 5 ms at 20 obstacles (a 100 Hz loop). Run:
    /work/venv/bin/python benchmarks/bench_mapping.py
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from avoidd.geometry.obstacles import Polygon
from avoidd.mapping import MapState, SensorModel, observe, observe_reference


def star(cx: float, cy: float, r: float, n: int, rng: np.random.Generator) -> Polygon:
    """A convex-ish 100-vertex obstacle (a smooth wobble, so its convex partition stays affordable)."""
    ph = rng.uniform(0, 2 * math.pi)
    pts = [(cx + r * (1.0 + 0.08 * math.sin(3 * 2 * math.pi * i / n + ph)) * math.cos(2 * math.pi * i / n),
            cy + r * (1.0 + 0.08 * math.sin(3 * 2 * math.pi * i / n + ph)) * math.sin(2 * math.pi * i / n))
           for i in range(n)]
    return Polygon(tuple(pts))


def run(count: int, updates: int = 150, update: Callable[..., MapState] = observe) -> tuple[float, float]:
    rng = np.random.default_rng(count)
    obs = []
    while len(obs) < count:
        a, d = rng.uniform(0, 2 * math.pi), rng.uniform(900, 2300)
        cx, cy = d * math.cos(a), d * math.sin(a)
        if all(math.hypot(cx - o.points[0][0] + 120, cy - o.points[0][1]) > 700 for o in obs):
            obs.append(star(cx, cy, 110.0, 100, rng))
    model = SensorModel(tuple(obs), 2500.0)
    state = MapState(tuple(None for _ in obs))
    lat = []
    for k in range(updates):
        x, y = 30.0 * k - 2250.0, 0.0  # the vehicle flies 30 m (0.1 s at 300 m/s) between updates
        if any(o.contains(x, y) for o in obs):
            continue
        t = time.perf_counter()
        state = update(model, state, x, y)
        lat.append(time.perf_counter() - t)
    arr = np.array(lat) * 1e3
    return float(np.percentile(arr, 50)), float(np.percentile(arr, 99))


if __name__ == "__main__":
    for n in (1, 5, 20):
        p50, p99 = run(n)
        b50, b99 = run(n, update=observe_reference)
        print(f"{n:2d} obstacles x 100 vertices in range: p50 {p50:6.2f} ms  p99 {p99:6.2f} ms"
              f"  (reference p50 {b50:6.2f} ms p99 {b99:6.2f} ms; ratio p50 {b50 / p50:4.1f}x p99 {b99 / p99:4.1f}x)")
