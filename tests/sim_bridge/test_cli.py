"""sim-bridge on the command line: bad input is one line and exit 2; a real process is seen by a pymavlink GCS."""

from __future__ import annotations

import asyncio
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from sim_bridge.cli import main, make_emulator, parse_args
from tests.sim_bridge.mavclient import MavClient
from tests.sim_bridge.worlds import FENCED_DOC


@pytest.fixture
def scenario_file(tmp_path: Path) -> Path:
    p = tmp_path / "fenced.yaml"
    p.write_text(yaml.safe_dump(FENCED_DOC))
    return p


@pytest.mark.parametrize(
    ("args", "names"),
    [
        (["missing.yaml"], "missing.yaml"),
        (["{s}", "--connect", "udpout:127.0.0.1"], "--connect"),
        (["{s}", "--connect", "udpout:127.0.0.1:99999"], "--connect"),
        (["{s}", "--origin", "95,8"], "--origin"),
        (["{s}", "--speedup", "0"], "--speedup"),
        (["{s}", "--rate-hz", "-5"], "--rate-hz"),
        (["{s}", "--autopilot", "inav"], "--autopilot"),
        (["{s}", "--autopilot", "ardupilot", "--type", "plane", "--mode", "hold"], "--mode"),
        (["{s}", "--accel-limit", "-1"], "--accel-limit"),
        (["{s}", "--realism", "sitl"], "--realism"),
        (["{s}", "--realism", "ardupilot"], "--realism"),  # the default autopilot is px4: not fitted
        (["{s}", "--realism", "ardupilot", "--autopilot", "ardupilot", "--type", "rover"], "--realism"),
        (["{s}", "--realism", "ardupilot", "--autopilot", "ardupilot", "--tilt-coupling"], "--realism"),
        (["{s}", "--altitude", "-3"], "--altitude"),
        (["{s}", "--lidar"], "--lidar: "),  # #13: a lidar needs the scenario's sensing block
        (["{s}", "--lidar", "--lidar-format", "radar"], "--lidar-format"),
        (["/dev/zero"], "/dev/zero: is a character device"),  # #16: read until memory ran out
        (["--replay", "/dev/zero"], "--replay /dev/zero: is a character device"),
        (["{s}", "--connect", "udpout:127.0.0.1:\u00b2"], "port '\u00b2'"),  # #16: a ValueError traceback
    ],
)
def test_bad_input_is_one_line_naming_it_and_exit_2(args, names, scenario_file, capsys):
    argv = [a.format(s=scenario_file) for a in args]
    with pytest.raises(SystemExit) as e:
        raise SystemExit(main(argv))
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and names in err and "Traceback" not in err


def test_a_port_in_use_is_one_line_and_exit_2(scenario_file, capsys):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.bind(("127.0.0.1", 0))
        port = taken.getsockname()[1]
        assert main([str(scenario_file), "--connect", f"udpin:127.0.0.1:{port}"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--connect" in err and "cannot open" in err


@pytest.mark.asyncio
async def test_the_console_script_runs_and_is_seen(scenario_file):
    client = await MavClient.open()
    proc = await asyncio.create_subprocess_exec(
        sys.executable,
        "-m",
        "sim_bridge",
        str(scenario_file),
        "--autopilot",
        "ardupilot",
        "--type",
        "rover",
        "--connect",
        f"udpout:127.0.0.1:{client.port}",
        "--speedup",
        "5",
        "--origin",
        "-35.3632621,149.1652374",  # south: a value, not an option (#15 item 2)
        "--quiet",
        stderr=subprocess.PIPE,
    )
    try:
        async with asyncio.timeout(15.0):
            hb = await client.wait_for("HEARTBEAT", timeout_s=15.0)
            assert (hb.type, hb.custom_mode) == (10, 15)  # GROUND_ROVER, GUIDED
            gp = await client.wait_for("GLOBAL_POSITION_INT")
            assert gp.hdg == 9000
            assert abs(gp.lat / 1e7 + 35.3632621) < 0.05 and abs(gp.lon / 1e7 - 149.1652374) < 0.05
    finally:
        client.close()
        proc.terminate()
        await proc.wait()
    assert proc.returncode is not None


@pytest.mark.asyncio
async def test_sigterm_writes_the_trajectory_and_exits_0(scenario_file, tmp_path):
    client = await MavClient.open()
    out = tmp_path / "trajectory.csv"
    proc = await asyncio.create_subprocess_exec(
        sys.executable, "-m", "sim_bridge", str(scenario_file), "--autopilot", "px4",
        "--connect", f"udpout:127.0.0.1:{client.port}", "--speedup", "5", "--quiet", "--trajectory-out", str(out),
        stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        async with asyncio.timeout(15.0):
            await client.wait_for("HEARTBEAT", timeout_s=15.0)
            await asyncio.sleep(0.2)  # about a simulated second
    finally:
        client.close()
        proc.terminate()
        _, err = await proc.communicate()
    assert proc.returncode == 0, err.decode()
    rows = out.read_text().splitlines()
    # trajectory.csv's columns, in its order; the fifth is the autopilot's mode, not the supervisor's.
    assert rows[0] == "t_s,x_east_m,y_north_m,theta_ccw_rad,autopilot_mode,omega_cmd_ccw_rad_s" and len(rows) > 10
    t = [float(r.split(",")[0]) for r in rows[1:]]
    assert t[0] == 0.0 and all(b > a for a, b in zip(t, t[1:], strict=False))
    assert rows[1].split(",")[4] == "OFFBOARD"  # px4, started in guided
    assert rows[1].split(",")[5] == ""  # no command received yet


def test_version_and_every_option_has_help() -> None:
    from importlib.metadata import version

    out = subprocess.run(
        [sys.executable, "-m", "sim_bridge", "--version"], capture_output=True, text=True, timeout=60, check=False
    )
    assert out.returncode == 0 and out.stdout.strip() == f"sim-bridge (avoidd {version('avoidd')})", out
    from sim_bridge.cli import build_parser

    missing = [a.option_strings for a in build_parser()._actions if a.option_strings and not a.help]
    assert missing == [], missing


@pytest.mark.parametrize(
    ("argv", "origin"),
    [
        (["--origin", "-35.3632621,149.1652374"], (-35.3632621, 149.1652374, 0.0)),  # ArduPilot SITL's home
        (["--origin=-35.3632621,149.1652374,584"], (-35.3632621, 149.1652374, 584.0)),
        (["--origin", "-.5,-3"], (-0.5, -3.0, 0.0)),
        (["--origin", "47.4,-122.3", "--quiet"], (47.4, -122.3, 0.0)),
    ],
)
def test_a_southern_or_western_origin_with_a_space(scenario_file, argv, origin):
    """As `avoidd replay --origin` reads it (#15 item 2): the value after the option, negative or not."""
    args = parse_args([str(scenario_file), *argv])
    emu, _ = make_emulator(args)
    assert (emu.origin.lat_deg, emu.origin.lon_deg, emu.origin.alt_m) == origin


def test_every_negative_number_is_a_value(scenario_file, capsys):
    """An option's value that starts with a minus sign is its value (then checked), never taken for an option."""
    args = parse_args([str(scenario_file), "--start-s", "-1e-3", "--delay-s", "-.5", "--replay-sysid", "-1"])
    assert (args.start_s, args.delay_s, args.replay_sysid) == (-1e-3, -0.5, -1)
    assert main([str(scenario_file), "--delay-s", "-2e-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--delay-s: must be a non-negative number" in err
