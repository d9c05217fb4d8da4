"""The repair after a local change (docs/planner.md, P5 "Repair"; avoidd/planner/repair.py, planner.py).

Checked independently of the planner's certificate (tests/planner/checks.py): the repaired route
keeps every maneuver-centre clearance the certificate claims, in the changed world, measured by
the obstacles' own distance functions; it flies (one heading at every join, no arc tighter than
r_c); it ends with the old route's own pieces (it re-joins it); and it is no longer than
(1 + repair_slack) times the shortest route a planner of the changed world finds from scratch.
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace

import pytest

from avoidd.geometry.obstacles import Circle
from avoidd.planner.params import PlannerParams
from avoidd.planner.planner import Planner
from avoidd.planner.repair import rejoins_of
from avoidd.planner.replan import Reason, RouteController
from avoidd.planner.route import Line, Route
from avoidd.vehicle import VehicleState
from avoidd.world import KnownWorld
from tests.common import ROOT, THESIS
from tests.planner.checks import assert_flyable, least_witness_m

sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_planner import AIRCRAFT, field, missions  # noqa: E402

TARGET = (30_000.0, 0.0)
BEND = Circle((22_000.0, 300.0), 1500.0)  # the route turns round it, 22 km on
NEW = Circle((8000.0, 0.0), 800.0)  # and this one lands on it, 8 km on


def _shared_tail(a: Route, b: Route) -> int:
    """How many pieces the two routes end with in common."""
    n = 0
    for p, q in zip(reversed(a.pieces), reversed(b.pieces), strict=False):
        if p != q:
            break
        n += 1
    return n


def test_a_route_that_holds_is_its_own_repair_and_nothing_is_re_joined() -> None:
    world = KnownWorld((BEND,), cell_m=2000.0)
    p = Planner(world, THESIS)
    route = p.plan(VehicleState(0.0, 0.0, 0.0), TARGET, 100.0)
    assert isinstance(route, Route)
    assert p.repair(VehicleState(0.0, 0.0, 0.0), route, 0, TARGET, 100.0) is route
    assert rejoins_of(route, 0, lambda _: True, 1000.0, 1000.0) is None


def test_an_obstacle_on_the_route_is_repaired_round_it_and_the_route_re_joined() -> None:
    before = Planner(KnownWorld((BEND,), cell_m=2000.0), THESIS)
    start = VehicleState(0.0, 0.0, 0.0)
    route = before.plan(start, TARGET, 100.0)
    assert isinstance(route, Route)
    changed = KnownWorld((BEND, NEW), cell_m=2000.0)
    p = before.with_world(changed)
    here = VehicleState(1000.0, 0.0, 0.0)
    assert not p.certify(route, 1)
    fixed = p.replan(here, TARGET, 100.0, route, 1)
    assert isinstance(fixed, Route) and fixed.repaired
    assert _shared_tail(fixed, route) >= 1  # it ends as the old route does
    k = p.constants
    assert least_witness_m(fixed, changed.obstacles, THESIS, 20.0, skip_first=True) >= k.witness_m - k.tol
    assert_flyable(fixed, THESIS)
    assert min(NEW.distance(x, y) for x, y in zip(*fixed.sample(50.0), strict=True)) > THESIS.tolerance_m  # round it
    cold = Planner(changed, THESIS).plan(here, TARGET, 100.0)
    assert isinstance(cold, Route)
    assert fixed.length_m <= (1.0 + k.params.repair_slack) * cold.length_m


def test_without_slack_a_repair_is_no_longer_than_the_plan_from_scratch() -> None:
    """slack 0: the ends are exact and nothing is weighted, so the search keeps A*'s optimality over its graph."""
    params = PlannerParams(repair_slack=0.0)
    before = Planner(KnownWorld((BEND,), cell_m=2000.0), THESIS, params)
    route = before.plan(VehicleState(0.0, 0.0, 0.0), TARGET, 100.0)
    assert isinstance(route, Route)
    changed = KnownWorld((BEND, NEW), cell_m=2000.0)
    here = VehicleState(1000.0, 0.0, 0.0)
    fixed = before.with_world(changed).replan(here, TARGET, 100.0, route, 1)
    cold = Planner(changed, THESIS, params).plan(here, TARGET, 100.0)
    assert isinstance(fixed, Route) and isinstance(cold, Route)
    assert fixed.length_m <= cold.length_m * (1.0 + 1e-9)


def test_a_line_is_re_joined_only_beyond_the_part_the_new_world_fails() -> None:
    route = Route.of((Line(0.0, 0.0, 10_000.0, 0.0),), (10_000.0, 0.0))
    # the line fails wherever it starts before x = 6,000 m
    ends = rejoins_of(route, 0, lambda q: isinstance(q, Line) and q.ax >= 6000.0, 1000.0, 1000.0)
    assert ends is not None and ends
    xs = sorted({round(e.tail[0].ax) for e in ends})
    assert xs[0] >= 6000 and xs[-1] <= 9000
    for e in ends:  # each circle is tangent to the line at its tail's start, turning onto it
        qx, qy = e.tail[0].ax, e.tail[0].ay
        assert math.hypot(qx - e.cx, qy - e.cy) == pytest.approx(e.radius_m)
        assert e.cx == pytest.approx(qx) and abs(e.cy) == pytest.approx(1000.0)
        assert e.direction == (1 if e.cy > 0 else -1)  # counter-clockwise on the left, flown east at Q
        assert e.tail_m == pytest.approx(10_000.0 - qx)


def test_the_controller_repairs_then_plans_the_shortest_as_a_refresh() -> None:
    ctl = RouteController(THESIS, TARGET, 100.0)
    cs = ctl.start(KnownWorld((BEND,), cell_m=2000.0), VehicleState(0.0, 0.0, 0.0))
    changed = KnownWorld((BEND, NEW), cell_m=2000.0)
    after = ctl.step(cs, VehicleState(1000.0, 0.0, 0.0), False, 3.4, changed)
    event = after.log[-1]
    assert event.reason is Reason.WORLD and event.repaired and after.route is not None and after.route.repaired
    assert "repaired: re-joins the route it replaces (the shortest follows)" in event.message
    assert after.changed  # the shortest is still to come
    assert ctl.step(after, VehicleState(1300.0, 0.0, 0.0), False, 3.6).log == after.log  # not before world_period_s
    later = ctl.step(after, VehicleState(2500.0, 0.0, 0.0), False, 3.4 + ctl.rules.world_period_s)
    assert later.log[-1].reason is Reason.REFRESH and later.route is not None and not later.route.repaired
    assert not later.changed


def test_repairs_in_a_field_of_obstacles_hold_fly_re_join_and_stay_within_the_slack() -> None:
    """The benchmark's case (bench_planner.py, section 2) on 1,000 obstacles: an obstacle lands on the route 4 r_c
    ahead of the vehicle, 40 % along it."""
    lim = AIRCRAFT
    rc = lim.turn_radius_m
    world = field(1000, lim)
    checked = rejoined = 0
    for start, target in missions(world, lim, 30, seed=7):
        planner = Planner(world, lim)
        route = planner.plan(start, target, 0.1 * rc)
        if not isinstance(route, Route) or route.length_m < 10 * rc:
            continue
        here = route.locate(*route.point_at(0.4 * route.length_m), 0)
        ax, ay = route.point_at(0.4 * route.length_m + 4.0 * rc)
        sep = 0.4 * rc + 2.0 * (rc + lim.tolerance_m)
        if any(world.obstacles[i].distance(ax, ay) < sep for i in world.near(ax, ay, 3 * rc)):
            continue
        changed = KnownWorld((*world.obstacles, Circle((ax, ay), 0.4 * rc)), cell_m=world.cell_m)
        p = planner.with_world(changed)
        pose = VehicleState(here.x_m, here.y_m, here.heading_rad)
        if p.certify(route, here.piece):
            continue
        fixed = p.replan(pose, target, 0.1 * rc, route, here.piece)
        cold = Planner(changed, lim).plan(pose, target, 0.1 * rc)
        assert isinstance(fixed, Route) and isinstance(cold, Route)
        k = p.constants
        xs, ys = fixed.sample(0.5 * rc)  # the obstacles any maneuver centre of the route could come within R + m of
        near = {i for x, y in zip(xs, ys, strict=True) for i in changed.near(x, y, 1.5 * rc + k.witness_m)}
        assert near >= {len(world.obstacles)}  # the new one among them
        obstacles = [changed.obstacles[i] for i in sorted(near)]
        assert least_witness_m(fixed, obstacles, lim, 50.0, skip_first=True) >= k.witness_m - k.tol
        assert_flyable(fixed, lim)
        assert fixed.length_m <= (1.0 + k.params.repair_slack) * cold.length_m
        if fixed.repaired:
            rejoined += 1
            assert _shared_tail(fixed, route) >= 1
        checked += 1
    print(f"repairs checked {checked}, re-joined {rejoined}")
    assert checked >= 8 and rejoined >= 1, (checked, rejoined)


def test_an_optimistic_world_is_planned_from_scratch_not_repaired() -> None:
    """A mapped world's planning world is not the real one (exact_world false): no repair there (P5 "Repair", 4)."""
    ctl = RouteController(THESIS, TARGET, 100.0, exact_world=False)
    cs = ctl.start(KnownWorld((BEND,), cell_m=2000.0), VehicleState(0.0, 0.0, 0.0))
    after = ctl.step(cs, VehicleState(1000.0, 0.0, 0.0), False, 3.4, KnownWorld((BEND, NEW), cell_m=2000.0))
    assert after.log[-1].reason is Reason.WORLD and after.route is not None
    assert not after.route.repaired and not after.log[-1].repaired and not after.changed


def test_a_route_planned_for_other_limits_is_not_repaired() -> None:
    """A lower turn-rate limit (a larger r_c) or a wider epsilon: the old route's certificate is not this planner's, and
    its tail may turn tighter than the new r_c, so the plan is from scratch."""
    before = Planner(KnownWorld((BEND,), cell_m=2000.0), THESIS)
    route = before.plan(VehicleState(0.0, 0.0, 0.0), TARGET, 100.0)
    assert isinstance(route, Route)
    changed = KnownWorld((BEND, NEW), cell_m=2000.0)
    here = VehicleState(1000.0, 0.0, 0.0)
    for limits in (replace(THESIS, max_turn_rate_rad_s=0.2), replace(THESIS, tolerance_m=2.0 * THESIS.tolerance_m)):
        p = Planner(changed, limits)
        assert p.repair(here, route, 1, TARGET, 100.0) is None
        fixed = p.replan(here, TARGET, 100.0, route, 1)
        assert isinstance(fixed, Route) and not fixed.repaired
        assert_flyable(fixed, limits)
