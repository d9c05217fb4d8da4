"""What a planner remembers never changes an answer (avoidd/planner/certmemo.py, P5).

A plan from a warm planner (one that planned before, or the planner of a changed world carried
from it) must find exactly the route a cold planner of the same world finds.
"""

from __future__ import annotations

import math

import pytest

from avoidd.geometry.obstacles import Circle
from avoidd.offline.trapgen import family
from avoidd.planner import Planner, Route
from avoidd.planner.certmemo import ArcFact, CertMemo, LineFact
from avoidd.vehicle import VehicleState, arc
from avoidd.world import KnownWorld


def _same(a: object, b: object) -> None:
    assert isinstance(a, Route) and isinstance(b, Route)
    assert a.length_m == pytest.approx(b.length_m, rel=1e-9) and len(a.pieces) == len(b.pieces)


@pytest.mark.parametrize("name", ["u_trap", "maze", "passage"])
@pytest.mark.parametrize("seed", range(3))
def test_a_warm_planner_plans_what_a_cold_one_plans(name: str, seed: int) -> None:
    _, sc = family(name, seed, "fast_uav")
    lim, rc = sc.limits, sc.limits.turn_radius_m
    world = sc.world()
    warm = Planner(world, lim)
    eff = arc(sc.start, 0.0, lim.delay_s, lim.speed_m_s)
    first = warm.plan(eff, sc.target, sc.arrival_radius_m)
    assert isinstance(first, Route)
    # from 30 % along the route: again in the same world, then with an obstacle landing 3 r_c ahead
    w = first.locate(*first.point_at(0.3 * first.length_m), 0)
    here = VehicleState(w.x_m, w.y_m, w.heading_rad)
    _same(
        warm.plan(here, sc.target, sc.arrival_radius_m), Planner(world, lim).plan(here, sc.target, sc.arrival_radius_m)
    )
    ax, ay = first.point_at(0.3 * first.length_m + 3.0 * rc)
    changed = KnownWorld((*world.obstacles, Circle((ax, ay), 0.3 * rc)), cell_m=world.cell_m)
    got = warm.with_world(changed).plan(here, sc.target, sc.arrival_radius_m)
    _same(got, Planner(changed, lim).plan(here, sc.target, sc.arrival_radius_m))


def test_carried_keeps_only_what_the_change_cannot_alter() -> None:
    a, b = (0.0, 0.0, 1.0, 1), (10.0, 0.0, 1.0, 1)
    far, near = (a, b), (b, a)
    memo = CertMemo(
        lines={
            far: LineFact(True, (), (0.0, 0.0, 10.0, 0.0)),
            near: LineFact(True, (), (100.0, 0.0, 110.0, 0.0)),
            (a, a): LineFact(False, (3,), (0.0, 0.0, 1.0, 1.0)),  # blocked by obstacle 3, which stays (now 1)
            (b, b): LineFact(False, (4,), (0.0, 0.0, 1.0, 1.0)),  # blocked by obstacle 4, which goes
        },
        arcs={far: ArcFact(1.0, 2.0, (4,), (99.0, -1.0, 101.0, 1.0))},
    )
    out = memo.carried(5.0, added=[(104.0, 0.0, 105.0, 1.0)], removed={4}, renamed={3: 1})
    assert set(out.lines) == {far, (a, a)}  # the certified line near the new obstacle and the failure of 4 went
    assert out.lines[(a, a)].blockers == (1,)
    # the arc: near the new obstacle (what was certified may fail) and blocked by 4 (what failed may pass)
    fact = out.arcs[far]
    assert fact.ok_rad == 0.0 and math.isinf(fact.fails_rad)
