"""Liveness over MAVLink (#11 item 2): worlds of the planner's liveness families flown headless and through the
daemon (``mission: route``) against the fitted ArduCopter and ArduPlane; the outcomes agree.

The families are `avoidd.offline.trapgen`'s (drawn for its 15 m/s, r_c = 30 m multicopter) scaled to the vehicle
flown: every length by r_c / 30 m, the vehicle the fitted copter (10 m/s, 0.25 rad/s, T_d = 0.4 s, tick 50 Hz)
or the fitted plane (22 m/s, 0.25 rad/s, T_d = 0.5 s, tick 25 Hz), epsilon `auto`. A draw the scenario checks
refuse once scaled (theorem 3's separation with the new epsilon) is replaced by the next seed, as `family`
does. Each world: headless arrives, and the MAVLink flight arrives within 1.25 x the headless time + 10 s,
no collision by the swept check of the emulator's trajectory, every setpoint within omega_max.
``AVOIDD_ALL_FAMILIES=1`` flies four seeds of each family and vehicle (the default: four worlds, one
close_target world that used to fail and one below the floor, lean). The passages are drawn for the flown
vehicle instead (`drawn`: their gap is in its own r_c and epsilon), one per vehicle by default, flown at
speedup 2 (at 8, slow plans counted eight times closed the passage in 3 of 24 flights, at 4 in 1 of 16:
docs/planner.md, P10).

"A world with a feasible route" (#11) is one whose arrival disc has at least the margin floor beyond eps
(`feasible`: `goalmargin.floor_proof` finds nothing; docs/planner.md, P3 "Below the floor"). Every such world
arrives. A drawn world below the floor (the plane's close_target seed 1, in the default run) is refused before
flight, headless and by the daemon, naming `target` (exit 2), and where the daemon learns its obstacle only in
flight (the autopilot's fence) it loiters saying so, and never collides.
"""

from __future__ import annotations

import copy
import logging
import math
import os
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
import yaml

from avoidd.cli import main
from avoidd.errors import ScenarioError
from avoidd.files.scenario import parse_scenario
from avoidd.offline.simulate import simulate
from avoidd.offline.trapgen import family
from avoidd.planner.goalmargin import floor_proof
from avoidd.planner.planner import Planner
from avoidd.planner.reach import target_proof
from avoidd.vehicle import VehicleLimits
from sim_bridge import DEFAULT_ORIGIN
from tests.common import ROOT
from tests.daemon.test_ground_station import CRITICAL, ground_station
from tests.faults import flight
from tests.swept import assert_no_collision

pytestmark = pytest.mark.asyncio
SHIPPED = yaml.safe_load((ROOT / "systemd" / "avoidd.arduplane.yaml").read_text())
VEHICLES = {
    "copter": {"speed_m_s": 10.0, "max_turn_rate_rad_s": 0.25, "delay_s": 0.4, "step_s": 0.02},
    "plane": {"speed_m_s": 22.0, "max_turn_rate_rad_s": 0.25, "delay_s": 0.5, "step_s": 0.04},
}
FAMILY_RC_M, FAMILY_SPEED_M_S = 30.0, 15.0  # trapgen's multicopter
ALL = bool(os.environ.get("AVOIDD_ALL_FAMILIES"))
NAMES = ("u_trap", "maze", "close_target")
# The default, lean: one world each, the copter's maze (110 s flown, 14 s of wall time) left to AVOIDD_ALL_FAMILIES.
CASES = [
    (name, vtype, seed)
    for vtype in ("copter", "plane")
    for name in NAMES
    for seed in (range(4) if ALL else range(1))
    if ALL or (name, vtype) not in (("maze", "copter"), ("u_trap", "plane"))
]


def scaled(name: str, seed: int, vtype: str) -> dict[str, Any]:
    """The family's world for `vtype`: the first draw from `seed` on that the scenario checks accept once scaled."""
    v = VEHICLES[vtype]
    k = v["speed_m_s"] / v["max_turn_rate_rad_s"] / FAMILY_RC_M
    for s in range(seed, seed + 50):
        doc = copy.deepcopy(family(name, s, "copter")[0])
        doc.pop("passage", None)
        doc["vehicle"] = {**v, "tolerance_m": "auto"}
        doc["start"] = [k * doc["start"][0], k * doc["start"][1], doc["start"][2]]
        doc["target"] = [k * c for c in doc["target"]]
        doc["arrival_radius_m"] = k * doc["arrival_radius_m"]
        doc["max_time_s"] = doc["max_time_s"] * k * FAMILY_SPEED_M_S / v["speed_m_s"]
        for o in doc["obstacles"]:
            if "points" in o:
                o["points"] = [[k * x, k * y] for x, y in o["points"]]
            if "center" in o:
                o["center"], o["radius"] = [k * c for c in o["center"]], k * o["radius"]
        try:
            parse_scenario(copy.deepcopy(doc), doc["name"])
        except ScenarioError:
            continue
        return doc
    raise AssertionError(f"no {name} world for the {vtype} near seed {seed}")


def _options(vtype: str) -> dict[str, Any]:
    if vtype == "copter":
        return {"emulator_kwargs": {"realism": "ardupilot"}}
    return {"vehicle_type": "plane", **{k: SHIPPED[k] for k in ("rates", "setpoint", "failsafe", "conformance")}}


def feasible(doc: dict[str, Any]) -> str | None:
    """None where the world has a feasible route (its arrival disc has at least the margin floor beyond eps), else
    why not (`goalmargin.floor_proof`, docs/planner.md, P3 "Below the floor"); the planner the daemon's."""
    sc = parse_scenario(copy.deepcopy(doc), doc["name"])
    return floor_proof(Planner(sc.world(), sc.limits), sc.target, sc.arrival_radius_m)


# One close_target world that used to fail, in the default run: the copter's seed 1 flies a route planned with the
# margin its goal allows (1.3 m of m = 2.7 m; before, no route and point-and-go), 30 s flown, about 5 s of wall time.
DEFAULT_EXTRA = [("close_target", "copter", 1)]
if not ALL:
    CASES += DEFAULT_EXTRA
# The plane's seed 1 is below the floor: the target 8.95 m from a disc of 91.6 m, a = 8.8 m, eps 17.16 m, so the
# disc's freest point has 0.59 m beyond eps, against the floor 1.72 m (and the daemon's own timing margin 0.62 m,
# docs/timing.md: its supervisor never lets the plane's predicted states into the disc at all). Before, point-and-go
# arrived on the ideal plant only (55 s headless) and not over MAVLink (79 s, 3 of 3 runs).
BELOW = [c for c in CASES if c[0] == "close_target" and feasible(scaled(c[0], c[2], c[1])) is not None]
if not ALL:
    BELOW.append(("close_target", "plane", 1))
CASES = [c for c in CASES if c not in BELOW]


# The passage family (a gap 2 (r_c + eps) + 1.5-3 eps wide) is drawn for the flown vehicle itself, not scaled: its
# gap is in the vehicle's own r_c and epsilon (auto, as the daemon computes it for its tick and delay), which scaling
# the multicopter's world by r_c does not keep (eps / r_c is 0.12 there, 0.135 for the copter, 0.195 for the plane).
# The default: one world per vehicle; AVOIDD_ALL_FAMILIES=1 four each.
SPEEDUP_PASSAGE = float(os.environ.get("AVOIDD_PASSAGE_SPEEDUP", "2"))  # (at 4 copter seed 0 missed once)
PASSAGES = [("passage", vtype, seed) for vtype in ("copter", "plane") for seed in (range(4) if ALL else range(1))]


def drawn(name: str, seed: int, vtype: str) -> dict[str, Any]:
    """The family's world drawn in `vtype`'s own r_c and epsilon (`trapgen.family` with its limits)."""
    v = VEHICLES[vtype]
    eps_m = VehicleLimits.default_tolerance_m(v["speed_m_s"], v["delay_s"], v["step_s"])  # what `auto` gives
    limits = VehicleLimits(v["speed_m_s"], v["max_turn_rate_rad_s"], v["delay_s"], v["step_s"], eps_m)
    doc = copy.deepcopy(family(name, seed, f"fitted_{vtype}", limits)[0])
    doc.pop("passage", None)
    doc["vehicle"] = {**v, "tolerance_m": "auto"}
    return doc


@pytest.mark.parametrize(("name", "vtype", "seed"), CASES + PASSAGES)
async def test_family_world_arrives_over_mavlink_as_headless(tmp_path: Path, name: str, vtype: str, seed: int) -> None:
    doc = drawn(name, seed, vtype) if name == "passage" else scaled(name, seed, vtype)
    path = tmp_path / "world.yaml"
    path.write_text(yaml.safe_dump(doc))
    headless = simulate(parse_scenario(copy.deepcopy(doc), str(path)))
    assert headless.reached and not headless.collided and headless.mission == "route"
    limit_s = 1.25 * headless.time_s + 10.0
    speedup = SPEEDUP_PASSAGE if name == "passage" else 8.0
    async with flight(path, speedup=speedup, mission="route", **_options(vtype)) as f:
        arrived = await f.until(f.reached, limit_s)
        t_s = f.emulator.now_s()
        plans = len(f.service.route.pilot.log)
    rows = f.emulator.trajectory
    clearance = assert_no_collision(f.scenario, SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows]))
    print(f"{name} {vtype} seed {seed}: headless {headless.time_s:.1f} s, MAVLink {t_s:.1f} s "
          f"({'arrived' if arrived else 'NOT arrived'}), clearance {clearance:.1f} m, {plans} plans")  # fmt: skip
    assert arrived, f"headless arrives in {headless.time_s:.1f} s; over MAVLink not within {limit_s:.1f} s"


@pytest.mark.parametrize(("name", "vtype", "seed"), BELOW)
async def test_a_family_world_below_the_margin_floor_is_refused_before_flight_and_loitered_in_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], caplog: pytest.LogCaptureFixture, name: str, vtype: str,
    seed: int,
) -> None:  # fmt: skip
    """docs/planner.md, P3 "Below the floor": no route the vehicle can be kept on reaches the disc, so mission: route
    refuses it before flight (headless and the daemon: one line naming `target`, exit 2), and where the obstacle is
    known only in flight (the autopilot's fence) the daemon loiters on the safe circle, says so (ERROR in the log,
    STATUSTEXT CRITICAL), and never collides (swept check)."""
    doc = scaled(name, seed, vtype)
    why = feasible(doc)
    assert why is not None and "below the margin floor" in why
    path = tmp_path / "world.yaml"
    path.write_text(yaml.safe_dump(doc))
    sc = parse_scenario(copy.deepcopy(doc), str(path))
    assert target_proof(sc.world(), sc.limits, sc.target, sc.arrival_radius_m) is None  # not a proof of no flight
    assert main(["simulate", str(path), "--out", str(tmp_path / "out"), "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{path}: target: no feasible route reaches it: the arrival disc" in err, err
    o = DEFAULT_ORIGIN
    conf = {"connection": "udpin:127.0.0.1:14550", "autopilot": {"flavour": "ardupilot", "type": vtype},
            "world": {"scenario": str(path)}, "vehicle": "from_scenario", "mission": "route",
            "origin": {"lat_deg": o.lat_deg, "lon_deg": o.lon_deg, "alt_m": o.alt_m}}  # fmt: skip
    (tmp_path / "avoidd.yaml").write_text(yaml.safe_dump(conf))
    assert main(["check-config", str(tmp_path / "avoidd.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "avoidd.yaml: target: no feasible route reaches it (mission: route)" in err, err
    assert "below the margin floor" in err
    bare = tmp_path / "bare.yaml"  # the daemon's scenario: the target and its disc; the obstacle is the fence's
    bare.write_text(yaml.safe_dump({**doc, "obstacles": []}))
    caplog.set_level(logging.INFO, logger="avoidd.route")
    with ground_station() as gcs:
        world = {"scenario": str(bare), "fence": True}
        async with flight(path, speedup=8.0, mission="route", world=world, ground_station=gcs.address,
                          **_options(vtype)) as f:  # fmt: skip
            assert await f.until(lambda: bool(gcs.said("target unreachable")), 20.0), gcs.texts
            route = f.service.route
            assert route is not None and route.phase == "loitering"
            assert await f.until(lambda: f.emulator.now_s() > 30.0, 40.0)
            assert route.phase == "loitering" and {e.outcome.value for e in route.pilot.log} == {"closed"}
        assert gcs.said("target unreachable: loitering") == [CRITICAL] and not gcs.said("route ")
    assert any(r.levelno == logging.ERROR and "no feasible route reaches the target (the arrival disc" in r.message
               and "below the margin floor" in r.message for r in caplog.records)  # fmt: skip
    rows = f.emulator.trajectory
    clearance = assert_no_collision(f.scenario, SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows]))
    far_m = max(math.hypot(r.x_m - doc["start"][0], r.y_m - doc["start"][1]) for r in rows)
    print(f"{name} {vtype} seed {seed}: {why}; loitered {f.emulator.now_s():.1f} s, clearance {clearance:.1f} m, "
          f"{len(route.pilot.log)} plans, at most {far_m:.0f} m from the start")  # fmt: skip
    assert far_m < 3.0 * sc.limits.turn_radius_m, "it loiters near where it learnt the fence"


async def test_a_u_trap_discovered_late_is_escaped_over_mavlink(tmp_path: Path) -> None:
    """examples/route_u_trap.yaml shadow-mapped with a 100 m (2.5 r_c) sensing range: the daemon plans in the
    optimistic world built from what was seen (docs/planner.md, P7), discovers the U late, and arrives."""
    doc = yaml.safe_load((ROOT / "examples" / "route_u_trap.yaml").read_text())
    doc["sensing"] = {"range_m": 100.0}
    path = tmp_path / "mapped.yaml"
    path.write_text(yaml.safe_dump(doc))
    headless = simulate(parse_scenario(copy.deepcopy(doc), str(path)))
    assert headless.reached and not headless.collided
    limit_s = 2.5 * headless.time_s  # measured 61-82 s (the optimistic world changes as the U is seen)
    async with flight(path, speedup=8.0, mission="route", **_options("copter")) as f:
        assert getattr(f.service.sensing, "mapping", None) is not None  # the object-level shadow mapping
        arrived = await f.until(f.reached, limit_s)
        t_s = f.emulator.now_s()
        route = f.service.route
        assert route is not None and not route.pilot.controller.exact_world  # a mapped world proves nothing
        plans = len(route.pilot.log)
    rows = f.emulator.trajectory
    clearance = assert_no_collision(f.scenario, SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows]))
    print(f"mapped U copter: headless {headless.time_s:.1f} s, MAVLink {t_s:.1f} s, clearance {clearance:.1f} m, "
          f"{plans} plans")  # fmt: skip
    assert arrived, f"headless arrives in {headless.time_s:.1f} s; over MAVLink not within {limit_s:.1f} s"
