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
from avoidd.offline.simulate import simulate
from avoidd.planner import NoRoute, Planner, PlannerParams, Route
from avoidd.planner.goalmargin import NEED, freest_goal
from avoidd.vehicle import arc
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


def test_a_goal_that_leaves_less_than_the_floor_is_not_planned_to_and_says_why() -> None:
    """The plane's seed 1: the disc's points at 0.9 a are nearer the obstacle than eps; no route, a reason."""
    sc = _world("plane", 1)
    _, found = _plan(sc)
    assert isinstance(found, NoRoute) and not found.proven
    assert "below the floor 1.72 m" in found.reason, found.reason
    # a floor below what the goal allows would not help here: 0.9 a leaves nothing beyond eps
    _, again = _plan(sc, PlannerParams(margin_floor_m=0.01))
    assert isinstance(again, NoRoute) and "below the floor 0.01 m" in again.reason


def test_a_goal_that_holds_m_keeps_m() -> None:
    """The copter's seed 3 (the target 6.1 m from its disc): a route with m itself, not a narrowed one."""
    sc = _world("copter", 3)
    planner, route = _plan(sc)
    assert isinstance(route, Route) and route.margin_m == planner.constants.margin_m
