"""Routes are what docs/planner.md says (P3-P5): flyable, witnessed at r_c + eps + m, checked independently.

Every route planned here is sampled and each sample's two maneuver centres are measured against the
real obstacles with their own distance functions (tests/planner/checks.py), not the planner's
certificate; the pieces must join with one heading and no arc may be tighter than r_c.
"""

from __future__ import annotations

import math

import pytest
import shapely

from avoidd.geometry.obstacles import Circle, Polygon
from avoidd.offline.trapgen import family
from avoidd.offline.worldgen import VEHICLES, random_valid_scenario
from avoidd.planner import NoRoute, Planner, PlannerParams, Route
from avoidd.vehicle import VehicleLimits, VehicleState, arc
from avoidd.world import KnownWorld
from tests.common import THESIS
from tests.planner.checks import assert_flyable, least_witness_m


def _plan(sc):  # type: ignore[no-untyped-def]
    lim = sc.limits
    planner = Planner(sc.world(), lim)
    eff = arc(sc.start, 0.0, lim.delay_s, lim.speed_m_s)
    return planner, planner.plan(eff, sc.target, sc.arrival_radius_m)


def _check(route: Route, sc, planner: Planner) -> None:  # type: ignore[no-untyped-def]
    k = planner.constants
    assert route.certified_m == route.first_move_m == k.witness_m  # these starts have clearance to spare
    assert_flyable(route, sc.limits)
    least = least_witness_m(route, sc.obstacles, sc.limits, step_m=0.02 * k.rc)
    assert least >= k.witness_m - 1e-6, f"a sample's best maneuver centre is {least:.3f} m from an obstacle"
    assert math.hypot(route.goal[0] - sc.target[0], route.goal[1] - sc.target[1]) <= sc.arrival_radius_m
    start = route.start_state()
    assert (start.x_m, start.y_m) == pytest.approx(
        arc(sc.start, 0.0, sc.limits.delay_s, sc.limits.speed_m_s)[:2], abs=1e-6 * k.rc
    )


@pytest.mark.parametrize("vehicle", list(VEHICLES))
@pytest.mark.parametrize("seed", range(8))
def test_routes_in_random_worlds_are_flyable_and_witnessed(seed: int, vehicle: str) -> None:
    sc = random_valid_scenario(seed, vehicle)
    planner, route = _plan(sc)
    assert isinstance(route, Route), route
    _check(route, sc, planner)
    start = route.start_state()  # the effect state: the start flown straight for T_d
    straight = math.hypot(sc.target[0] - start.x_m, sc.target[1] - start.y_m)
    assert route.length_m >= straight - sc.arrival_radius_m - 1e-6  # it ends in the arrival disc


@pytest.mark.parametrize("name", ["u_trap", "maze", "close_target", "passage"])
@pytest.mark.parametrize("vehicle", list(VEHICLES))
def test_routes_in_the_liveness_families_are_flyable_and_witnessed(name: str, vehicle: str) -> None:
    _, sc = family(name, 1, vehicle)
    planner, route = _plan(sc)
    assert isinstance(route, Route), route
    _check(route, sc, planner)


def test_a_passage_just_wider_than_two_maneuver_radii_is_flown_through() -> None:
    """2 (r_c + eps) + 2 eps wide: going round the blocks would be more than twice as long."""
    doc, sc = family("passage", 3, "aircraft")
    planner, route = _plan(sc)
    assert isinstance(route, Route)
    straight = math.hypot(sc.target[0] - sc.start.x_m, sc.target[1] - sc.start.y_m)
    assert route.length_m < 1.1 * straight


@pytest.mark.parametrize("label", ["copter", "plane"])
def test_a_passage_stays_open_to_routes_that_turn_with_headroom(label: str) -> None:
    """The daemon's routes turn on rho_p = 1.111 r_c (P6, headroom): the passage's circles of radius r_c are offered
    too (P3), so the fitted copter's and ArduPlane's passages (their own eps) are flown through, not round."""
    speed, delay, step = (10.0, 0.4, 0.02) if label == "copter" else (22.0, 0.5, 0.04)
    lim = VehicleLimits(speed, 0.25, delay, step, VehicleLimits.default_tolerance_m(speed, delay, step))
    doc, sc = family("passage", 0, label, lim)
    eff = arc(sc.start, 0.0, lim.delay_s, lim.speed_m_s)
    planner = Planner(sc.world(), lim, PlannerParams(turn_radius_factor=1.0 / 0.9))
    route = planner.plan(eff, sc.target, sc.arrival_radius_m)
    assert isinstance(route, Route), route
    straight = math.hypot(sc.target[0] - sc.start.x_m, sc.target[1] - sc.start.y_m)
    assert route.length_m < 1.05 * straight
    assert_flyable(route, lim)
    least = least_witness_m(route, sc.obstacles, lim, step_m=0.02 * lim.turn_radius_m)
    assert least >= planner.constants.witness_m - 1e-6


@pytest.mark.parametrize("label", ["copter", "plane"])
def test_routes_with_headroom_turn_on_rho_p_beside_a_target(label: str) -> None:
    """The passage's r_c circles are a passage's only: beside a target (close_target) every arc but the first
    move's keeps rho_p = 1.111 r_c, the follower's headroom on a real autopilot (P6)."""
    speed, delay, step = (10.0, 0.4, 0.02) if label == "copter" else (22.0, 0.5, 0.04)
    lim = VehicleLimits(speed, 0.25, delay, step, VehicleLimits.default_tolerance_m(speed, delay, step))
    f, arcs = 1.0 / 0.9, 0
    for seed in range(16):  # (the plane's seeds 5 and 14 turned mid-route on r_c when the target's were offered)
        _, sc = family("close_target", seed, label, lim)
        eff = arc(sc.start, 0.0, lim.delay_s, lim.speed_m_s)
        route = Planner(sc.world(), lim, PlannerParams(turn_radius_factor=f)).plan(eff, sc.target, sc.arrival_radius_m)
        if not isinstance(route, Route):
            continue
        radii = [p.radius_m for p in route.pieces[1:] if getattr(p, "radius_m", 0.0)]
        arcs += len(radii)
        assert all(r >= f * lim.turn_radius_m - 1e-6 for r in radii), (seed, radii)
    assert arcs > 0, "no route turned after its first move: the test checks nothing"


def test_a_u_trap_is_planned_round_not_into() -> None:
    """The route never enters the U's cavity: no sample lies inside the U's convex hull."""
    doc, sc = family("u_trap", 0, "aircraft")
    _, route = _plan(sc)
    assert isinstance(route, Route)
    hull = sc.obstacles[0].shape().convex_hull
    xs, ys = route.sample(50.0)
    inside = sum(hull.contains(shapely.Point(x, y)) for x, y in zip(xs, ys, strict=True))
    assert inside == 0


def test_a_target_inside_an_obstacle_is_refused_with_the_obstacle_named() -> None:
    world = KnownWorld((Circle((5000.0, 0.0), 800.0),), cell_m=2000.0)
    r = Planner(world, THESIS).plan(VehicleState(0.0, 0.0, 0.0), (5100.0, 0.0), 100.0)
    assert isinstance(r, NoRoute) and r.reason == "the target lies inside obstacles[0]" and r.proven


def test_a_target_in_a_pocket_too_narrow_for_a_maneuver_has_no_route() -> None:
    """A C-shaped obstacle whose mouth is narrower than 2 (r_c + eps): no certified route reaches inside."""
    rc = THESIS.turn_radius_m
    c = Polygon(
        (
            (0, -4 * rc),
            (8 * rc, -4 * rc),
            (8 * rc, 4 * rc),
            (0, 4 * rc),
            (0, 0.5 * rc),
            (2 * rc, 0.5 * rc),
            (2 * rc, 3 * rc),
            (6 * rc, 3 * rc),
            (6 * rc, -3 * rc),
            (2 * rc, -3 * rc),
            (2 * rc, -0.5 * rc),
            (0, -0.5 * rc),
        )
    )  # fmt: skip  (a slot 1 r_c wide into a cavity 4 r_c x 6 r_c)
    r = Planner(KnownWorld((c,), cell_m=2 * rc), THESIS).plan(VehicleState(-6 * rc, 0, 0), (4 * rc, 0), 100.0)
    assert isinstance(r, NoRoute) and r.proven  # the cavity's free space is cut off from the start's (reach.py)
    assert "cut off" in r.reason


def test_a_target_too_close_to_an_obstacle_is_reached_on_its_arrival_disc() -> None:
    """Closer than eps + m, no witness can end at the target itself; the route ends within the arrival disc."""
    world = KnownWorld((Circle((8000.0, 0.0), 800.0),), cell_m=2000.0)
    planner = Planner(world, THESIS)
    target = (8000.0, 800.0 + 20.0)  # 20 m from the disc, eps + m = 40.5 m
    r = planner.plan(VehicleState(0.0, 3000.0, 0.0), target, 100.0)
    assert isinstance(r, Route)
    assert 0.0 < math.hypot(r.goal[0] - target[0], r.goal[1] - target[1]) <= 100.0
    assert isinstance(planner.plan(VehicleState(0.0, 3000.0, 0.0), target, 0.0), NoRoute)


def test_no_viable_maneuver_at_the_start_is_no_route() -> None:
    world = KnownWorld((Circle((0.0, 0.0), 3000.0),), cell_m=2000.0)  # heading straight at it, 100 m away
    r = Planner(world, THESIS).plan(VehicleState(0.0, 3100.0, -0.5 * math.pi), (9000.0, 0.0))
    assert isinstance(r, NoRoute) and "no avoidance maneuver is viable" in r.reason and not r.proven


def test_a_search_over_budget_says_so() -> None:
    _, sc = family("maze", 2, "aircraft")
    planner = Planner(sc.world(), sc.limits, PlannerParams(max_expansions=2))
    r = planner.plan(sc.start, sc.target, sc.arrival_radius_m)
    assert isinstance(r, NoRoute) and "expanded 2 states" in r.reason


def test_a_changed_world_keeps_the_memo_of_the_obstacles_it_shares() -> None:
    """with_world: the same answers as a fresh planner, and the shared obstacles' geometry is not rebuilt."""
    sc = random_valid_scenario(5, "aircraft")
    planner, first = _plan(sc)
    assert isinstance(first, Route)
    extra = Circle((sc.target[0] + 30_000.0, sc.target[1] + 30_000.0), 500.0)  # far away: changes nothing
    world2 = KnownWorld((*sc.obstacles, extra), cell_m=sc.world().cell_m)
    carried = planner.with_world(world2)
    assert carried._memo.circles_of.keys() == planner._memo.circles_of.keys()
    eff = arc(sc.start, 0.0, sc.limits.delay_s, sc.limits.speed_m_s)
    again = carried.plan(eff, sc.target, sc.arrival_radius_m)
    fresh = Planner(world2, sc.limits).plan(eff, sc.target, sc.arrival_radius_m)
    assert isinstance(again, Route) and isinstance(fresh, Route)
    assert again.pieces == fresh.pieces == first.pieces


def test_a_route_is_no_longer_certified_once_an_obstacle_lands_on_it() -> None:
    world = KnownWorld((), cell_m=2000.0)
    planner = Planner(world, THESIS)
    route = planner.plan(VehicleState(0.0, 0.0, 0.0), (20_000.0, 0.0))
    assert isinstance(route, Route) and len(route.pieces) == 1 and planner.certify(route)
    blocked = planner.with_world(KnownWorld((Circle((10_000.0, 0.0), 300.0),), cell_m=2000.0))
    assert not blocked.certify(route)
    # beside it, 600 m off: the witness on the far side keeps its clearance, so the route still holds
    assert planner.with_world(KnownWorld((Circle((10_000.0, 900.0), 300.0),), cell_m=2000.0)).certify(route)
    assert planner.with_world(KnownWorld((Circle((10_000.0, 4000.0), 300.0),), cell_m=2000.0)).certify(route)
