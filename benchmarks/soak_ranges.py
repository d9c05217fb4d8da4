"""An hour of simulated flight through the simulated lidar, headless: is the range knowledge's memory bounded?

The copter of the campaigns (15 m/s, r_c = 30 m) flies 54 km along a corridor of random obstacles (one every
150 m or so, non-convex ones and splines among them) with the campaign's lidar (72 sectors, 10 Hz, 100 m,
2 % dropout, 50 ms latency): 36,000 scans. Every 5 minutes of flight it prints the bytes held by the
knowledge model (every object reachable from it, counted once: numpy arrays by their buffers, the rest by
sys.getsizeof; the supervisor's current world included, the real obstacles it ray-casts excluded) and the
process's resident memory, of which the trajectory the simulator records (six values a tick, kept on
purpose) grows by design. Not a test. Bound: what the structure allows, whatever the length of the flight:
two grids (the current one and the one last published to the supervisor, when they differ), PLOT_SCANS
scan outlines for the plot (a sawtooth: thinned by halves), and 100 kB for the rest (the pose histories,
the clock map, scans in flight, the supervisor's obstacle); every sample must stay under it. Run:
    python benchmarks/soak_ranges.py            # about 10 minutes of CPU on this 2-core machine
    python benchmarks/soak_ranges.py --minutes 10
"""

from __future__ import annotations

import argparse
import math
import random
import resource
import sys
import time
from collections import deque
from pathlib import Path

import numpy as np

from avoidd.files.scenario import parse_scenario
from avoidd.mapping.lidar_knowledge import LidarKnowledge
from avoidd.mapping.range_mapping import PLOT_SCANS
from avoidd.offline.simulate import simulate
from avoidd.offline.verify import swept_clearance
from avoidd.offline.worldgen import random_obstacle
from avoidd.vehicle import VehicleState
from avoidd.world import KnownWorld


def deep_bytes(root: object, skip: tuple[object, ...] = ()) -> int:
    """Bytes held by everything reachable from root (each object once; numpy arrays by their buffers)."""
    seen = {id(o) for o in skip}
    todo = [root]
    total = 0
    while todo:
        o = todo.pop()
        if id(o) in seen or isinstance(o, (type, type(deep_bytes))):
            continue
        seen.add(id(o))
        if isinstance(o, np.ndarray):
            total += sys.getsizeof(o)  # with its buffer when it owns one; a view's buffer is its base's
            if o.base is not None:
                todo.append(o.base)
            if o.dtype == object:
                todo.extend(o.ravel().tolist())
            continue
        total += sys.getsizeof(o)
        if isinstance(o, dict):
            todo.extend(o.keys())
            todo.extend(o.values())
        elif isinstance(o, (list, tuple, set, frozenset, deque)):
            todo.extend(o)
        else:
            d = getattr(o, "__dict__", None)
            if d is not None:
                todo.append(d)
            for slot in getattr(type(o), "__slots__", ()):
                if hasattr(o, slot):
                    todo.append(getattr(o, slot))
    return total


def resident_mb() -> float:
    """The process's resident memory now (Linux /proc), MB."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * resource.getpagesize() / 1e6


def corridor(minutes: float, seed: int = 0) -> dict:
    """The scenario document: the copter, a corridor of obstacles along +x, the target at its end."""
    rng = random.Random(seed)
    u, rc = 15.0, 30.0
    length = u * 60.0 * minutes
    sep = 2.0 * (rc + 3.6) + 1.0
    obstacles: list[dict] = []
    placed: list[tuple[float, float, float]] = []
    x = 200.0
    while x < length - 200.0:
        r = rng.uniform(8.0, 30.0)
        cx, cy = x, rng.uniform(-60.0, 60.0)
        if all(math.hypot(cx - px, cy - py) > r + pr + sep + 0.5 * (r + pr) for px, py, pr in placed[-4:]):
            obstacles.append(random_obstacle(rng, cx, cy, r, ("circle", "convex", "star", "notched", "spline")))
            placed.append((cx, cy, r))
        x += rng.uniform(120.0, 200.0)
    return {
        "name": f"soak-ranges-{minutes:g}min",
        "vehicle": {"speed_m_s": u, "max_turn_rate_rad_s": 0.5, "delay_s": 0.1, "step_s": 0.02},
        "start": [0.0, 0.0, 0.0],
        "target": [length, 0.0],
        "arrival_radius_m": 10.0,
        "max_time_s": 1.6 * length / u,
        "obstacles": obstacles,
        "sensing": {
            "model": "ranges",
            "sectors": 72,
            "rate_hz": 10,
            "range_m": 100.0,
            "noise_m": 0.05,
            "dropout": 0.02,
            "latency_s": 0.05,
        },  # fmt: skip
    }


class Sampled(LidarKnowledge):
    """LidarKnowledge that records the bytes it holds every `every_s` of flight."""

    every_s = 300.0
    rows: list[tuple[float, int, float, int, int]] = []  # t, bytes, resident MB, known cells, scans applied
    world: KnownWorld | None = None

    def update(self, state: VehicleState, t_s: float) -> KnownWorld | None:
        out = super().update(state, t_s)
        if out is not None:
            self.world = out  # the supervisor's current world: counted with the model
        if t_s >= len(self.rows) * self.every_s:
            held = deep_bytes(self, skip=(self.sensor, self.rows))
            g = self.mapping.grid
            cells = 0 if g is None else g.known_count()
            self.rows.append((t_s, held, resident_mb(), cells, self.mapping.counts["applied"]))
            parts = {**vars(self), **{f"mapping.{k}": v for k, v in vars(self.mapping).items()}}
            parts.pop("mapping")
            sizes = {k: deep_bytes(v, skip=(self.sensor, self.rows)) for k, v in parts.items()}
            top = ", ".join(f"{k} {v / 1e3:.0f} kB" for k, v in sorted(sizes.items(), key=lambda kv: -kv[1])[:4])
            print(
                f"  t = {t_s / 60:5.1f} min: model {held / 1e6:6.3f} MB ({top}), resident {self.rows[-1][2]:6.1f} MB, "
                f"{cells} known cells, {self.mapping.counts['applied']} scans applied, "
                f"{len(self.mapping.history.poses)} poses, {len(self.mapping.recent)} plot scans",
                flush=True,
            )
        return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=60.0)
    args = ap.parse_args()
    doc = corridor(args.minutes)
    sc = parse_scenario(doc, doc["name"])
    assert sc.sensing is not None
    print(f"{sc.name}: {len(sc.obstacles)} obstacles over {doc['target'][0] / 1000:.1f} km")
    Sampled.every_s = min(300.0, 60.0 * args.minutes / 6)
    k = Sampled(sc.obstacles, sc.sensing.lidar(), sc.limits, world_cell_m=sc.world().cell_m)
    t0 = time.process_time()
    r = simulate(sc, knowledge=k)
    cpu = time.process_time() - t0
    clearance, _ = swept_clearance(sc, r.trajectory)
    rows = Sampled.rows
    g = k.mapping.grid
    assert g is not None
    outline = max((deep_bytes(o) for o in k.mapping.recent), default=0)
    bound = 2 * deep_bytes(g) + PLOT_SCANS * outline + 100_000
    most = max(b for _, b, *_ in rows)
    print(
        f"{r.status} in {r.time_s / 60:.1f} min of flight ({cpu:.0f} s CPU), swept clearance {clearance:.2f} m, "
        f"{r.degraded_ticks} ticks with no viable maneuver; scans {dict(k.mapping.counts)}"
    )
    print(
        f"model: {min(b for _, b, *_ in rows[1:]) / 1e6:.3f} to {most / 1e6:.3f} MB over the flight, "
        f"{rows[-1][1] / 1e6:.3f} MB at the end; the structure's bound {bound / 1e6:.3f} MB "
        f"(2 grids of {deep_bytes(g) / 1e3:.0f} kB, {PLOT_SCANS} outlines of {outline / 1e3:.1f} kB, 100 kB): "
        f"{'bounded' if most <= bound else 'ABOVE THE BOUND'}; resident {rows[0][2]:.1f} -> {rows[-1][2]:.1f} MB "
        f"with {len(r.trajectory)} trajectory rows"
    )


if __name__ == "__main__":
    main()
