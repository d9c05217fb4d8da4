"""What a refusal may say (docs/planner.md, P7): "no feasible route" only when none exists (avoidd/planner/reach.py).

A proof must never be wrong: where a route is found, or a flight arrives, nothing may be proven
unreachable. When the search merely finds nothing, the flight goes on with point-and-go, the
supervisor keeping it safe, and the summary and the log say so.
"""

from __future__ import annotations

import logging

import pytest

from avoidd.files.scenario import parse_scenario
from avoidd.geometry.obstacles import Circle, Polygon
from avoidd.offline.simulate import simulate
from avoidd.offline.trapgen import FAMILIES, family
from avoidd.planner import NoRoute, Planner, Route
from avoidd.planner.reach import cut_off_proof, free_space, target_proof
from avoidd.vehicle import VehicleState, arc
from avoidd.world import KnownWorld
from tests.common import THESIS
from tests.swept import assert_no_collision

RC, EPS = THESIS.turn_radius_m, THESIS.tolerance_m


def _world(*obstacles) -> KnownWorld:  # type: ignore[no-untyped-def]
    return KnownWorld(tuple(obstacles), cell_m=2.0 * RC)


@pytest.mark.parametrize(
    ("clear_m", "arrival_m", "proven"),
    [
        (-10.0, 100.0, True),  # inside
        (0.3 * EPS, 0.0, True),  # within eps - U tau / 2 of the disc, no arrival disc to spare
        (0.3 * EPS, 0.2 * EPS, True),  # the disc's farthest point still nearer than the vehicle is ever let come
        (0.3 * EPS, 2.0 * EPS, False),  # a disc that reaches out of the margin: a flight may end on its rim
        (2.0 * EPS, 0.0, False),  # beyond eps: a maneuver centre can be viable there
    ],
)
def test_a_target_in_or_by_an_obstacle_is_proven_out_of_reach_only_when_it_is(
    clear_m: float, arrival_m: float, proven: bool
) -> None:
    disc = Circle((10 * RC, 0.0), RC)
    why = target_proof(_world(disc), THESIS, (11 * RC + clear_m, 0.0), arrival_m)
    assert (why is not None) is proven, why


def _cavity(mouth_m: float) -> Polygon:
    """A C whose slot (2 r_c long, `mouth_m` wide) leads into a cavity 4 r_c x 6 r_c (as in test_planner.py)."""
    h = 0.5 * mouth_m
    return Polygon(
        ((0, -4 * RC), (8 * RC, -4 * RC), (8 * RC, 4 * RC), (0, 4 * RC), (0, h), (2 * RC, h), (2 * RC, 3 * RC),
         (6 * RC, 3 * RC), (6 * RC, -3 * RC), (2 * RC, -3 * RC), (2 * RC, -h), (0, -h))
    )  # fmt: skip


@pytest.mark.parametrize(("mouth_rc", "proven"), [(1.0, True), (2.0, True), (2.3, False), (3.0, False)])
def test_a_cavity_is_cut_off_only_when_no_maneuver_circle_fits_its_mouth(mouth_rc: float, proven: bool) -> None:
    """The mouth must let a maneuver centre through: wider than 2 (r_c + eps) = 2.054 r_c (less 2 U tau)."""
    world = _world(_cavity(mouth_rc * RC))
    start = VehicleState(-6 * RC, 0.0, 0.0)
    why = cut_off_proof(free_space(world, THESIS), THESIS, start, (4 * RC, 0.0), 100.0)
    assert (why is not None) is proven, why
    assert target_proof(world, THESIS, (4 * RC, 0.0), 100.0) is None  # the cavity itself has room to turn


@pytest.mark.parametrize("name", [f for f in FAMILIES if f != "mapped_u"])
@pytest.mark.parametrize("seed", range(3))
def test_nothing_is_proven_out_of_reach_where_a_route_is_found(name: str, seed: int) -> None:
    _, sc = family(name, seed, "fast_uav")
    lim = sc.limits
    eff = arc(sc.start, 0.0, lim.delay_s, lim.speed_m_s)
    assert isinstance(Planner(sc.world(), lim).plan(eff, sc.target, sc.arrival_radius_m), Route)
    assert target_proof(sc.world(), lim, sc.target, sc.arrival_radius_m) is None
    assert cut_off_proof(free_space(sc.world(), lim), lim, eff, sc.target, sc.arrival_radius_m) is None


def _slot_doc(gap_share_of_eps: float) -> dict:
    """A cavity behind a slot 2 (r_c + eps) + gap wide, the target inside, the start lined up with the slot.

    The only viable centres in the slot lie on a strip `gap` wide: narrower than the planner's margin
    m = eps / 2 needs (P5's incompleteness), so it finds no route, and nothing proves there is none
    (the strip connects the cavity's free space to the start's). Point-and-go flies straight in, its
    left maneuver centre on the slot's middle line, the vehicle eps + gap / 2 from the slot's side.
    """
    mouth = 2.0 * (RC + EPS) + gap_share_of_eps * EPS
    points = [[float(x), float(y)] for x, y in _cavity(mouth).points]
    return {
        "name": "slot",
        "mission": "route",
        "vehicle": {"speed_m_s": 300.0, "max_turn_rate_rad_s": 0.3, "delay_s": 0.02, "step_s": 0.01},
        "start": [-6 * RC, -RC, 0.0],
        "target": [4 * RC, -RC],
        "arrival_radius_m": 100.0,
        "max_time_s": 100.0,
        "obstacles": [{"type": "polygon", "points": points}],
    }


def test_when_the_search_finds_nothing_point_and_go_flies_and_it_is_said(caplog: pytest.LogCaptureFixture) -> None:
    sc = parse_scenario(_slot_doc(0.4), "slot.yaml")
    lim = sc.limits
    r = Planner(sc.world(), lim).plan(arc(sc.start, 0.0, lim.delay_s, lim.speed_m_s), sc.target, 100.0)
    assert isinstance(r, NoRoute) and not r.proven  # the search found nothing; nothing proves there is nothing
    with caplog.at_level(logging.WARNING, logger="avoidd.route"):
        result = simulate(sc)
    assert "slot.yaml: target: the planner found no certified route" in caplog.text
    assert "flying point_and_go instead, the supervisor keeps it safe" in caplog.text
    s = result.summary()
    assert s["mission"] == "route" and s["point_and_go_fallbacks"] >= 1
    assert result.plans[0].outcome.value == "no_route"
    # it plans again every 10 s: once through the slot, from inside the cavity, the route is found
    assert [p.outcome.value for p in result.plans][-1] == "planned" and result.plans[-1].reason.value == "retry"
    assert result.reached and assert_no_collision(sc, result.trajectory) > 0.0
    slot = [y for x, y in zip(result.trajectory.x, result.trajectory.y, strict=True) if -RC < x < 2 * RC]
    assert max(abs(y + RC) for y in slot) < 1.0  # straight down the slot, eps + gap / 2 from its side


def test_a_proof_counts_only_in_the_real_world_not_in_a_knowledge_model() -> None:
    """A proof of no route closes the flight (loitering) only where the world planned on is the real one. A range
    sensor's knowledge holds shadows where there is no obstacle, so a route pilot given it must point instead:
    its controller's worlds are not exact."""
    from avoidd.mapping.lidar_knowledge import LidarKnowledge
    from avoidd.planner.pilot import RoutePilot
    from avoidd.vehicle import VehicleLimits

    lim = VehicleLimits(speed_m_s=10.0, max_turn_rate_rad_s=0.5, delay_s=0.1, step_s=0.05, tolerance_m=4.5)
    world = KnownWorld((Circle((100.0, 0.0), 10.0),))
    assert RoutePilot(lim, (300.0, 0.0), 10.0, world).controller.exact_world
    knowledge = object.__new__(LidarKnowledge)  # its class says its knowledge is pessimistic
    assert not RoutePilot(lim, (300.0, 0.0), 10.0, world, knowledge).controller.exact_world
    # a knowledge model of real obstacles (a world that changes, as a fence refresh does) proves what it proves
    assert RoutePilot(lim, (300.0, 0.0), 10.0, world, object()).controller.exact_world
