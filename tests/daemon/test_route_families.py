"""Liveness over MAVLink (#11 item 2): worlds of the planner's liveness families flown headless and through the
daemon (``mission: route``) against the fitted ArduCopter and ArduPlane; the outcomes agree.

The families are `avoidd.offline.trapgen`'s (drawn for its 15 m/s, r_c = 30 m multicopter) scaled to the vehicle
flown: every length by r_c / 30 m, the vehicle the fitted copter (10 m/s, 0.25 rad/s, T_d = 0.4 s, tick 50 Hz)
or the fitted plane (22 m/s, 0.25 rad/s, T_d = 0.5 s, tick 25 Hz), epsilon `auto`. A draw the scenario checks
refuse once scaled (theorem 3's separation with the new epsilon) is replaced by the next seed, as `family`
does. Each world: headless arrives, and the MAVLink flight arrives within 1.25 x the headless time + 10 s,
no collision by the swept check of the emulator's trajectory, every setpoint within omega_max.
``AVOIDD_ALL_FAMILIES=1`` flies four seeds of each family and vehicle (the default: four worlds and one
close_target world that used to fail, lean); one close_target world is known not to arrive over MAVLink
(`KNOWN`, xfail with the reason). The passages are drawn for the flown vehicle instead (`drawn`: their gap is
in its own r_c and epsilon), one per vehicle by default, flown at speedup 2 (at 8, slow plans counted eight
times closed the passage in 3 of 24 flights, at 4 in 1 of 16: docs/planner.md, P10).
"""

from __future__ import annotations

import copy
import os
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest
import yaml

from avoidd.errors import ScenarioError
from avoidd.files.scenario import parse_scenario
from avoidd.offline.simulate import simulate
from avoidd.offline.trapgen import family
from avoidd.vehicle import VehicleLimits
from tests.common import ROOT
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


# Known not to arrive over MAVLink (AVOIDD_ALL_FAMILIES=1 only; measured, docs/planner.md P3 and P10). The plane's
# seed 1: the target 8.9 m from a disc of 91.6 m, a = 8.8 m, eps 17.16 m: the disc's points at 0.9 a are 16.9 m from
# the disc, less than eps, and only its rim (17.7 m) has room beyond eps, 0.54 m; no route is planned (the margin it
# would allow is below the floor eps / 10), point-and-go arrives on the ideal plant only (55 s headless), and over
# MAVLink the conformance watch's widened epsilon keeps it out (not arrived in 79 s, 3 of 3 runs).
KNOWN = {
    ("close_target", "plane", 1): "the arrival disc has 0.54 m beyond eps at its rim: no route with the margin "
    "floor, point-and-go arrives on the ideal plant only",
}
# One close_target world that used to fail, in the default run: the copter's seed 1 flies a route planned with the
# margin its goal allows (1.3 m of m = 2.7 m; before, no route and point-and-go), 30 s flown, about 5 s of wall time.
DEFAULT_EXTRA = [("close_target", "copter", 1)]
if not ALL:
    CASES += DEFAULT_EXTRA
CASES = [pytest.param(*c, marks=pytest.mark.xfail(reason=KNOWN[c], strict=False)) if c in KNOWN else c for c in CASES]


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
