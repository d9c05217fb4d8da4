"""`avoidd replay` as a new user meets it (issue 15, items 2, 5 and 8): a southern origin, --quiet, the
columns' units and signs, and the vehicle limits of a world file, said and read from the log's parameters."""

from __future__ import annotations

import csv
import fcntl
import json
import math
import os
import struct
import subprocess
import sys
import termios
from pathlib import Path

import pytest

from avoidd.cli import build_parser, join_negative_values, main
from avoidd.files.command_line import value_options
from avoidd.offline.replay.limits import replay_limits
from avoidd.offline.replay.report import DECISIONS_HEADER
from tests.common import DATA, ROOT
from tests.sim_bridge.sitl_replay import COPTER_LOG, PLANE_LOG, SITL, SITL_MISSING

needs_sitl = pytest.mark.skipif(SITL_MISSING, reason="the shared SITL logs (../shared/data/sitl) are not here")
CMAC = "-35.3632621,149.1652374"  # ArduPilot SITL's default home, south and east


def replay_cli(tmp_path: Path, log: str, *extra: str, out: str = "out") -> tuple[int, str, dict]:  # type: ignore[type-arg]
    argv = ["replay", str(SITL / f"{log}.tlog"), "--world", str(DATA / "cmac.plan"), "--out", str(tmp_path / out)]
    code = main([*argv, "--no-plot", *extra])
    summary_path = tmp_path / out / "summary.json"
    return code, "", json.loads(summary_path.read_text()) if summary_path.exists() else {}


@pytest.mark.parametrize(
    ("argv", "joined"),
    [
        (["replay", "f", "--origin", "-35.36,149.16"], ["replay", "f", "--origin=-35.36,149.16"]),
        (["--origin", "-.5,-3"], ["--origin=-.5,-3"]),
        (["--origin", "35.36,149.16"], ["--origin", "35.36,149.16"]),  # argparse takes it as it is
        (["--origin", "--out", "x"], ["--origin", "--out", "x"]),  # an option, not a value: argparse says so
        (["--sysid", "-3"], ["--sysid", "-3"]),  # only the coordinate options
        (["--origin"], ["--origin"]),
    ],
)
def test_a_negative_coordinate_is_joined_to_its_option(argv: list[str], joined: list[str]) -> None:
    assert join_negative_values(argv) == joined


def test_every_option_s_negative_value_is_its_value(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Not only --origin: a value such as -1e-3 (not a plain number to argparse) reaches the check of its option."""
    tlog = tmp_path / "f.tlog"
    tlog.write_bytes(b"\x00" * 64)
    argv = ["replay", str(tlog), "--world", str(DATA / "cmac.plan"), "--out", str(tmp_path / "o")]
    assert main([*argv, "--speed-m-s", "-1e-3"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "speed_m_s: must be a positive number, got -0.001" in err
    assert "expected one argument" not in err
    assert {"--origin", "--speed-m-s", "--seed", "--timeout-s", "--sysid"} <= set(value_options(build_parser()))
    assert "--quiet" not in value_options(build_parser())


@needs_sitl
def test_a_southern_origin_with_a_space_or_an_equals_sign(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, spaced = replay_cli(tmp_path, COPTER_LOG, "--origin", CMAC, out="spaced")
    assert code == 0, capsys.readouterr().err
    code, _, joined = replay_cli(tmp_path, COPTER_LOG, f"--origin={CMAC}", out="joined")
    assert code == 0
    assert spaced["origin"] == joined["origin"] == [-35.3632621, 149.1652374]
    assert spaced["origin_source"] == "--origin" and spaced["transitions"] == joined["transitions"]
    help_text = build_parser()._subparsers._group_actions[0].choices["replay"].format_help()  # type: ignore[union-attr]
    assert "--origin=-35.3629904,149.1649392" in " ".join(help_text.split())


@pytest.mark.parametrize(("origin", "problem"), [("-95,149", "latitude -90..90"), ("-35,-181", "longitude")])
def test_an_origin_out_of_range_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], origin: str, problem: str
) -> None:
    tlog = tmp_path / "f.tlog"
    tlog.write_bytes(b"\x00" * 64)
    argv = ["replay", str(tlog), "--world", str(DATA / "cmac.plan"), "--origin", origin, "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--origin: must be LAT,LON in degrees" in err and problem in err and err.count("\n") == 1


@needs_sitl
def test_quiet_hides_the_progress_bar_and_nothing_else(tmp_path: Path) -> None:
    """On a terminal the bar is drawn on stderr; --quiet leaves it out and prints the same timeline and summary."""
    outputs = {}
    for quiet in (False, True):
        master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal 100 wide
        argv = [sys.executable, "-m", "avoidd", "replay", str(SITL / f"{COPTER_LOG}.tlog"), "--world",
                str(DATA / "cmac.plan"), "--out", str(tmp_path / str(quiet)), "--no-plot"]  # fmt: skip
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        proc = subprocess.run([*argv, *(["--quiet"] if quiet else [])], stdout=subprocess.PIPE, stderr=slave,
                              cwd=ROOT, timeout=300, check=False, env=env)  # fmt: skip
        os.close(slave)
        terminal = b""
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            terminal += chunk
        os.close(master)
        assert proc.returncode == 0, terminal
        outputs[quiet] = (proc.stdout.decode().replace(str(tmp_path / str(quiet)), "OUT"), terminal.decode())
    (loud_out, loud_bar), (quiet_out, quiet_bar) = outputs[False], outputs[True]
    assert "replay:" in loud_bar and "B/s" in loud_bar  # tqdm's bar, as a user sees it
    assert quiet_bar == ""
    assert quiet_out == loud_out and "vehicle limits" in quiet_out and "ticks on" in quiet_out


@needs_sitl
def test_decisions_csv_names_the_unit_and_the_sign_of_each_column(tmp_path: Path) -> None:
    code, _, s = replay_cli(tmp_path, PLANE_LOG, "--origin", CMAC)
    assert code == 0
    with (tmp_path / "out" / "decisions.csv").open(newline="") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == DECISIONS_HEADER == (
        "t_s", "x_east_m", "y_north_m", "yaw_rate_cmd_cw_rad_s", "supervisor_mode", "clearance_m"
    )  # fmt: skip
    w = s["limits"]["max_turn_rate_rad_s"]
    # The log has ArduPlane's WIND, so the replay flies in wind: the full turn is the ground circle of radius R_w
    # of the wind flown at the time, U / R_w as a turn rate (docs/wind.md), not omega_max.
    assert s["wind"]["messages"] > 0 and s["wind"]["flown"]
    u = s["limits"]["speed_m_s"]
    fulls = [u / f["turn_radius_m"] for f in s["wind"]["flown"]]
    # MAVLink's sign: a maneuver to the right turns (at its full turn) with +U / R_w, to the left with -U / R_w.
    starts = [t for t in s["transitions"] if t["to"].startswith("avoid_")]
    assert starts and all("yaw_rate_cmd_cw_rad_s" in t for t in s["transitions"])
    at_full = [r for r in rows[1:] if any(math.isclose(abs(float(r[3])), f, rel_tol=2e-3) for f in fulls)]
    # (a maneuver flies the mission's own command where that keeps it viable, which may be a full turn the other
    # way: most of a maneuver's full turns are its own side's)
    for side, sign in (("avoid_right", 1.0), ("avoid_left", -1.0)):
        own = sum(1 for r in at_full if r[4] == side and math.copysign(1.0, float(r[3])) == sign)
        other = sum(1 for r in at_full if r[4] == side and math.copysign(1.0, float(r[3])) != sign)
        assert own >= 4 * other, (side, own, other)
    assert any(r[4] == "avoid_right" for r in at_full)  # the full turn was flown
    for row in rows[1:]:
        assert row[4] in ("avoid_left", "avoid_right") and abs(float(row[3])) <= w + 1e-5  # written with 5 decimals


@needs_sitl
@pytest.mark.parametrize(
    ("log", "extra", "speed", "turn", "said"),
    [
        (COPTER_LOG, [], 10.0, 2.5 / 10.0, ["U 10 m/s (WPNAV_SPEED = 1000 in the log)",
                                            "omega_max 0.25 rad/s (WPNAV_ACCEL = 250 in the log, at U = 10 m/s)"]),
        (COPTER_LOG, ["--speed-m-s", "5"], 5.0, 2.5 / 5.0,
         ["U 5 m/s (--speed-m-s)", "WPNAV_ACCEL = 250 in the log, at U = 5 m/s"]),
        (PLANE_LOG, [], 22.0, 9.80665 * math.tan(math.radians(65.0)) / 22.0,
         ["U 22 m/s (AIRSPEED_CRUISE = 22 in the log)", "(ROLL_LIMIT_DEG = 65 in the log, at U = 22 m/s)"]),
        (PLANE_LOG, ["--max-turn-rate-rad-s", "0.8"], 22.0, 0.8, ["omega_max 0.8 rad/s (--max-turn-rate-rad-s)"]),
    ],
)  # fmt: skip
def test_a_world_files_limits_come_from_the_logs_parameters_and_are_said(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    log: str,
    extra: list[str],
    speed: float,
    turn: float,
    said: list[str],
) -> None:
    code, _, s = replay_cli(tmp_path, log, "--origin", CMAC, *extra)
    out = capsys.readouterr().out
    assert code == 0, out
    (line,) = [x for x in out.splitlines() if x.startswith("vehicle limits")]
    assert all(p in line for p in said), line
    assert "T_d 0.2 s (assumed, give --delay-s)" in line and "tau 0.1 s (assumed, give --step-s)" in line
    assert s["limits"]["speed_m_s"] == pytest.approx(speed) and s["limits"]["max_turn_rate_rad_s"] == pytest.approx(
        turn
    )
    assert s["limit_sources"]["delay_s"] == "assumed, give --delay-s"


def test_without_parameters_every_limit_is_said_to_be_assumed() -> None:
    lim, src = replay_limits({}, {})
    assert (lim.speed_m_s, lim.max_turn_rate_rad_s, lim.delay_s, lim.step_s) == (10.0, 1.0, 0.2, 0.1)
    assert src["speed_m_s"] == "assumed, give --speed-m-s" and src["max_turn_rate_rad_s"].startswith("assumed")
    # A yaw-rate limit of 0 means none (ArduCopter's ATC_RATE_Y_MAX): the acceleration limit decides.
    lim, src = replay_limits({}, {"WPNAV_ACCEL": 100.0, "ATC_RATE_Y_MAX": 0.0, "WPNAV_SPEED": 500.0})
    assert lim.max_turn_rate_rad_s == pytest.approx(0.2) and src["max_turn_rate_rad_s"].startswith("WPNAV_ACCEL")
    # The tightest bound wins; a value that is not a speed is passed over.
    lim, _ = replay_limits({}, {"WPNAV_SPEED": -5.0, "ROLL_LIMIT_DEG": 45.0, "AIRSPEED_CRUISE": 20.0})
    assert lim.speed_m_s == 20.0 and lim.max_turn_rate_rad_s == pytest.approx(9.80665 / 20.0)
