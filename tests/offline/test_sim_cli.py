"""`avoidd --sim`: the thesis examples flown over loopback MAVLink (the emulator a child process) match headless.

Three examples run by default (a wall, a convex polygon, a mixed world); set
AVOIDD_ALL_EXAMPLES=1 to fly every completely known thesis example.
"""

from __future__ import annotations

import ast
import csv
import json
import os
from pathlib import Path
from types import SimpleNamespace

import pytest

from avoidd.cli import main
from avoidd.files.scenario import load_scenario
from avoidd.files.tlog import TlogStats, read_tlog
from avoidd.offline import sim_run
from avoidd.offline.simulate import TRAJECTORY_HEADER, simulate
from tests.common import ROOT
from tests.faults import ONE_CIRCLE, write_scenario
from tests.swept import assert_no_collision

EXAMPLES = ROOT / "examples"
DEFAULT = ("fig7_01_wall", "fig7_02_convex_polygon", "fig7_13_mixed")
SPEEDUP = "8"


def known_examples() -> list[str]:
    names = sorted(p.stem for p in EXAMPLES.glob("fig7_*.yaml") if "partial" not in p.stem)
    return names if os.environ.get("AVOIDD_ALL_EXAMPLES") else [n for n in names if n in DEFAULT]


def read_trajectory(out: Path) -> SimpleNamespace:
    with (out / "trajectory.csv").open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == TRAJECTORY_HEADER
    cols = list(zip(*rows[1:], strict=True))
    return SimpleNamespace(
        t=[float(v) for v in cols[0]],
        x=[float(v) for v in cols[1]],
        y=[float(v) for v in cols[2]],
        mode=list(cols[4]),
        omega=[float(v) for v in cols[5]],
    )


@pytest.mark.parametrize("name", known_examples())
def test_thesis_example_over_mavlink_matches_headless(name: str, tmp_path: Path) -> None:
    path = EXAMPLES / f"{name}.yaml"
    sc = load_scenario(path)
    headless = simulate(sc)
    assert headless.ok
    code = main(["--sim", str(path), "--out", str(tmp_path), "--speedup", SPEEDUP, "--no-plot"])
    assert code == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["reached"] is True and summary["collided"] is False
    tr = read_trajectory(tmp_path)
    assert_no_collision(sc, tr)
    steps = [b - a for a, b in zip(tr.t, tr.t[1:], strict=False)]
    assert max(steps) == pytest.approx(sc.limits.step_s, rel=1e-6)  # one row per scenario step
    assert any(m.startswith("avoid") or m.startswith("fail") for m in tr.mode) or name == "fig7_01_wall"


def test_sim_writes_outputs_and_a_tlog_of_both_directions(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scenario = write_scenario(tmp_path)
    out = tmp_path / "out"
    assert main(["--sim", str(scenario), "--out", str(out), "--speedup", "6"]) == 0
    assert "reached" in capsys.readouterr().out
    for f in ("trajectory.csv", "summary.json", "plot.png", "session.tlog", "session.log"):
        assert (out / f).stat().st_size > 0
    assert sorted(p.name for p in out.iterdir()) == ["plot.png", "session.log", "session.tlog", "summary.json",
                                                    "trajectory.csv"]  # fmt: skip
    assert "sim-bridge: ardupilot copter (realism ideal) on udpout:127.0.0.1:" in (out / "session.log").read_text()
    stats = TlogStats()
    records = list(read_tlog((out / "session.tlog").read_bytes(), stats))
    assert stats.bad_frames == 0 and stats.truncated_bytes == 0
    sources = {(r.msg.get_srcSystem(), r.msg.get_srcComponent()) for r in records}
    assert (1, 1) in sources and (1, 196) in sources  # the vehicle and the daemon
    types = {r.msg.get_type() for r in records}
    assert {"HEARTBEAT", "GLOBAL_POSITION_INT", "ATTITUDE", "SET_POSITION_TARGET_LOCAL_NED"} <= types
    tr = read_trajectory(out)
    assert set(tr.mode) >= {"standby"} and any(w != 0.0 for w in tr.omega)


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--sim", "nowhere.yaml"], "no such file"),
        (["--sim", "{scenario}", "--speedup", "0"], "--speedup"),
        (["--sim", "{scenario}", "--autopilot", "inav"], "invalid choice"),
        (["--sim", "{scenario}", "--autopilot", "px4", "--realism", "ardupilot"], "--realism ardupilot"),
        (["--sim", "{scenario}", "--realism", "sitl"], "invalid choice"),
        ([], "a command"),
    ],
)
def test_sim_bad_input_exits_2(argv: list[str], words: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    scenario = write_scenario(tmp_path)
    argv = [a.replace("{scenario}", str(scenario)) for a in argv]
    try:
        code = main(argv)
    except SystemExit as e:  # argparse's own errors exit 2 from inside parse_args
        code = int(e.code or 0)
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert words in err and len(err.splitlines()) <= 3


def test_the_trajectory_starts_at_the_start_and_every_step_is_whole(tmp_path: Path) -> None:
    """The copter waits in BRAKE for the daemon: its flight, and the trajectory, begin when it enters GUIDED.

    It used to start with steps of 0 m (the wait) and one of U tau / 2 (the speed's jump averaged over a step).
    """
    scenario = write_scenario(tmp_path)
    sc = load_scenario(scenario)
    assert main(["--sim", str(scenario), "--out", str(tmp_path / "out"), "--speedup", "8", "--no-plot"]) == 0
    tr = read_trajectory(tmp_path / "out")
    assert tr.t[0] == 0.0 and (tr.x[0], tr.y[0]) == (sc.start.x_m, sc.start.y_m)
    u_tau = sc.limits.speed_m_s * sc.limits.step_s
    steps = [
        ((x1 - x0) ** 2 + (y1 - y0) ** 2) ** 0.5 for x0, y0, x1, y1 in zip(tr.x, tr.y, tr.x[1:], tr.y[1:], strict=False)
    ]
    assert steps[:20] == pytest.approx([u_tau] * 20, rel=1e-4)  # chords of arcs: (omega tau)^2 / 24 short at most
    assert min(steps) == pytest.approx(u_tau, rel=1e-4)


def test_sim_with_the_fitted_arducopter(tmp_path: Path) -> None:
    """``--realism ardupilot``: the emulator is ArduCopter as fitted, accelerating from hover, at most 10.3 m/s.

    The model the daemon flies must cover that copter: its yaw reaches 90 % of a step after 0.35 to 0.45 s, so
    T_d = 0.4 s here, not the 0.1 s of the ideal tests. (With 0.1 s it grazed the circle by 1.1 m: it flew
    safely before only because the conformance watch took the acceleration from hover for a departure and
    widened epsilon from the start, which it no longer does, docs/conformance.md.)
    """
    scenario = write_scenario(tmp_path, ONE_CIRCLE.replace("delay_s: 0.1", "delay_s: 0.4"))
    sc = load_scenario(scenario)
    out = tmp_path / "out"
    code = main(["--sim", str(scenario), "--out", str(out), "--speedup", "6", "--realism", "ardupilot", "--no-plot"])
    assert "(realism ardupilot)" in (out / "session.log").read_text()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["collided"] is False and code == (0 if summary["reached"] else 1)
    tr = read_trajectory(out)
    assert_no_collision(sc, tr)
    tau = sc.limits.step_s
    speeds = [
        ((x1 - x0) ** 2 + (y1 - y0) ** 2) ** 0.5 / tau
        for x0, y0, x1, y1 in zip(tr.x, tr.y, tr.x[1:], tr.y[1:], strict=False)
    ]
    assert speeds[0] < 0.5 and max(speeds) <= 10.4  # from hover; WPNAV_ACCEL and the tilt limit, not U at once
    assert max(speeds[: round(1.0 / tau)]) < 0.6 * sc.limits.speed_m_s  # 1 s after engaging: still accelerating


def test_avoidd_never_imports_sim_bridge() -> None:
    """The emulator is a program `--sim` runs (`python -m sim_bridge`), not a module the daemon imports."""
    for path in (ROOT / "avoidd").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            assert not any(n.split(".")[0] == "sim_bridge" for n in names), f"{path} imports sim_bridge"


def test_the_emulator_is_stopped_when_the_daemon_fails(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A daemon that cannot start (here: no turn-rate limit ever) still terminates its emulator child."""
    import asyncio

    started: list[asyncio.subprocess.Process] = []
    real_exec = asyncio.create_subprocess_exec

    async def spy(*args, **kwargs):  # type: ignore[no-untyped-def]
        p = await real_exec(*args, **kwargs)
        started.append(p)
        return p

    async def broken(self) -> None:  # type: ignore[no-untyped-def]
        await asyncio.sleep(0.5)
        raise sim_run.ServiceError("injected")

    monkeypatch.setattr(asyncio, "create_subprocess_exec", spy)
    monkeypatch.setattr(sim_run.Service, "run", broken)
    with pytest.raises(BaseExceptionGroup):
        asyncio.run(sim_run.fly(str(write_scenario(tmp_path)), tmp_path / "out", speedup=4.0, plot=False))
    assert len(started) == 1 and started[0].returncode is not None


def test_a_successful_demo_warns_of_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Issue 15, item 4: no WARNING or worse on a successful `avoidd --sim` (on the console or in session.log).

    It used to warn that it did not record (it records session.tlog itself) and that it stopped while
    commanding (every flight ends so). Under --speedup K the loop's wall latency counts K times in simulated
    time, and past the budget eps allows, the latency warning is a true one: so a world whose eps covers 425 ms
    (one circle, 10 m/s), at --speedup 2 (212 ms of wall latency at the p99, which a loaded 2-core machine
    keeps; figure 7.4's 80 ms, 40 ms of wall time, it did not always).
    """
    path = write_scenario(tmp_path)
    assert main(["--sim", str(path), "--out", str(tmp_path / "out"), "--speedup", "2", "--no-plot"]) == 0
    out, err = capsys.readouterr()
    assert "reached" in out and err == "", err
    log = (tmp_path / "out" / "session.log").read_text()
    bad = [line for line in log.splitlines() if any(w in line for w in ("WARNING", "ERROR", "CRITICAL"))]
    assert bad == [], log


def test_sim_flies_an_ardupilot_plane_as_arduplane_and_the_ideal_plane_coordinated() -> None:
    """`avoidd --sim --type plane` flies the fitted ArduPlane by default (as sim-bridge does); the ideal plane turns at
    g tan(roll) / U, so the daemon banks for a turn efficiency of 1 there, not ArduPlane's 0.70 (it over-banked by
    1 / 0.7 and saw its own plane depart from the model)."""
    from avoidd.daemon.setpoints import fixed_wing

    assert sim_run.default_realism("ardupilot", "plane") == "ardupilot"
    assert sim_run.default_realism("ardupilot", "copter") == sim_run.default_realism("px4", "plane") == "ideal"
    path = str(EXAMPLES / "plane_obstacle_ahead.yaml")
    sc = load_scenario(path)
    ideal = sim_run._sim_config(sc, path, sim_run.SIM_ORIGIN, "ardupilot", "plane", "ideal")
    fitted = sim_run._sim_config(sc, path, sim_run.SIM_ORIGIN, "ardupilot", "plane", "ardupilot")
    assert fixed_wing(ideal).turn_efficiency == 1.0
    assert fixed_wing(fitted).turn_efficiency == pytest.approx(0.70)


def test_sim_flies_the_scenarios_own_mission_route_through_the_u_trap(tmp_path: Path) -> None:
    """`avoidd --sim` flies the file's mission (#11): route by default and in examples/route_u_trap.yaml, which
    arrives against the fitted ArduCopter; point_and_go where the file says (the thesis examples, above)."""
    path = EXAMPLES / "route_u_trap.yaml"
    sc = load_scenario(path)
    assert sc.mission == "route"
    out = tmp_path / "out"
    code = main(["--sim", str(path), "--out", str(out), "--speedup", SPEEDUP, "--realism", "ardupilot", "--no-plot"])
    summary = json.loads((out / "summary.json").read_text())
    assert code == 0 and summary["reached"] is True and summary["collided"] is False
    assert summary["mission"] == "route" and summary["time_s"] < 65.0  # the straight line: 41 s
    assert summary["replans"] >= 1 and "point_and_go_fallbacks" in summary  # the daemon's plans, as headless
    assert_no_collision(sc, read_trajectory(out))
    pg = load_scenario(EXAMPLES / "fig7_01_wall.yaml")
    assert pg.mission == "point_and_go"
