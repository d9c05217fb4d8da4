"""Closed-loop headless flights through the simulated lidar (`sensing: {model: ranges}`), each checked independently:
the swept trajectory against the real obstacles (tests/swept.py), arrival, and the supervisor never without a
viable maneuver; `avoidd simulate` writes known_obstacles.geojson; the scenario's sensing block."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import warnings
from pathlib import Path

import pytest

from avoidd.cli import main
from avoidd.errors import ScenarioError
from avoidd.files.scenario import load_scenario, parse_scenario
from avoidd.mapping.lidar_knowledge import LidarKnowledge
from avoidd.offline.campaign import WorldSpec, build_world
from avoidd.offline.simulate import knowledge_for, simulate
from avoidd.sensing import required_range_m
from tests.common import EXAMPLES
from tests.swept import assert_no_collision
from tests.test_range_knowledge import in_known, samples

# (seed, vehicle, wall): worlds of `avoidd campaign --kind ranges` where the supervisor avoids for a fifth of the
# flight or more: non-convex polygons, splines and a wall among them.
FLIGHTS = [(13, "copter", False), (18, "copter", True), (21, "fast_uav", True), (19, "aircraft", False)]


@pytest.mark.parametrize(("seed", "vehicle", "wall"), FLIGHTS, ids=[f"{v}-{s}" for s, v, _ in FLIGHTS])
def test_a_lidar_flight_arrives_with_no_collision(seed: int, vehicle: str, wall: bool) -> None:
    _, sc = build_world(WorldSpec(0, seed, vehicle, wall, True, model="ranges"))
    # point-and-go, so that the supervisor (not the planner's route) has to keep the vehicle out of what it sees
    sc = dataclasses.replace(sc, mission="point_and_go")
    assert sc.sensing is not None and sc.sensing.model == "ranges"
    knowledge = knowledge_for(sc)
    assert isinstance(knowledge, LidarKnowledge)
    r = simulate(sc, knowledge=knowledge)
    assert r.reached and not r.collided
    assert_no_collision(sc, r.trajectory)
    assert r.degraded_ticks == 0  # some maneuver was viable in the supervisor's own world at every tick
    assert sum(v for k, v in r.mode_time_s.items() if k.startswith("avoid")) > 0.1 * r.time_s  # it had to act
    m = knowledge.mapping
    assert m.counts["applied"] >= int(r.time_s * sc.sensing.rate_hz) - 1 and m.counts["late"] == 0
    # What was within range of the flight and is still in its window is known.
    g = m.grid
    assert g is not None
    for o in sc.obstacles:
        if o.kind == "wall":
            continue
        pts = samples(o)
        x0, y0, x1, y1 = g.bounds
        keep = (pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1)
        near = [min(math.hypot(px - x, py - y) for x, y in zip(r.trajectory.x, r.trajectory.y, strict=True))
                < sc.sensing.range_m - 3 * sc.sensing.noise_m for px, py in pts[keep]]  # fmt: skip
        owed = pts[keep][near]
        # A dropout can hide a point in its one sector, rarely and only while other sectors see the rest.
        assert in_known(g, owed).mean() >= 0.95 if len(owed) else True


def test_simulate_writes_the_range_knowledge(tmp_path: Path) -> None:
    path = EXAMPLES / "lidar_multiple.yaml"
    assert main(["simulate", str(path), "--out", str(tmp_path), "--no-plot"]) == 0
    doc = json.loads((tmp_path / "known_obstacles.geojson").read_text())
    assert doc["type"] == "FeatureCollection" and doc["properties"]["scans"]["applied"] > 500
    (feature,) = doc["features"]
    assert feature["properties"]["kind"] == "known_cells" and feature["geometry"]["type"] in ("Polygon", "MultiPolygon")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["reached"] and not summary["collided"]


def test_the_plot_shows_the_scans_and_the_knowledge(tmp_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from avoidd.offline.plot_ranges import draw_range_knowledge

    sc = parse_scenario(RANGES, "r.yaml")
    r = simulate(sc)
    fig, ax = plt.subplots()
    assert draw_range_knowledge(ax, r.knowledge)
    labels = {line.get_label() for line in ax.get_lines()}
    assert {"a scan's free space", "known (range knowledge)", "seen free"} <= labels
    assert len(ax.get_images()) == 1  # the cells
    plt.close(fig)
    assert not draw_range_knowledge(ax, None)
    from avoidd.offline.plot import plot_result

    plot_result(r, tmp_path / "plot.png")  # plot.py draws them through draw_range_knowledge
    assert (tmp_path / "plot.png").stat().st_size > 10_000


def test_the_thesis_examples_keep_the_object_level_sensor() -> None:
    for path in sorted(EXAMPLES.glob("fig7_1[5-9]_*.yaml")):
        sc = load_scenario(path)
        assert sc.sensing is not None and sc.sensing.model == "objects"


RANGES = {
    "vehicle": {"speed_m_s": 15.0, "max_turn_rate_rad_s": 0.5, "delay_s": 0.1, "step_s": 0.02},
    "start": [0.0, 0.0, 0.0],
    "target": [400.0, 0.0],
    "obstacles": [{"type": "circle", "center": [200.0, 0.0], "radius": 20.0}],
    "sensing": {
        "model": "ranges",
        "sectors": 72,
        "rate_hz": 10,
        "range_m": 90.0,
        "noise_m": 0.05,
        "dropout": 0.02,
        "latency_s": 0.05,
    },  # fmt: skip
}


def with_sensing(**kw: object) -> dict:
    doc = copy.deepcopy(RANGES)
    doc["sensing"].update(kw)  # type: ignore[attr-defined]
    return {k: v for k, v in doc.items()}


def test_the_ranges_block_is_read_with_its_keys() -> None:
    sc = parse_scenario(RANGES, "r.yaml")
    sen = sc.sensing
    assert sen is not None and (sen.model, sen.sectors, sen.rate_hz, sen.range_m) == ("ranges", 72, 10.0, 90.0)
    assert (sen.noise_m, sen.dropout, sen.latency_s) == (0.05, 0.02, 0.05)
    lidar = sen.lidar()
    assert lidar.period_s == pytest.approx(0.1) and lidar.source_model().range_error_m == 0.05


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        (dict(model="sonar"), "sensing.model: must be one of objects, ranges, got 'sonar'"),
        (dict(beams=8), "sensing.beams: unknown key"),
        (dict(sectors=2.5), "sensing.sectors: must be a whole number"),
        (dict(sectors=2), "sensing.sectors: must be a whole number from 3 to 3600"),
        (dict(dropout=1.5), "sensing.dropout: must be a probability"),
        (dict(rate_hz=0), "sensing.rate_hz: must be positive"),
        (dict(range_m=50.0), r"sensing.range_m: is 50 m, less than 69.5 m = 2 r_c \+ eps"),
    ],
)
def test_a_bad_ranges_block_is_refused_with_one_line(kw: dict, message: str) -> None:
    with pytest.raises(ScenarioError, match=message) as e:
        parse_scenario(with_sensing(**kw), "r.yaml")
    assert str(e.value).startswith("r.yaml: ") and "\n" not in str(e.value)


def test_a_short_range_flies_only_when_allowed_and_warns() -> None:
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        sc = parse_scenario(with_sensing(range_m=50.0, allow_short_range=True), "r.yaml")
    assert sc.sensing is not None and sc.sensing.range_m == 50.0
    assert any("no safety guarantee" in str(x.message) for x in w)


def test_the_refused_range_is_the_derivations_bound() -> None:
    sc = parse_scenario(RANGES, "r.yaml")
    need = required_range_m(sc.limits, 0.1, 0.05, 0.05)
    assert need == pytest.approx(69.54, abs=0.01)
    parse_scenario(with_sensing(range_m=math.ceil(need * 100) / 100), "r.yaml")
    with pytest.raises(ScenarioError):
        parse_scenario(with_sensing(range_m=math.floor(need * 100) / 100), "r.yaml")


def test_avoidd_sim_flies_a_ranges_scenario_through_the_daemons_scans(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """The emulator's lidar on, the daemon on world: {sensing: mavlink} (nothing known from the file): it arrives,
    the swept trajectory misses the real obstacles, and known_obstacles.geojson holds the scans' knowledge."""
    from tests.daemon.test_range_loopback import scenario_file
    from tests.offline.test_sim_cli import read_trajectory

    path = scenario_file(tmp_path)
    out = tmp_path / "sim"
    assert main(["--sim", str(path), "--out", str(out), "--speedup", "8", "--no-plot"]) == 0, capsys.readouterr().err
    assert_no_collision(load_scenario(path), read_trajectory(out))
    known = json.loads((out / "known_obstacles.geojson").read_text())
    assert known["properties"]["scans"]["applied"] > 100 and not known["properties"]["bad"]
    assert known["features"] and known["features"][0]["properties"]["kind"] == "known_cells"
    # Replay of the session's tlog (the emulator's OBSTACLE_DISTANCE from component 158 in it): the knowledge
    # rebuilt with the decisions, and known_obstacles.geojson written.
    rep = tmp_path / "replay"
    assert main(["replay", str(out / "session.tlog"), "--world", str(path), "--out", str(rep), "--no-plot"]) == 0
    summary = json.loads((rep / "summary.json").read_text())
    r = summary["ranges"]
    assert r["applied"] >= known["properties"]["scans"]["applied"] - 2 and set(r["bad"]) <= {"no_pose"}
    assert summary["interventions"] > 0  # the supervisor avoided what the replayed scans showed (nothing was known)
    replayed = json.loads((rep / "known_obstacles.geojson").read_text())
    assert replayed["features"][0]["properties"]["cells"] > 0.5 * known["features"][0]["properties"]["cells"]


def test_a_ranges_campaign_reports_and_draws_its_worst_worlds(tmp_path: Path) -> None:
    from avoidd.offline.campaign_report import run

    s = run(1, 11, "ranges", tmp_path, workers=1, plot=True, quiet=True)
    assert s["collisions"] == 0 and s["degraded_ticks"] == 0 and s["by_kind"]["ranges"]["worlds"] == 1
    assert s["worst_plots"] and all((tmp_path / p).stat().st_size > 10_000 for p in s["worst_plots"])
    assert json.loads((tmp_path / "summary.json").read_text())["kind"] == "ranges"


def test_sim_refuses_a_lidar_range_that_obstacle_distance_cannot_carry(capsys: pytest.CaptureFixture[str]) -> None:
    """OBSTACLE_DISTANCE's distances are 16-bit centimetres: figure 7.19's 2,500 m lidar cannot be flown over MAVLink
    (the emulator crashed packing it); one line naming the field, exit 2, and the headless way to fly it."""
    assert main(["--sim", str(EXAMPLES / "lidar_multiple.yaml"), "--out", "unused", "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert "sensing.range_m: 2500 m is beyond what OBSTACLE_DISTANCE carries" in err and len(err.splitlines()) == 1
