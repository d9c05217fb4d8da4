"""`avoidd --sim` in wind: a wind example flown over loopback MAVLink, the emulator a child process in the scenario's
air mass reporting WIND, the daemon reading it; the emulator's ground track checked for collision independently."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

from avoidd.cli import main
from avoidd.files.scenario import load_scenario
from avoidd.files.tlog import TlogStats, read_tlog
from avoidd.files.trajectory_csv import SUPERVISOR_MODE, WIND_COLUMNS, read_trajectory_csv, trajectory_header
from tests.common import EXAMPLES
from tests.swept import assert_no_collision


def test_a_wind_example_flown_over_mavlink_arrives_with_no_collision(tmp_path: Path) -> None:
    path = EXAMPLES / "wind_02_polygon.yaml"
    sc = load_scenario(path)
    # the ideal plane (the thesis unicycle in an air mass); the fitted ArduPlane cruises at its own 22 m/s, not 20
    argv = ["--sim", str(path), "--type", "plane", "--realism", "ideal", "--out", str(tmp_path), "--speedup", "8"]
    code = main([*argv, "--no-plot"])
    assert code == 0, (tmp_path / "session.log").read_text()[-3000:]
    with (tmp_path / "trajectory.csv").open() as f:
        assert f.readline().strip() == ",".join(trajectory_header(SUPERVISOR_MODE) + WIND_COLUMNS)
        f.seek(0)
        rows = read_trajectory_csv(f, SUPERVISOR_MODE, "trajectory.csv")
    ground = SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows])
    assert assert_no_collision(sc, ground) > 0.0  # the emulator's swept ground track against the real polygon
    assert any(r.mode.startswith("avoid") for r in rows)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["reached"] is True and summary["collided"] is False
    assert summary["wind"]["max_wind_seen_m_s"] <= 10.0 + 1e-6  # W_s + g within the bound, as flown
    assert max(r.extra[3] for r in rows) <= sc.limits.max_turn_rate_rad_s + 1e-9  # the heading rate flown
    # The daemon asked for WIND at 5 Hz and the emulator sent it: count them in the session's tlog.
    records = list(read_tlog((tmp_path / "session.tlog").read_bytes(), TlogStats()))
    winds = [r.t_s for r in records if r.msg.get_type() == "WIND"]
    span = winds[-1] - winds[0]  # the tlog's clock is the session's scaled one: simulated seconds
    assert len(winds) >= 0.9 * 5.0 * span and span > 0.9 * summary["time_s"]
