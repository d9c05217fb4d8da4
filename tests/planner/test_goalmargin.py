"""A goal nearer than the margin (docs/planner.md, P3): the route is planned with the margin the goal allows.

The worlds are the close_target family scaled to the fitted vehicles (tests/daemon/test_route_families.py),
where the margin m = eps / 2 left no goal to end a route on and the flight fell back to point-and-go. Each
route is checked independently (tests/planner/checks.py: its maneuver centres measured against the real
obstacles), and the flights by the swept check; arrival is the trajectory's.
"""

from __future__ import annotations

import copy
import math

import pytest

from avoidd.files.scenario import Scenario, parse_scenario
from avoidd.geometry.obstacles import Circle
from avoidd.offline.simulate import simulate
from avoidd.planner import NoRoute, Planner, PlannerParams, Route
from avoidd.planner.goalmargin import NEED, floor_proof, freest_goal
from avoidd.planner.reach import target_proof
from avoidd.vehicle import VehicleLimits, arc
from avoidd.world import KnownWorld
from tests.daemon.test_route_families import scaled
from tests.planner.checks import assert_flyable, least_witness_m
from tests.swept import assert_no_collision

NARROWED = [("copter", 1), ("plane", 2), ("plane", 3)]  # no route with m; one with the margin the goal allows


def _world(vtype: str, seed: int) -> Scenario:
    return parse_scenario(copy.deepcopy(scaled("close_target", seed, vtype)), f"close_target-{vtype}-{seed}")


def _plan(sc: Scenario, params: PlannerParams | None = None) -> tuple[Planner, Route | NoRoute]:
    lim = sc.limits
    planner = Planner(sc.world(), lim, params or PlannerParams())
    eff = arc(sc.start, 0.0, lim.delay_s, lim.speed_m_s)
    return planner, planner.plan(eff, sc.target, sc.arrival_radius_m)


@pytest.mark.parametrize(("vtype", "seed"), NARROWED)
def test_a_route_is_planned_with_the_margin_the_goal_allows_and_holds_it(vtype: str, seed: int) -> None:
    sc = _world(vtype, seed)
    planner, route = _plan(sc)
    assert isinstance(route, Route), route
    k = planner.constants
    # the margin is the goal's: (clr(g*) - eps) / NEED, below m and above the floor eps / 10
    g = freest_goal(planner, sc.target, sc.arrival_radius_m, 0.9)
    clr = max(sc.world().obstacles[0].distance(*g), sc.world().obstacles[0].distance(*sc.target))
    assert route.margin_m == pytest.approx((clr - k.eps) / NEED, rel=1e-9)
    assert 0.1 * k.eps <= route.margin_m < k.margin_m
    # with m itself the search finds none (what made the flight point before)
    assert isinstance(planner._plan(arc(sc.start, 0.0, sc.limits.delay_s, sc.limits.speed_m_s), sc.target,
                                    sc.arrival_radius_m), NoRoute)  # fmt: skip
    # independently: every sample keeps a maneuver centre r_c + eps + m' from the real obstacle (less the chords')
    assert_flyable(route, sc.limits)
    r_m = k.rc + k.eps
    least = least_witness_m(route, sc.world().obstacles, sc.limits, 0.05 * k.rc, skip_first=True)
    assert least >= r_m + route.margin_m - 1e-6 * k.rc
    # and the route ends in the arrival disc
    gx, gy = route.goal
    assert math.hypot(gx - sc.target[0], gy - sc.target[1]) < sc.arrival_radius_m


@pytest.mark.parametrize(("vtype", "seed"), NARROWED)
def test_the_narrowed_route_is_flown_from_the_start_and_arrives(vtype: str, seed: int) -> None:
    """P7 with m': one plan, the route's, no avoidance, the flight within m' / 2 of it, no collision."""
    sc = _world(vtype, seed)
    result = simulate(sc)
    assert result.reached and not result.collided and result.mission == "route"
    assert len(result.routes) == 1 and not result.plans[1:], result.plans
    route = result.routes[0]
    assert "margin" in result.plans[0].message and result.plans[0].narrowed_margin_m == route.margin_m
    assert result.summary()["route_margin_m"] == round(route.margin_m, 3)
    assert not any(m.avoiding for m in result.trajectory.mode)
    clearance = assert_no_collision(sc, result.trajectory)
    assert clearance >= sc.limits.tolerance_m + 0.5 * route.margin_m


def test_a_disc_below_the_floor_is_proven_to_have_no_route_and_says_why() -> None:
    """The plane's seed 1 (P3 "Below the floor"): the target 8.95 m from its disc, a = 8.8 m, so no point of the
    arrival disc is more than 0.59 m beyond eps = 17.16 m: no route with the floor 1.72 m exists, in any graph."""
    sc = _world("plane", 1)
    _, found = _plan(sc)
    assert isinstance(found, NoRoute) and found.proven
    assert found.reason == (
        "the arrival disc (a = 8.8 m round a target 8.95 m from obstacles[0]) has at most 0.59 m beyond "
        "eps = 17.16 m, below the margin floor 1.72 m a route keeps"
    )
    # with a floor of 0.01 m it is no proof; the planner's goals at 0.9 a have nothing beyond eps, so the search
    # finds none and says so (a route ending nearer the rim is not among those it searches: P5, incompleteness)
    _, again = _plan(sc, PlannerParams(margin_floor_m=0.01))
    assert isinstance(again, NoRoute) and not again.proven and "below the floor 0.01 m" in again.reason


PLANE = VehicleLimits(22.0, 0.25, 0.5, 0.04, 17.16)  # the fitted plane's (eps auto at 25 Hz): m = 8.58, floor 1.716 m


@pytest.mark.parametrize(
    ("clear_m", "a_m", "floor_m", "proof"),
    [
        (8.95, 8.8, None, True),  # the rim 0.59 m beyond eps: below eps / 10 = 1.716 m
        (9.0, 9.8, None, True),  # 1.64 m: just below
        (10.0, 9.0, None, False),  # 1.84 m: above (no proof; whether a route is found is the search's)
        (17.0, 0.0, None, True),  # no arrival disc: the target itself 0.16 m beyond eps
        (8.95, 8.8, 0.5, False),  # a floor chosen below the room
        (15.0, 8.8, 50.0, True),  # a floor chosen above m is m = 8.58 m: 6.64 m of room is below it
        (20.0, 8.8, 50.0, False),  # ... 11.64 m is not
    ],
)
def test_the_floor_proof_is_the_rim_bound(clear_m: float, a_m: float, floor_m: float | None, proof: bool) -> None:
    """clr(T) + a < eps + min(m, m_floor): no route with the floor ends in the disc (goalmargin.floor_proof)."""
    world = KnownWorld((Circle((1000.0, 0.0), 90.0),))
    target = (1000.0 - 90.0 - clear_m, 0.0)
    planner = Planner(world, PLANE, PlannerParams(margin_floor_m=floor_m))
    k = planner.constants
    floor = min(k.margin_m, 0.1 * k.eps if floor_m is None else floor_m)
    assert (clear_m + a_m < k.eps + floor) is proof  # the table's own arithmetic
    why = floor_proof(planner, target, a_m)
    assert (why is not None) is proof, why
    assert target_proof(world, PLANE, target, a_m) is None  # the supervisor alone would let the vehicle near


def test_a_goal_that_holds_m_keeps_m() -> None:
    """The copter's seed 3 (the target 6.1 m from its disc): a route with m itself, not a narrowed one."""
    sc = _world("copter", 3)
    planner, route = _plan(sc)
    assert isinstance(route, Route) and route.margin_m == planner.constants.margin_m
