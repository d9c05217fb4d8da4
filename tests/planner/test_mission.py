"""The mission as a value (avoidd/supervisor/mission.py) and the scenario's `mission:` key (#11)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from avoidd.cli import main
from avoidd.errors import ScenarioError
from avoidd.files.scenario import load_scenario, parse_scenario
from avoidd.offline.simulate import simulate
from avoidd.planner.follower import Loiter
from avoidd.supervisor.mission import PointAndGo
from avoidd.supervisor.supervisor import Supervisor
from avoidd.vehicle import VehicleState
from tests.common import EXAMPLES, THESIS


def _flight(sup: Supervisor, start: VehicleState, ticks: int) -> list[tuple[float, str]]:
    mem, state, out = sup.initial_state(), start, []
    for k in range(ticks):
        mem, d = sup.step(mem, state, k * sup.limits.step_s)
        out.append((d.omega_cmd_rad_s, d.mode.value))
        state = d.effect_state
    return out


def test_point_and_go_as_a_value_decides_exactly_as_the_default() -> None:
    sc = load_scenario(EXAMPLES / "fig7_13_mixed.yaml")
    default = Supervisor(sc.world(), sc.limits, sc.target, arrival_radius_m=sc.arrival_radius_m)
    valued = default.with_mission(PointAndGo(sc.target, sc.limits, sc.arrival_radius_m))
    assert valued.mission is not None and default.mission is None
    assert _flight(default, sc.start, 3000) == _flight(valued, sc.start, 3000)  # bit for bit
    assert any(m.startswith("avoid") for _, m in _flight(default, sc.start, 3000))


class Recording:
    """Point-and-go that remembers where it was asked to aim from (the release rule's rollout asks)."""

    def __init__(self, inner: PointAndGo) -> None:
        self.inner = inner
        self.aimed = 0

    def command(self, state: VehicleState) -> float:
        return self.inner.command(state)

    def aim(self, state: VehicleState) -> tuple[float, float]:
        self.aimed += 1
        return self.inner.aim(state)


def test_the_supervisor_flies_the_mission_it_is_given_and_its_release_rollout_asks_it() -> None:
    sc = load_scenario(EXAMPLES / "fig7_02_convex_polygon.yaml")
    sup = Supervisor(sc.world(), sc.limits, sc.target)
    loiter = sup.with_mission(Loiter(1, sc.limits))
    mem, d = loiter.step(loiter.initial_state(), sc.start, 0.0)
    assert d.mission_omega_rad_s == sc.limits.max_turn_rate_rad_s
    rec = Recording(PointAndGo(sc.target, sc.limits))
    flown = _flight(sup.with_mission(rec), sc.start, 2000)
    assert flown == _flight(sup, sc.start, 2000) and rec.aimed > 0


def _doc(**top: object) -> dict:
    return {
        "vehicle": {"speed_m_s": 300.0, "max_turn_rate_rad_s": 0.3, "delay_s": 0.02, "step_s": 0.01},
        "start": [0.0, 0.0, 0.0],
        "target": [20000.0, 0.0],
        **top,
    }


def test_the_mission_key_defaults_to_route_and_names_what_it_accepts() -> None:
    assert parse_scenario(_doc()).mission == "route"
    assert parse_scenario(_doc(mission="point_and_go")).mission == "point_and_go"
    with pytest.raises(ScenarioError, match=r"s\.yaml: mission: must be one of point_and_go, route, got 'fly'"):
        parse_scenario(_doc(mission="fly"), "s.yaml")


def test_the_thesis_examples_fly_point_and_go() -> None:
    examples = sorted(EXAMPLES.glob("fig7_*.yaml"))
    assert len(examples) == 20
    assert {load_scenario(p).mission for p in examples} == {"point_and_go"}


POCKET = [
    [0, -4000],
    [8000, -4000],
    [8000, 4000],
    [0, 4000],
    [0, 500],
    [2000, 500],
    [2000, 3000],
    [6000, 3000],
    [6000, -3000],
    [2000, -3000],
    [2000, -500],
    [0, -500],
]  # fmt: skip  (a slot 1 r_c wide into a cavity)


def test_a_target_no_route_reaches_is_bad_input_naming_the_file_and_target(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = tmp_path / "pocket.yaml"
    p.write_text(yaml.safe_dump(_doc(start=[-6000.0, 0.0, 0.0], target=[4000.0, 0.0],
                                     obstacles=[{"type": "polygon", "points": POCKET}])))  # fmt: skip
    assert main(["simulate", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err
    assert f"{p}: target: no feasible route reaches it: every maneuver centre a flight from here can reach" in err
    # point-and-go is not asked to plan: it flies, safely, and does not arrive
    sc = dataclasses.replace(load_scenario(p), mission="point_and_go", max_time_s=60.0)
    assert not simulate(sc).reached


class Closing:
    """Knowledge that shows an open world, then, after 5 s, the pocket around the target."""

    def __init__(self, pocket: tuple) -> None:  # type: ignore[type-arg]
        self.pocket = pocket
        self.shown = False

    def initial_world(self, state: VehicleState):  # type: ignore[no-untyped-def]
        from avoidd.world import KnownWorld

        return KnownWorld((), cell_m=2000.0)

    def update(self, state: VehicleState, t_s: float):  # type: ignore[no-untyped-def]
        from avoidd.world import KnownWorld

        if t_s >= 5.0 and not self.shown:
            self.shown = True
            return KnownWorld(self.pocket, cell_m=2000.0)
        return None


def test_in_flight_a_world_that_closes_the_way_loiters_safely_and_says_so() -> None:
    """The way closes in flight: the flight ends not reached, loitering on a free circle, with the reason."""
    doc = _doc(start=[-6000.0, 0.0, 0.0], target=[4000.0, 0.0], obstacles=[{"type": "polygon", "points": POCKET}],
               max_time_s=60.0)  # fmt: skip
    sc = parse_scenario(doc, "pocket")
    result = simulate(sc, knowledge=Closing(sc.obstacles))
    assert not result.reached and not result.collided and result.degraded_ticks == 0
    assert [(p.reason.value, p.outcome.value) for p in result.plans[:2]] == [
        ("start", "planned"),
        ("world", "closed"),
    ]
    assert result.summary()["last_plan"]["outcome"] == "closed"  # type: ignore[index]
    assert "cut off" in result.plans[-1].message
    # loitering: the full turn, on one circle, for the rest of the flight
    tail = result.trajectory.omega_cmd[-1000:]
    assert all(abs(w) == pytest.approx(THESIS.max_turn_rate_rad_s) for w in tail)
