"""The route controller's automaton (avoidd/planner/replan.py): when it plans, what it flies, one table."""

from __future__ import annotations

import math

import pytest

from avoidd.geometry.obstacles import Circle
from avoidd.planner.follower import Loiter, RouteMission
from avoidd.planner.replan import TRANSITIONS, Outcome, Phase, Reason, ReplanRules, RouteController
from avoidd.vehicle import VehicleState
from avoidd.world import KnownWorld
from tests.common import THESIS

EMPTY = KnownWorld((), cell_m=2000.0)
START = VehicleState(0.0, 0.0, 0.0)
TARGET = (30_000.0, 0.0)


def _controller(**rules: float) -> RouteController:
    return RouteController(THESIS, TARGET, 100.0, rules=ReplanRules(**rules))


def test_the_table_has_one_row_per_phase_and_no_kept_route_without_a_route() -> None:
    assert set(TRANSITIONS) == set(Phase)
    # a search that found nothing points (point-and-go); only a proof that none exists loiters
    assert TRANSITIONS[Phase.FOLLOWING][Outcome.NO_ROUTE] is Phase.POINTING
    assert all(row[Outcome.CLOSED] is Phase.LOITERING for row in TRANSITIONS.values())
    assert all(row[Outcome.PLANNED] is Phase.FOLLOWING for row in TRANSITIONS.values())
    assert Outcome.KEPT not in TRANSITIONS[Phase.LOITERING] and Outcome.KEPT not in TRANSITIONS[Phase.POINTING]


def test_on_the_route_nothing_is_planned_and_the_hint_moves_forward() -> None:
    ctl = _controller()
    cs = ctl.start(EMPTY, START)
    assert cs.phase is Phase.FOLLOWING and isinstance(cs.mission, RouteMission)
    assert [(e.reason, e.outcome) for e in cs.log] == [(Reason.START, Outcome.PLANNED)]
    later = ctl.step(cs, VehicleState(5000.0, 0.0, 0.0), False, 20.0)
    assert later.log == cs.log and later.route is cs.route


def test_an_obstacle_landing_on_the_route_replans_round_it_at_once() -> None:
    ctl = _controller()
    cs = ctl.start(EMPTY, START)
    world = KnownWorld((Circle((15_000.0, 0.0), 800.0),), cell_m=2000.0)
    after = ctl.step(cs, VehicleState(1000.0, 0.0, 0.0), False, 3.4, world)
    assert after.log[-1].reason is Reason.WORLD and after.log[-1].outcome is Outcome.PLANNED
    assert after.route is not None and after.route.start_state().x_m == pytest.approx(1000.0)  # from where it is
    assert max(abs(y) for y in after.route.sample(100.0)[1]) > 800.0 + THESIS.tolerance_m  # round it
    assert after.planner.certify(after.route)


def test_off_the_route_it_replans_but_not_more_often_than_the_period() -> None:
    ctl = _controller(replan_period_s=1.0)
    cs = ctl.start(EMPTY, START)
    pushed = VehicleState(3000.0, 800.0, 0.6)  # 800 m off and heading away: pushed by an avoidance
    assert ctl.step(cs, pushed, True, 0.5).log == cs.log  # within the period: not yet
    after = ctl.step(cs, pushed, True, 1.5)
    assert after.log[-1].reason is Reason.PUSHED and after.log[-1].outcome is Outcome.PLANNED
    start = after.route.start_state()  # type: ignore[union-attr]
    assert (start.x_m, start.y_m, start.heading_rad) == pytest.approx(pushed)


def test_no_route_loiters_on_the_freer_side_and_a_changed_world_brings_the_route_back() -> None:
    ctl = _controller()
    walled = KnownWorld((Circle(TARGET, 500.0),), cell_m=2000.0)  # the target inside an obstacle
    cs = ctl.start(walled, START)
    assert cs.phase is Phase.LOITERING and cs.route is None
    assert cs.log[-1].message == "the target lies inside obstacles[0]"
    assert isinstance(cs.mission, Loiter)
    # an obstacle on the right: the loiter turns left
    right = KnownWorld((Circle(TARGET, 500.0), Circle((0.0, -2500.0), 400.0)), cell_m=2000.0)
    assert ctl.start(right, START).mission == Loiter(1, THESIS)
    cs = ctl.step(cs, VehicleState(0.0, 0.0, 0.3), False, 0.5)  # no change, before the retry period
    assert cs.phase is Phase.LOITERING and len(cs.log) == 1
    back = ctl.step(cs, VehicleState(0.0, 0.0, 0.3), False, 0.7, EMPTY)
    assert back.phase is Phase.FOLLOWING and back.log[-1].reason is Reason.RETRY


def test_the_loiter_keeps_its_circle() -> None:
    """A full turn: the maneuver centre it turns round does not move (a full turn keeps its own circle)."""
    m = Loiter(-1, THESIS)
    s = VehicleState(10.0, 20.0, 0.4)
    assert m.command(s) == -THESIS.max_turn_rate_rad_s
    c = m.aim(s)
    assert math.hypot(c[0] - s.x_m, c[1] - s.y_m) == pytest.approx(THESIS.turn_radius_m)
