"""Benchmark of the route planner (docs/planner.md): goal plans, replans after a local change, liveness figures.

    python benchmarks/bench_planner.py            # everything (several minutes)
    python benchmarks/bench_planner.py --quick    # smaller samples
    python benchmarks/bench_planner.py --liveness 12   # only the liveness families, 12 worlds each
    python benchmarks/bench_planner.py --replan   # only section 2, the replan after a local change

1. Goal plan: CPU time of one plan (a cold planner: nothing memoised) on fields of 100, 1,000 and
   10,000 obstacles of every kind (theorem 3's separation), missions of 15-25 r_c at random places.
   Beside it, in the same process, a plain visibility-graph Dijkstra over all obstacles (ArduPilot's
   AC_Avoidance Dijkstra: each vertex pushed out by the margin along its bisector, every pair of
   points joined when the segment meets no obstacle, shortest path; no spatial index, no curvature)
   on the smaller fields it can finish. The planner's time should not grow with the field; the
   baseline's grows with it.
2. After a local change: 40 % along a planned route an obstacle appears 4 r_c ahead, on the route
   or 3.5 r_c beside it. The controller's way: the planner of the changed world
   (`Planner.with_world`, which keeps what it knew of the obstacles the worlds share: their
   geometry, grown copies and circles) re-certifies the rest of the route and plans again from
   there only when it fails, by a repair that may re-join the old route beyond the change
   (`Planner.replan`, docs/planner.md P5 "Repair"). Beside it, in the same process, the same
   re-certification followed by a plan from scratch, and a cold planner of the changed world.
3. A dense lattice (benchmarks/bench_supervisor.py's grid: every gap a passage 2 (r_c + eps) + 200 m
   wide): the stress case, where near-optimal routes are many.
4. Liveness: the families of avoidd/offline/trapgen.py flown headless with the route mission and
   with point-and-go: how many arrive, and the detour against the planner's own route and against
   the straight line.

Figures are CPU times on this machine (time.process_time); the ratios are the steady figures.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import heapq
import math
import random
import statistics
import sys
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TypeVar

import numpy as np
import shapely

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from avoidd.files.scenario_reader import ScenarioReader, parse_obstacle  # noqa: E402
from avoidd.geometry.obstacles import Circle, Obstacle  # noqa: E402
from avoidd.offline.simulate import simulate  # noqa: E402
from avoidd.offline.trapgen import FAMILIES, family  # noqa: E402
from avoidd.offline.verify import swept_clearance  # noqa: E402
from avoidd.offline.worldgen import KINDS, VEHICLES, random_obstacle  # noqa: E402
from avoidd.planner import NoRoute, Planner, Route  # noqa: E402
from avoidd.planner.candidates import outline  # noqa: E402
from avoidd.vehicle import VehicleLimits, VehicleState  # noqa: E402
from avoidd.world import KnownWorld  # noqa: E402

T = TypeVar("T")
AIRCRAFT = VEHICLES["aircraft"]
PITCH_RC = 7.0  # the field's grid pitch, in r_c
FILL = 0.8  # share of the grid's cells holding an obstacle


def timed(fn: Callable[[], T]) -> tuple[float, T]:
    """(CPU seconds, result) of fn(), with the cyclic garbage collector run before and held off during it, as
    timeit does: a collection of the 10,000-obstacle worlds the benchmark builds, falling into whichever plan
    comes first after them, cost up to 5 ms of the same work (the same calls, in the same order) before this."""
    gc.collect()
    gc.disable()
    try:
        t = time.process_time()
        out = fn()
        return time.process_time() - t, out
    finally:
        gc.enable()


def pct(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(q * len(s)))]


def _obstacle(d: dict) -> Obstacle:
    """worldgen's obstacle document as the scenario reader builds it."""
    return parse_obstacle(ScenarioReader("<worldgen>"), d, "obstacle")


def field(n: int, lim: VehicleLimits, seed: int = 1) -> KnownWorld:
    """About n obstacles on a jittered grid of pitch 7 r_c, sizes 0.2-1.2 r_c: separated by 2 (r_c + eps)."""
    rng = random.Random(seed)
    rc = lim.turn_radius_m
    side = math.ceil(math.sqrt(n / FILL))
    out: list[Obstacle] = []
    cells = [(gx, gy) for gx in range(side) for gy in range(side)]
    rng.shuffle(cells)
    for gx, gy in cells[:n]:
        r = rng.uniform(0.2, 1.2) * rc
        cx = (gx + 0.5) * PITCH_RC * rc + rng.uniform(-0.6, 0.6) * rc
        cy = (gy + 0.5) * PITCH_RC * rc + rng.uniform(-0.6, 0.6) * rc
        out.append(_obstacle(random_obstacle(rng, cx, cy, r, KINDS)))
    return KnownWorld(tuple(out), cell_m=2.0 * rc)


def missions(world: KnownWorld, lim: VehicleLimits, count: int, seed: int) -> list[tuple[VehicleState, tuple]]:
    """Starts with both maneuvers clear by 2 (r_c + eps) and targets 15-25 r_c away, clear by r_c."""
    rng = random.Random(seed)
    rc, big = lim.turn_radius_m, 2.0 * (lim.turn_radius_m + lim.tolerance_m)
    x0, y0, x1, y1 = world.extent()
    out: list[tuple[VehicleState, tuple]] = []
    while len(out) < count:
        sx, sy, th = rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-math.pi, math.pi)
        if _clear(world, sx, sy, rc + big):
            d, a = rng.uniform(15, 25) * rc, rng.uniform(-math.pi, math.pi)
            tx, ty = sx + d * math.cos(a), sy + d * math.sin(a)
            if x0 < tx < x1 and y0 < ty < y1 and _clear(world, tx, ty, rc):
                out.append((VehicleState(sx, sy, th), (tx, ty)))
    return out


def _clear(world: KnownWorld, x: float, y: float, d: float) -> bool:
    return all(world.obstacles[i].distance(x, y) > d for i in world.near(x, y, d))


def goal_plans(world: KnownWorld, lim: VehicleLimits, qs: list) -> tuple[list[float], list[Route | NoRoute]]:  # type: ignore[type-arg]
    times, routes = [], []
    for start, target in qs:
        planner = Planner(world, lim)  # cold: nothing memoised
        dt, route = timed(lambda: planner.plan(start, target, 0.1 * lim.turn_radius_m))  # noqa: B023
        routes.append(route)
        times.append(dt)
    return times, routes


def vg_dijkstra(world: KnownWorld, lim: VehicleLimits, start: VehicleState, target: tuple) -> float:  # type: ignore[type-arg]
    """The baseline: ArduPilot's Dijkstra over a visibility graph of margin points, every obstacle every time."""
    margin = lim.tolerance_m + 0.5 * lim.tolerance_m
    pts = [(start.x_m, start.y_m), target]
    from avoidd.planner.params import PlannerParams

    k = PlannerParams().constants(lim)
    for o in world.obstacles:
        ring = outline(o, k)
        n = len(ring)
        for i in range(n):
            (x0, y0), (x1, y1), (x2, y2) = ring[i - 1], ring[i], ring[(i + 1) % n]
            ax, ay, bx, by = x0 - x1, y0 - y1, x2 - x1, y2 - y1
            la, lb = math.hypot(ax, ay), math.hypot(bx, by)
            vx, vy = -(ax / la + bx / lb), -(ay / la + by / lb)
            lv = math.hypot(vx, vy)
            if lv > 1e-9 and ax * by - ay * bx < 0.0:  # a convex vertex (counter-clockwise ring): push it out
                pts.append((x1 + margin * vx / lv, y1 + margin * vy / lv))
    union = shapely.union_all([o.shape() for o in world.obstacles])
    shapely.prepare(union)
    xy = np.array(pts)
    n = len(pts)
    dist = np.full(n, np.inf)
    dist[0] = 0.0
    done = np.zeros(n, dtype=bool)
    heap = [(0.0, 0)]
    while heap:
        d, i = heapq.heappop(heap)
        if done[i]:
            continue
        done[i] = True
        if i == 1:
            return d
        todo = np.flatnonzero(~done)
        lines = shapely.linestrings(np.stack([np.repeat(xy[i : i + 1], len(todo), axis=0), xy[todo]], axis=1))
        free = ~shapely.intersects(union, lines)
        for j, ok in zip(todo.tolist(), free.tolist(), strict=True):
            if ok:
                nd = d + math.hypot(xy[j, 0] - xy[i, 0], xy[j, 1] - xy[i, 1])
                if nd < dist[j]:
                    dist[j] = nd
                    heapq.heappush(heap, (nd, j))
    return math.inf


def section_goal(quick: bool) -> None:
    lim = AIRCRAFT
    sizes = (100, 1000, 10_000)
    count = 30 if quick else 100
    print("## Goal plan (CPU ms per plan, a cold planner; missions of 15-25 r_c)")
    print(
        "| obstacles | plans | planner p50 | planner p99 | no route | VG-Dijkstra p50 | VG-Dijkstra p99 | p50 ratio |"
    )
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for n in sizes:
        world = field(n, lim)
        qs = missions(world, lim, count, seed=n)
        times, routes = goal_plans(world, lim, qs)
        fails = sum(isinstance(r, NoRoute) for r in routes)
        base = ""
        if n <= (100 if quick else 1000):
            bq = qs[: (3 if n > 100 else 10) if quick else (5 if n > 100 else 30)]
            bt = []
            for start, target in bq:
                bt.append(timed(lambda: vg_dijkstra(world, lim, start, target))[0])  # noqa: B023
            ours = statistics.median(times[: len(bq)])
            base = (
                f"{1e3 * statistics.median(bt):.0f} | {1e3 * pct(bt, 0.99):.0f} | "
                f"{statistics.median(bt) / max(ours, 1e-9):.0f}x"
            )
        else:
            base = "(not run: too slow) | | "
        p50, p99 = 1e3 * statistics.median(times), 1e3 * pct(times, 0.99)
        print(f"| {n} | {len(qs)} | {p50:.1f} | {p99:.1f} | {fails} | {base} |")


def after_change(
    p: Planner, route: Route, hint: int, pose: VehicleState, target: tuple[float, float], arrival_m: float, repair: bool
) -> Route | NoRoute:
    """The route controller after a world change: the route if it still holds, else its repair or a new plan."""
    if p.certify(route, hint):
        return route
    return p.replan(pose, target, arrival_m, route, hint) if repair else p.plan(pose, target, arrival_m)


def section_replan(quick: bool) -> None:
    lim = AIRCRAFT
    rc = lim.turn_radius_m
    world = field(10_000, lim)
    qs = missions(world, lim, 40 if quick else 150, seed=7)
    print()
    print("## After a local change (CPU ms; 10,000 obstacles; 40 % along a route, an obstacle appears 4 r_c ahead)")
    scratch_t, repair_t, cold_t, recert_t, ratio, rejoined = [], [], [], [], [], 0
    for start, target in qs:
        planner = Planner(world, lim)
        route = planner.plan(start, target, 0.1 * rc)
        if not isinstance(route, Route) or route.length_m < 10 * rc:
            continue
        here = route.locate(*route.point_at(0.4 * route.length_m), 0)
        pose = VehicleState(here.x_m, here.y_m, here.heading_rad)
        ax, ay = route.point_at(0.4 * route.length_m + 4.0 * rc)
        ahead = route.locate(ax, ay, here.piece)
        nx, ny = -math.sin(ahead.heading_rad), math.cos(ahead.heading_rad)
        sep = 0.4 * rc + 2.0 * (rc + lim.tolerance_m)
        for off in (0.0, 3.5 * rc):  # on the route, and beside it
            bx, by = ax + off * nx, ay + off * ny
            if any(world.obstacles[i].distance(bx, by) < sep for i in world.near(bx, by, 3 * rc)):
                continue  # keep theorem 3's separation in the changed world
            changed = KnownWorld((*world.obstacles, Circle((bx, by), 0.4 * rc)), cell_m=world.cell_m)
            if off > 0.0:
                warm = planner.with_world(changed)
                recert_t.append(timed(partial(warm.certify, route, here.piece))[0])
                continue
            # what the controller does: re-certify the rest of the route, and when it fails, repair it
            # (Planner.replan: re-join it beyond the change, within 1 + slack of the shortest) ...
            args = (route, here.piece, pose, target, 0.1 * rc)
            dt, r1 = timed(partial(after_change, planner.with_world(changed), *args, True))
            repair_t.append(dt)
            # ... as against a plan from scratch from there, with the same memo (what it did before repairs)
            dt, r0 = timed(partial(after_change, planner.with_world(changed), *args, False))
            scratch_t.append(dt)
            cold_t.append(timed(partial(Planner(changed, lim).plan, pose, target, 0.1 * rc))[0])
            if isinstance(r1, Route) and isinstance(r0, Route):
                ratio.append(r1.length_m / r0.length_m)
                rejoined += r1.repaired
    print("| change | cases | p50 | p99 | max |")
    print("|---|---:|---:|---:|---:|")
    rows = (
        ("on the route: re-certified, repaired", repair_t),
        ("on the route: re-certified, planned from scratch", scratch_t),
        ("on the route: a cold planner of the changed world", cold_t),
        ("3.5 r_c beside it: re-certified", recert_t),
    )
    for label, ts in rows:
        print(
            f"| {label} | {len(ts)} | {1e3 * statistics.median(ts):.1f} | {1e3 * pct(ts, 0.99):.1f} | "
            f"{1e3 * max(ts):.1f} |"
        )
    print(
        f"(repairs: {rejoined} of {len(ratio)} re-join the old route, the others end at a goal; length against "
        f"the plan from scratch p50 {statistics.median(ratio):.4f}, max {max(ratio):.4f}; the repair's p99 / the "
        f"plan's p99 = {pct(repair_t, 0.99) / pct(scratch_t, 0.99):.2f})"
    )


def section_lattice(quick: bool) -> None:
    from bench_supervisor import THESIS, grid_world

    world, pitch = grid_world(2500, THESIS)
    rng = random.Random(5)
    times, lengths = [], []
    for _ in range(5 if quick else 20):
        g = rng.randrange(5, 40)
        start = VehicleState((g + 0.5) * pitch, (g + 0.5) * pitch, 0.0)  # on a lane, along it
        tx, ty = start.x_m + 3 * pitch, start.y_m + 2 * pitch
        dt, r = timed(lambda: Planner(world, THESIS).plan(start, (tx, ty + 0.5 * pitch), 100.0))  # noqa: B023
        times.append(dt)
        lengths.append(r.length_m / math.hypot(3 * pitch, 2.5 * pitch) if isinstance(r, Route) else math.nan)
    print()
    print("## Dense lattice (bench_supervisor's grid: gaps 2 (r_c + eps) + 200 m; missions 3 x 2.5 pitches)")
    print("| plans | p50 ms | p99 ms | route / straight p50 |")
    print("|---:|---:|---:|---:|")
    print(
        f"| {len(times)} | {1e3 * statistics.median(times):.0f} | {1e3 * pct(times, 0.99):.0f} | "
        f"{statistics.median([x for x in lengths if x == x] or [math.nan]):.3f} |"
    )


def section_liveness(worlds: int) -> None:
    print()
    print(f"## Liveness families ({worlds} worlds each, the three vehicles in turn; flown headless)")
    print(
        "| family | route: arrived | collisions | avoiding s (all) | detour vs route p50 / max "
        "| detour vs straight p50 / max | point-and-go arrived |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|")
    vehicles = list(VEHICLES)
    for name in FAMILIES:
        arrived = collided = pg = 0
        avoid_s = 0.0
        vs_route, vs_straight = [], []
        for w in range(worlds):
            _, sc = family(name, w // len(vehicles), vehicles[w % len(vehicles)])
            res = simulate(sc)
            s = res.summary()
            arrived += res.reached
            collided += swept_clearance(sc, res.trajectory)[0] <= 0.0
            avoid_s += s["mode_time_s"]["avoid_left"] + s["mode_time_s"]["avoid_right"]  # type: ignore[index]
            if res.reached:
                vs_route.append(float(s["detour_vs_route"]))  # type: ignore[arg-type]
                vs_straight.append(float(s["detour_vs_straight"]))  # type: ignore[arg-type]
            pg += simulate(dataclasses.replace(sc, mission="point_and_go")).reached
        print(
            f"| {name} | {arrived}/{worlds} | {collided} | {avoid_s:.1f} | "
            f"{statistics.median(vs_route):.3f} / {max(vs_route):.3f} | "
            f"{statistics.median(vs_straight):.3f} / {max(vs_straight):.3f} | {pg}/{worlds} |"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--liveness", type=int, metavar="N", help="only the liveness families, N worlds each")
    ap.add_argument("--replan", action="store_true", help="only section 2, the replan after a local change")
    args = ap.parse_args()
    if args.replan:
        section_replan(args.quick)
        return
    if args.liveness:
        section_liveness(args.liveness)
        return
    section_goal(args.quick)
    section_replan(args.quick)
    section_lattice(args.quick)
    section_liveness(6 if args.quick else 12)


if __name__ == "__main__":
    main()
