"""What a planner of a changed world carries changes no answer (avoidd/planner/planner.py, P5, P7).

* a carried passage-circle memo holds what a fresh computation in the changed world gives, and a
  change far from everything carries it all;
* a warm planner of a field of obstacles of every kind, after an obstacle landed on its route, plans
  the route a cold planner of the changed world plans (bench_planner's section 2, smaller);
* re-certifying a route after a change (pieces nearest the new obstacle first) answers as certifying
  every piece in order does.
"""

from __future__ import annotations

import math
import random

import pytest

from avoidd.files.scenario_reader import ScenarioReader, parse_obstacle
from avoidd.geometry.obstacles import Circle, Obstacle
from avoidd.offline.trapgen import family
from avoidd.offline.worldgen import KINDS, VEHICLES, random_obstacle
from avoidd.planner import Planner, Route
from avoidd.planner.candidates import passage_circles
from avoidd.planner.witness import certify
from avoidd.vehicle import VehicleLimits, VehicleState, arc
from avoidd.world import KnownWorld

AIRCRAFT = VEHICLES["aircraft"]


def _obstacle(d: dict) -> Obstacle:
    """worldgen's obstacle document as the scenario reader builds it."""
    return parse_obstacle(ScenarioReader("<worldgen>"), d, "obstacle")


def _field(side: int, lim: VehicleLimits, seed: int) -> KnownWorld:
    """bench_planner's field, smaller: obstacles of every kind on a jittered 7 r_c grid (theorem 3 holds)."""
    rng = random.Random(seed)
    rc = lim.turn_radius_m
    out: list[Obstacle] = []
    for gx in range(side):
        for gy in range(side):
            if rng.random() < 0.8:
                cx = (gx + 0.5) * 7.0 * rc + rng.uniform(-0.6, 0.6) * rc
                cy = (gy + 0.5) * 7.0 * rc + rng.uniform(-0.6, 0.6) * rc
                out.append(_obstacle(random_obstacle(rng, cx, cy, rng.uniform(0.2, 1.2) * rc, KINDS)))
    return KnownWorld(tuple(out), cell_m=2.0 * rc)


def _clear(world: KnownWorld, x: float, y: float, d: float) -> bool:
    return all(world.obstacles[i].distance(x, y) > d for i in world.near(x, y, d))


def _changes(count: int, seed: int) -> list[tuple[KnownWorld, Planner, Route, VehicleState, tuple, KnownWorld]]:
    """Replans as bench_planner's section 2 makes them: 40 % along a route, an obstacle 4 r_c ahead on it."""
    lim, rc = AIRCRAFT, AIRCRAFT.turn_radius_m
    world = _field(9, lim, seed)
    rng = random.Random(seed)
    x0, y0, x1, y1 = world.extent()
    out: list[tuple[KnownWorld, Planner, Route, VehicleState, tuple, KnownWorld]] = []
    while len(out) < count:
        sx, sy, th = rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-math.pi, math.pi)
        d, a = rng.uniform(15, 25) * rc, rng.uniform(-math.pi, math.pi)
        tx, ty = sx + d * math.cos(a), sy + d * math.sin(a)
        if not (x0 < tx < x1 and y0 < ty < y1 and _clear(world, sx, sy, 3 * rc) and _clear(world, tx, ty, rc)):
            continue
        planner = Planner(world, lim)
        route = planner.plan(VehicleState(sx, sy, th), (tx, ty), 0.1 * rc)
        if not isinstance(route, Route) or route.length_m < 10 * rc:
            continue
        here = route.locate(*route.point_at(0.4 * route.length_m), 0)
        bx, by = route.point_at(0.4 * route.length_m + 4.0 * rc)
        if not _clear(world, bx, by, 0.4 * rc + 2.0 * (rc + lim.tolerance_m)):
            continue
        changed = KnownWorld((*world.obstacles, Circle((bx, by), 0.4 * rc)), cell_m=world.cell_m)
        out.append((world, planner, route, VehicleState(here.x_m, here.y_m, here.heading_rad), (tx, ty), changed))
    return out


CHANGES = _changes(6, seed=3)


@pytest.mark.parametrize("case", range(len(CHANGES)))
def test_a_warm_planner_of_a_changed_field_plans_what_a_cold_one_plans(case: int) -> None:
    _, planner, _, pose, target, changed = CHANGES[case]
    a = 0.1 * AIRCRAFT.turn_radius_m
    warm = planner.with_world(changed)
    got, cold = warm.plan(pose, target, a), Planner(changed, AIRCRAFT).plan(pose, target, a)
    assert isinstance(got, Route) and isinstance(cold, Route)
    assert got.length_m == pytest.approx(cold.length_m, rel=1e-9) and len(got.pieces) == len(cold.pieces)
    again = warm.plan(pose, target, a)  # the same world again: every passage memo entry reused
    assert isinstance(again, Route) and again.length_m == pytest.approx(cold.length_m, rel=1e-9)


def test_a_carried_passage_memo_is_what_the_changed_world_gives() -> None:
    rc = AIRCRAFT.turn_radius_m
    carried = dropped = 0
    for world, planner, _, pose, target, changed in CHANGES:
        x1, y1 = world.extent()[2:]
        far = KnownWorld((*world.obstacles, Circle((x1 + 50 * rc, y1 + 50 * rc), rc)), cell_m=world.cell_m)
        old = planner._memo.passages
        assert set(planner.with_world(far)._memo.passages) == set(old)  # nothing near: all carried
        for w in (changed, far):
            warm = planner.with_world(w)
            memo, k = warm._memo, warm.constants
            for (i, tx, ty), specs in memo.passages.items():
                assert passage_circles(memo.clearance, i, w.obstacles[i], k, (tx, ty)) == specs
            if w is changed:
                carried += len(memo.passages)
                dropped += len(old) - len(memo.passages)
        warm.plan(pose, target, 0.1 * rc)
    assert carried > 0 and dropped > 0  # the change near the route drops some and keeps others


@pytest.mark.parametrize("name", ["u_trap", "maze"])
def test_recertifying_after_a_change_answers_as_every_piece_in_order(name: str) -> None:
    _, sc = family(name, 0, "fast_uav")
    lim, rc = sc.limits, sc.limits.turn_radius_m
    world = sc.world()
    planner = Planner(world, lim)
    route = planner.plan(arc(sc.start, 0.0, lim.delay_s, lim.speed_m_s), sc.target, sc.arrival_radius_m)
    assert isinstance(route, Route)
    answers = []
    for share, off in ((0.5, 0.0), (0.5, 3.5), (0.9, 0.0)):
        ax, ay = route.point_at(share * route.length_m)
        changed = KnownWorld((*world.obstacles, Circle((ax, ay + off * rc), 0.2 * rc)), cell_m=world.cell_m)
        warm = planner.with_world(changed)
        k = warm.constants
        expected = all(certify(p, warm._memo.clearance, k.rc, k.tol).ok for p in route.pieces)
        assert warm.certify(route) == expected
        answers.append(expected)
    assert False in answers  # an obstacle on the route fails it
