"""The daemon's ``mission: route`` without sockets (avoidd.daemon.route_mission, avoidd.daemon.config.route).

The controller's own supervisor decides each tick; `DaemonRoute.after_tick` is driven as the service drives
it. What is checked: a target proven unreachable is a one-line configuration error naming ``target``; a plan
runs in a worker thread and the tick that starts it keeps flying the mission it had (point-and-go before the
first route); the next tick after the plan finished flies its outcome: the route, point-and-go where the
search finds none (said: WARNING), the loiter where none exists (said: CRITICAL).
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
import yaml

from avoidd.daemon.announce import CRITICAL, INFO, WARNING
from avoidd.daemon.config import parse_config
from avoidd.daemon.control import Controller
from avoidd.daemon.engage import Phase
from avoidd.daemon.route_mission import DaemonRoute, route_for
from avoidd.daemon.tick_values import TickReport
from avoidd.errors import InputError
from avoidd.geometry.obstacles import Circle
from avoidd.offline.trapgen import family
from avoidd.planner import PlannerParams
from avoidd.planner.follower import Loiter, RouteMission
from avoidd.planner.route import Arc
from avoidd.supervisor.mission import PointAndGo
from avoidd.vehicle import VehicleLimits, VehicleState
from avoidd.world import KnownWorld
from tests.common import ROOT

U_TRAP = ROOT / "examples" / "route_u_trap.yaml"
# A target in a slot 30 m wide (r_c = 40 m): no maneuver centre near it is viable (reach.py, case 1).
SLOT = [[200, -100], [485, -100], [485, 100], [200, 100], [200, 15], [400, 15], [400, -15], [200, -15]]
# A target in a cavity whose mouth (20 m) no maneuver circle fits through (reach.py, case 2: needs the start).
CAVITY = [[300, 10], [300, 200], [700, 200], [700, -200], [300, -200], [300, -10], [330, -10], [330, -170],
          [670, -170], [670, 170], [330, 170], [330, 10]]  # fmt: skip


def world(tmp_path: Path, points: list[list[int]], target: list[int]) -> Path:
    doc = yaml.safe_load(U_TRAP.read_text())
    doc.update(target=target, obstacles=[{"type": "polygon", "points": points}])
    p = tmp_path / "world.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def config(scenario: Path, **over: Any) -> Any:
    doc = {"connection": "udpin:127.0.0.1:0", "world": {"scenario": str(scenario)}, "vehicle": "from_scenario"}
    return parse_config({"mission": "route", **doc, **over}, "avoidd.yaml")


def fly_ticks(c: Controller, route: DaemonRoute, n: int, wait: bool = True, k0: int = 0) -> list[Any]:
    """Ticks k0 .. k0 + n - 1 with the vehicle at the scenario's start; `wait`: each plan finishes before the next
    tick (what the daemon's tick does not do)."""
    says: list[Any] = []
    state = VehicleState(0.0, 0.0, 0.0)
    tau = c.limits.step_s
    for k in range(k0, k0 + n):
        t = k * tau
        c.memory, d = c.supervisor.step(c.memory, state, t)
        says += route.after_tick(t, c, TickReport(Phase.COMMANDING, d, state, 0.0))
        if wait and route.running is not None:
            route.running.thread.join()
    return says


def test_mission_route_is_a_mission_and_needs_a_target() -> None:
    doc = {"connection": "udpin:127.0.0.1:0", "vehicle": {"speed_m_s": 10, "max_turn_rate_rad_s": 0.25}}
    with pytest.raises(InputError, match=r"avoidd.yaml: target: is required for mission: route"):
        parse_config({**doc, "mission": "route"}, "avoidd.yaml")
    with pytest.raises(InputError, match=r"mission: must be one of .*route"):
        parse_config({**doc, "mission": "waypoints", "target": [1, 2]}, "avoidd.yaml")
    cfg = parse_config({**doc, "mission": "route", "target": [500, 0]}, "avoidd.yaml")
    assert cfg.mission == "route" and cfg.arming.rule_for(cfg.mission) == "command"


def test_a_target_proven_unreachable_is_a_config_error_naming_target(tmp_path: Path) -> None:
    sc = world(tmp_path, SLOT, [600, 300])
    with pytest.raises(InputError) as e:
        config(sc, target=[300, 0])
    assert str(e.value).startswith("avoidd.yaml: target: no feasible route reaches it (mission: route): ")
    assert "\n" not in str(e.value)
    assert config(sc, target=[300, 0], mission="point_and_go").target == (300.0, 0.0)  # point_and_go flies it
    assert config(sc).target == (600.0, 300.0)


def test_the_plan_runs_off_the_tick_and_the_route_is_flown_from_the_next_tick(
    caplog: pytest.LogCaptureFixture,
) -> None:
    caplog.set_level(logging.INFO, logger="avoidd.route")
    cfg = config(U_TRAP)
    c = Controller(cfg, cfg.scenario.world(), cfg.limits())
    route = route_for(c)
    assert (
        route is not None and route_for(Controller(config(U_TRAP, mission="point_and_go"), c.world, c.limits)) is None
    )
    says = fly_ticks(c, route, 1, wait=False)
    assert route.running is not None, "the first plan runs in its thread"
    assert isinstance(c.supervisor.mission, PointAndGo) and says == [], "meanwhile the tick flies point-and-go"
    route.running.thread.join()
    says = fly_ticks(c, route, 1)
    assert isinstance(c.supervisor.mission, RouteMission) and route.phase == "following"
    # 465 m: eps auto at the daemon's 50 Hz tick, 5.4 m (docs/timing.md), arcs of 1.111 r_c (headroom, planner.md P6)
    assert [(s.severity, s.text) for s in says] == [(INFO, "route 465 m (start)")]
    assert "route start at t=0.0 s: route of 465 m" in caplog.text
    assert len(route.plan_wall_s) == 1 and route.plan_wall_s[0] > 0.0


def test_the_routes_leave_the_follower_headroom_of_the_turn_limit(caplog: pytest.LogCaptureFixture) -> None:
    """docs/planner.md, P6 "Headroom": the daemon's routes turn on circles of omega_max / (0.9 min(omega_max,
    omega_vehicle)) r_c, following the vehicle's own limit once its autopilot gives it."""
    caplog.set_level(logging.INFO, logger="avoidd.route")
    cfg = config(U_TRAP)
    c = Controller(cfg, cfg.scenario.world(), cfg.limits())
    lim = c.supervisor.limits
    known: list[tuple[float, str]] = []
    route = route_for(c, None, lambda: known[0] if known else None)
    assert route is not None and route.params.turn_radius_factor == pytest.approx(1.0 / 0.9)
    fly_ticks(c, route, 2)  # the first plan, adopted at the second tick
    pieces = route.pilot.routes[-1].pieces
    # (the first move may start on the supervisor's own maneuver circle, of r_c: P3 "Start")
    radii = {round(p.radius_m / lim.turn_radius_m, 6) for p in pieces[1:] if isinstance(p, Arc)}
    assert radii == {round(1.0 / 0.9, 6)}, radii
    known.append((0.8 * lim.max_turn_rate_rad_s, "omega_max <= WPNAV_ACCEL = 200 at U = 10 m/s"))
    fly_ticks(c, route, 1, k0=2)
    assert route.params.turn_radius_factor == pytest.approx(1.0 / (0.9 * 0.8))
    assert "routes turn on circles of 1.389 r_c" in caplog.text and "WPNAV_ACCEL = 200" in caplog.text


def test_where_the_search_finds_no_route_it_flies_point_and_go_and_says_so(caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.INFO, logger="avoidd.route")
    cfg = config(U_TRAP)
    c = Controller(cfg, cfg.scenario.world(), cfg.limits())
    route = DaemonRoute(c, params=PlannerParams(max_expansions=1))  # a search cut short: it finds none
    says = fly_ticks(c, route, 3)
    assert route.phase == "pointing" and isinstance(c.supervisor.mission, PointAndGo)
    assert [(s.severity, s.key, s.text) for s in says] == [(WARNING, "route", "no route found: point_and_go")]
    warned = [r for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warned) == 1 and "flying point_and_go instead, the supervisor keeps it safe" in warned[0].message


def test_where_no_route_exists_in_flight_it_loiters_and_says_so(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    caplog.set_level(logging.INFO, logger="avoidd.route")
    cfg = config(world(tmp_path, CAVITY, [500, 0]))  # the target itself is clear: no error before flight
    c = Controller(cfg, cfg.scenario.world(), cfg.limits())
    route = route_for(c)
    assert route is not None
    says = fly_ticks(c, route, 3)
    assert route.phase == "loitering" and isinstance(c.supervisor.mission, Loiter)
    assert [(s.severity, s.text) for s in says] == [(CRITICAL, "target unreachable: loitering")]
    assert any(
        r.levelno == logging.ERROR and "no feasible route reaches the target" in r.message for r in caplog.records
    )


def test_a_configuration_that_does_not_choose_flies_the_scenarios_mission_or_route() -> None:
    doc = {"connection": "udpin:127.0.0.1:0", "vehicle": "from_scenario"}
    thesis = ROOT / "examples" / "fig7_01_wall.yaml"  # says mission: point_and_go
    assert parse_config({**doc, "world": {"scenario": str(thesis)}}, "a.yaml").mission == "point_and_go"
    assert parse_config({**doc, "world": {"scenario": str(U_TRAP)}}, "a.yaml").mission == "route"
    own = {"connection": "udpin:127.0.0.1:0", "vehicle": {"speed_m_s": 10, "max_turn_rate_rad_s": 0.25}}
    assert parse_config({**own, "target": [500, 0]}, "a.yaml").mission == "route"
    chosen = {**doc, "world": {"scenario": str(thesis)}, "mission": "route"}
    assert parse_config(chosen, "a.yaml").mission == "route"


def test_a_world_swapped_in_flight_is_planned_round() -> None:
    """The fence refreshed (or the knowledge published) with the U on the straight route: replanned round it."""
    cfg = config(U_TRAP)
    c = Controller(cfg, KnownWorld(()), cfg.limits())  # nothing known yet: the straight line
    route = route_for(c)
    assert route is not None
    fly_ticks(c, route, 2)
    assert route.pilot.log[-1].route_length_m < 425.0
    c.set_world(cfg.scenario.world())  # what Service._swap_world and the mapping's slot do, between ticks
    says = fly_ticks(c, route, 40, k0=2)  # the world's replan waits for world_period_s (0.5 s) after the last
    last = route.pilot.log[-1]
    assert last.reason.value == "world" and last.outcome.value == "planned" and last.route_length_m > 450.0
    assert isinstance(c.supervisor.mission, RouteMission) and c.supervisor.mission.route is route.pilot.state.route
    assert [s.text for s in says] == [f"route {last.route_length_m:.0f} m (world)"]


def test_a_proof_made_with_epsilon_widened_points_instead_of_loitering(tmp_path: Path) -> None:
    """The conformance watch widened epsilon: a proof of no route holds only until it returns, so no loiter."""
    cfg = config(world(tmp_path, CAVITY, [500, 0]))
    c = Controller(cfg, cfg.scenario.world(), cfg.limits())
    route = route_for(c)  # (the service makes it before the first tick: its epsilon is the configured one)
    assert route is not None
    c._rebuild(replace(c.limits, tolerance_m=3.0 * c.limits.tolerance_m))  # as _apply_conformance widens it
    says = fly_ticks(c, route, 3)
    assert route.phase == "pointing" and isinstance(c.supervisor.mission, PointAndGo)
    assert [(s.severity, s.text) for s in says] == [(WARNING, "no route found: point_and_go")]
    assert "with epsilon widened to" in route.pilot.log[-1].message


def test_a_target_below_the_margin_floor_loiters_even_while_epsilon_is_widened(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """docs/planner.md, P3 "Below the floor": the arrival disc (a = 2 m) has 0.3 m beyond the configured eps, below
    the floor eps / 10 = 0.54 m. A wider epsilon only narrows that room, so the proof holds with the configured
    epsilon too and is the truth: the daemon loiters (a proof that holds only with the wider epsilon points, above).
    The obstacle comes from the autopilot's fence, which the check before flight cannot see."""
    caplog.set_level(logging.INFO, logger="avoidd.route")
    doc = yaml.safe_load(U_TRAP.read_text())
    doc.update(obstacles=[], arrival_radius_m=2.0)
    bare = tmp_path / "bare.yaml"
    bare.write_text(yaml.safe_dump(doc))
    cfg = config(bare, world={"scenario": str(bare), "fence": True})
    eps = cfg.limits().tolerance_m
    tx, ty = cfg.target
    fence = KnownWorld((Circle((tx, ty + 100.0 + eps + 0.3 - 2.0), 100.0),))  # the target eps - 1.7 m from it
    for widen in (1.0, 3.0):
        c = Controller(cfg, fence, cfg.limits())
        route = route_for(c)
        assert route is not None
        c._rebuild(replace(c.limits, tolerance_m=widen * eps))  # as _apply_conformance widens it
        says = fly_ticks(c, route, 3)
        assert route.phase == "loitering" and isinstance(c.supervisor.mission, Loiter)
        assert [(s.severity, s.text) for s in says] == [(CRITICAL, "target unreachable: loitering")]
        last = route.pilot.log[-1].message
        assert f"0.30 m beyond eps = {eps:.2f} m, below the margin floor 0.54 m" in last and "widened" not in last
    assert "no feasible route reaches the target (the arrival disc (a = 2.0 m" in caplog.text


def test_a_passage_closed_by_a_widened_epsilon_is_planned_round_and_said(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """A passage 2 (r_c + eps) + 1.5-3 eps wide (trapgen, the fitted copter's own eps 5.4 m) is flown through; with
    epsilon widened to 3 eps by the conformance watch it is narrower than 2 (r_c + eps'): the route goes round the
    blocks, and the log and the ground station say with which epsilon (docs/planner.md, P10)."""
    caplog.set_level(logging.INFO, logger="avoidd.route")
    limits = VehicleLimits(10.0, 0.25, 0.4, 0.02, VehicleLimits.default_tolerance_m(10.0, 0.4, 0.02))
    doc, sc = family("passage", 0, "fitted_copter", limits)
    gap = doc.pop("passage")
    assert 2.0 * (limits.turn_radius_m + limits.tolerance_m) < gap["width"] < 2.0 * (limits.turn_radius_m + 3.0 * 5.4)
    p = tmp_path / "passage.yaml"
    p.write_text(yaml.safe_dump({**doc, "start": [0.0, 0.0, 0.0]}))  # (fly_ticks holds the vehicle there)
    cfg = config(p)
    lengths, said = [], []
    for widen in (1.0, 3.0):
        c = Controller(cfg, cfg.scenario.world(), cfg.limits())
        route = route_for(c)
        assert route is not None
        c._rebuild(replace(c.limits, tolerance_m=widen * c.limits.tolerance_m))  # as _apply_conformance widens it
        said += [(s.severity, s.text) for s in fly_ticks(c, route, 3)]
        lengths.append(route.pilot.log[-1].route_length_m)
    straight = math.hypot(*sc.target)
    assert lengths[0] < 1.05 * straight < 1.4 * straight < lengths[1]  # through the passage; round the blocks
    assert said == [(INFO, f"route {lengths[0]:.0f} m (start)"), (INFO, f"route {lengths[1]:.0f} m (start, eps 16 m)")]
    assert "planned with epsilon widened to 16.2 m; configured 5.4 m" in caplog.text
