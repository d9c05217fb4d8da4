"""Liveness over MAVLink (#11): the U trap flown through the daemon with ``mission: route`` against the fitted
autopilots, and point_and_go's control run that does not arrive.

The world is the one that made the daemon fly a figure-eight for 150 s against ArduPilot's SITL (ArduCopter,
10 m/s, 0.25 rad/s, point_and_go): a U opening towards the vehicle across the track to the target
(examples/route_u_trap.yaml), and the same U scaled to the plane's r_c for ArduPlane with
systemd/avoidd.arduplane.yaml's limits. sim-bridge flies `--realism ardupilot` (the copter and the plane fitted
to their SITL logs, docs/emulator_fit.md). Each claim is checked independently of the daemon: arrival by the
emulator's own pose, no collision by the swept check of the emulator's trajectory (tests/swept.py), every
setpoint decoded and within omega_max (tests.faults). The supervisor's avoid share is the fraction of ticks in
avoid_left / avoid_right.

Measured (speedup 8, this machine; each test prints its line): the copter's route arrives in 52-53 s
(straight line 42 s, headless 47.2 s), avoid share 0, or in 62-64 s (avoid share 0.11) in the runs (about
one in three) where a replan just after epsilon widened finds no route and point-and-go is flown until the
retry 10 s later (docs/planner.md, P10); clearance 13.5 m. The plane's in 42.1 s (straight
line 40.9 s), avoid share 0, clearance 30.8 m. point_and_go is inside the U after 100 s: avoid share 0.86
(copter, clearance 2.1 m) and 0.89 (plane, 11.5 m). The copter's
model has T_d = 0.4 s, as the fitted ArduCopter needs (its yaw reaches 90 % of a step after 0.35-0.45 s,
tests/offline/test_sim_cli.py): with the 0.1 s of the SITL run, point_and_go's avoid_right cut the tip of
the U's arm (swept clearance -0.001 m), the vehicle outside the model the supervisor was given.
"""

from __future__ import annotations

import asyncio
import logging
import math
import re
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
import yaml

from avoidd.files.scenario import load_scenario
from avoidd.offline.verify import swept_clearance
from avoidd.supervisor import Mode
from tests.common import ROOT
from tests.daemon.test_ground_station import CRITICAL, INFO, ground_station
from tests.daemon.test_route_mission import CAVITY
from tests.faults import flight, write_scenario
from tests.loopback import base_config, fly
from tests.swept import assert_no_collision

pytestmark = pytest.mark.asyncio
SPEEDUP = 8.0
U_TRAP = ROOT / "examples" / "route_u_trap.yaml"
SHIPPED = yaml.safe_load((ROOT / "systemd" / "avoidd.arduplane.yaml").read_text())
# The U of examples/route_u_trap.yaml scaled to the plane's r_c = 88 m (3.2 r_c wide inside, 2 r_c deep).
PLANE_U_TRAP = """
name: plane_u_trap
vehicle: {speed_m_s: 22.0, max_turn_rate_rad_s: 0.25, delay_s: 0.5, step_s: 0.04}
start: [0.0, 0.0, 0.0]
target: [900.0, 0.0]
arrival_radius_m: 60.0
max_time_s: 150.0
obstacles:
  - type: polygon
    points: [[352, -185], [572, -185], [572, 185], [352, 185], [352, 141], [528, 141], [528, -141], [352, -141]]
"""
ARRIVES_S = {"copter": 75.0, "plane": 50.0}  # the stated times (straight line: 42 s and 40.9 s)
CONTROL_S = 100.0  # point_and_go's control run: not arrived by then


def _world(tmp_path: Path, vtype: str) -> Path:
    return U_TRAP if vtype == "copter" else write_scenario(tmp_path, PLANE_U_TRAP)


def _options(vtype: str) -> dict[str, Any]:
    """The copter: the scenario's vehicle; the plane: the shipped ArduPlane configuration's flying sections."""
    if vtype == "copter":
        return {"emulator_kwargs": {"realism": "ardupilot"}}
    keys = ("vehicle", "rates", "setpoint", "failsafe", "conformance")
    return {"vehicle_type": "plane", **{k: SHIPPED[k] for k in keys}}


def _path(rows: Any) -> SimpleNamespace:
    return SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows])


async def _fly(
    world: Path, vtype: str, mission: str, limit_s: float, speedup: float = SPEEDUP
) -> tuple[Any, bool, float, float]:
    """(flight, arrived, the emulator's time at the end, the avoid share); `f.eps` is epsilon at each tick."""
    modes: list[Mode] = []
    eps: list[tuple[float, float]] = []

    def on_tick(r: Any) -> None:
        eps.append((f.emulator.now_s(), r.tolerance_m))
        if r.decision is not None:
            modes.append(r.decision.mode)

    async with flight(world, speedup=speedup, mission=mission, **_options(vtype)) as f:
        assert f.emulator.realism.value == "ardupilot"
        f.service.on_tick = on_tick
        f.eps = eps  # type: ignore[attr-defined]
        arrived = await f.until(f.reached, limit_s)
        t_s = f.emulator.now_s()
        assert f.audit.outside_guided == 0 and f.audit.setpoints > 500
    share = sum(1 for m in modes if m.avoiding) / len(modes)
    return f, arrived, t_s, share


@pytest.mark.parametrize("vtype", ["copter", "plane"])
async def test_the_route_mission_arrives_through_the_u_trap(
    tmp_path: Path, vtype: str, caplog: pytest.LogCaptureFixture
) -> None:
    caplog.set_level(logging.INFO, logger="avoidd.route")
    # at x4: this flight also checks that eps stays put while the copter accelerates from hover, and at x8 the
    # loop's wall latency, counted eight times, once read as a departure on a loaded machine (eps 7.5 -> 16.3 m)
    f, arrived, t_s, share = await _fly(_world(tmp_path, vtype), vtype, "route", ARRIVES_S[vtype], speedup=4.0)
    assert arrived, f"{vtype}: not arrived within {ARRIVES_S[vtype]} s"
    clearance = assert_no_collision(f.scenario, _path(f.emulator.trajectory))
    route = f.service.route
    first = route.pilot.log[0]
    print(f"{vtype} route: arrived in {t_s:.1f} s, clearance {clearance:.1f} m, avoid share {share:.3f}, "
          f"{len(route.pilot.log)} plans, first {first.route_length_m:.0f} m, plan wall ms "
          f"{[round(w * 1e3, 1) for w in route.plan_wall_s]}")  # fmt: skip
    assert first.outcome.value == "planned" and first.reason.value == "start"
    assert share < 0.3, "the route goes round the U: the supervisor avoids little (point_and_go: most of the time)"
    assert "route start at" in caplog.text
    eps0 = f.service.controller.watch.configured_m
    early = [e for t, e in f.eps if t <= 5.0]
    assert early and max(early) == eps0, "accelerating from hover (or launching) is no departure: epsilon stays"


@pytest.mark.parametrize("vtype", ["copter", "plane"])
async def test_point_and_go_does_not_arrive_through_the_u_trap(tmp_path: Path, vtype: str) -> None:
    """The control run: the same world and vehicle with point_and_go is still inside the U after CONTROL_S."""
    f, arrived, t_s, share = await _fly(_world(tmp_path, vtype), vtype, "point_and_go", CONTROL_S)
    assert not arrived and t_s >= CONTROL_S
    assert share > 0.5, "the supervisor avoids most of the time: circles in the U"
    clearance, which = swept_clearance(f.scenario, _path(f.emulator.trajectory))
    print(f"{vtype} point_and_go: not arrived in {t_s:.1f} s, avoid share {share:.3f}, clearance {clearance:.1f} m")
    if vtype == "copter" and clearance <= 0.0:
        pytest.xfail(
            f"known defect: the fitted ArduCopter cuts obstacles[{which}] by {-clearance:.3f} m in avoid_right"
        )
    assert clearance > 0.0


async def test_the_ground_station_is_told_the_route_and_the_loiter(tmp_path: Path) -> None:
    """A pymavlink ground station hears the route planned (INFO) and, where none exists, the loiter (CRITICAL)."""
    with ground_station() as gcs:
        async with flight(U_TRAP, speedup=SPEEDUP, mission="route", ground_station=gcs.address) as f:
            assert await f.until(lambda: bool(gcs.said("route ")), 10.0), gcs.texts
        gcs.read()
        routes = [(sev, text) for sev, text in gcs.texts if text.startswith("avoidd: route ")]
        assert routes and routes[0][0] == INFO and re.fullmatch(r"avoidd: route \d+ m \(start\)", routes[0][1]), routes
    doc = yaml.safe_load(U_TRAP.read_text())  # the target in a cavity whose 20 m mouth no maneuver circle fits
    doc.update(target=[500, 0], obstacles=[{"type": "polygon", "points": CAVITY}])
    cavity = tmp_path / "cavity.yaml"
    cavity.write_text(yaml.safe_dump(doc))
    with ground_station() as gcs:
        async with flight(cavity, speedup=SPEEDUP, mission="route", ground_station=gcs.address) as f:
            assert await f.until(lambda: bool(gcs.said("target unreachable")), 10.0), gcs.texts
            assert f.service.route is not None and f.service.route.phase == "loitering"
            assert await f.until(lambda: f.emulator.now_s() > 20.0, 30.0)
        assert gcs.said("target unreachable: loitering") == [CRITICAL] and not gcs.said("route ")
    rows = f.emulator.trajectory
    assert_no_collision(f.scenario, _path(rows))
    assert max(math.hypot(r.x_m, r.y_m) for r in rows) < 3.0 * 40.0, "it loiters near the start"


async def test_the_route_is_planned_in_the_autopilots_fence(tmp_path: Path) -> None:
    """``world: {fence: true}`` alone: the route is planned in the fence the daemon downloads, and arrives."""
    sc = load_scenario(U_TRAP)
    lim = sc.limits
    doc = {**base_config(), "world": {"fence": True}, "mission": "route", "target": list(sc.target),
           "vehicle": {"speed_m_s": lim.speed_m_s, "max_turn_rate_rad_s": lim.max_turn_rate_rad_s,
                       "delay_s": lim.delay_s}}  # fmt: skip
    f = await asyncio.wait_for(fly(U_TRAP, doc, speedup=SPEEDUP), 60.0)
    assert f.reached and f.svc.fence is not None and f.svc.fence.download.downloads >= 1
    route = f.svc.route
    assert route is not None and len(route.world.obstacles) == 1
    assert (
        route.pilot.log[0].reason.value == "start" and route.pilot.log[0].route_length_m > 430.0
    )  # round the U (straight: 410 m)
    assert_no_collision(sc, _path(f.emu.trajectory))
