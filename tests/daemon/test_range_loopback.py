"""The daemon flies a partially known world with the emulator's lidar and nothing known from the scenario (#13).

Loopback on 127.0.0.1: sim-bridge's `LidarPublisher` ray-casts the scenario's obstacles into OBSTACLE_DISTANCE
(or ArduPilot's 8-sector DISTANCE_SENSOR) from component 158; the daemon is configured `world: {sensing: mavlink}`
with the vehicle and the target only. Arrival and the swept trajectory (the emulator's) are checked
independently against the real obstacles (tests/swept.py). Also: the frame convention end to end (a wall to the
right of the nose lands to the right in the core's frame), and the configuration's errors.
"""

from __future__ import annotations

import asyncio
import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from avoidd.daemon.config import parse_config
from avoidd.daemon.config.ranges import RangeSensingConfig
from avoidd.daemon.protocol import Attitude, Connection, Position, ScanReceived
from avoidd.daemon.range_feed import RangeFeed
from avoidd.errors import InputError
from avoidd.files.scenario import load_scenario, parse_scenario
from avoidd.offline.sim_run import lidar_world
from avoidd.supervisor import Mode
from avoidd.vehicle import VehicleState
from sim_bridge.lidar import LidarPublisher, lidar_of
from tests.loopback import base_config, fly
from tests.swept import assert_no_collision

WORLD = """
name: lidar_loopback
vehicle: {speed_m_s: 10.0, max_turn_rate_rad_s: 0.5, delay_s: 0.05, step_s: 0.05}
sensing: {model: ranges, sectors: 72, rate_hz: 10, range_m: 60.0, noise_m: 0.05, dropout: 0.02, latency_s: 0.05}
mission: point_and_go
start: [0.0, 0.0, 0.0]
target: [300.0, 10.0]
arrival_radius_m: 10.0
max_time_s: 60.0
obstacles:
  - {type: circle, center: [150.0, 0.0], radius: 30.0}
  - {type: polygon, points: [[220.0, 40.0], [260.0, 40.0], [260.0, 90.0], [220.0, 90.0]]}
"""


def scenario_file(tmp_path: Path) -> Path:
    p = tmp_path / "lidar_loopback.yaml"
    p.write_text(WORLD)
    return p


def test_the_daemon_flies_a_partially_known_world_with_the_emulators_lidar(tmp_path: Path) -> None:
    path = scenario_file(tmp_path)
    sc = load_scenario(path)
    config = {**base_config(), **lidar_world(sc, tick_s=0.05)}
    assert "scenario" not in config["world"]  # nothing known from the scenario file: the obstacles only in the emulator
    lidar = LidarPublisher(sc, lidar_of(sc, "obstacle_distance"), "obstacle_distance")
    f = asyncio.run(fly(path, config, speedup=8.0, emulator={"lidar": lidar}))
    feed = f.svc.sensing.feed  # type: ignore[union-attr]
    counts = feed.summary()
    rows = f.emu.trajectory
    assert f.reached, f"did not arrive: {counts}"
    clearance = assert_no_collision(sc, SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows]))
    assert clearance > 0.5 * sc.limits.tolerance_m
    # Late: only scans taken before the daemon's first pose (the emulator's lidar runs from its own t = 0).
    assert counts["applied"] >= 0.8 * rows[-1].time_s * 10.0 and counts.get("late", 0) <= 3, counts
    assert set(counts["bad"]) <= {"no_pose"}, counts
    assert lidar.sent > 0 and feed.mapping.grid.known_count() > 0
    # the dense lidar saw the circle on the line: the supervisor had to act on what it sensed
    assert any(m in (Mode.AVOID_LEFT, Mode.AVOID_RIGHT) for _, m in f.modes)


def test_the_daemon_ingests_ardupilot_style_proximity_over_loopback(tmp_path: Path) -> None:
    """8 single rays (DISTANCE_SENSOR, one time_boot_ms a scan) as ray sources: ingested, each ray's return known.

    No arrival or collision claim: single rays see nothing between them and assert no free area, so (A2) of
    docs/range_sensing.md fails and the supervisor avoids only what the rays hit (best effort; measured there).
    """
    path = scenario_file(tmp_path)
    sc = load_scenario(path)
    config = {**base_config(), **lidar_world(sc, tick_s=0.05)}
    config["world"]["sources"] = {"proximity": {"component": 158, "telemetry_clock": True}}  # beam: ray (default)
    config["world"]["allow_short_range"] = True
    lidar = LidarPublisher(sc, lidar_of(sc, "distance_sensor"), "distance_sensor")
    f = asyncio.run(fly(path, config, speedup=8.0, emulator={"lidar": lidar}, max_s=12.0))
    feed = f.svc.sensing.feed  # type: ignore[union-attr]
    counts = feed.summary()
    assert counts["applied"] >= 0.8 * f.emu.now_s() * 10.0 and set(counts["bad"]) <= {"no_pose"}, counts
    assert feed.mapping.sources["1:158 distance_sensor"].beam.value == "ray"
    g = feed.mapping.grid
    assert g is not None and g.known_count() > 0  # the nose ray met the circle ahead within 12 s


def test_a_wall_to_the_right_of_the_nose_lands_to_the_right() -> None:
    """The emulator's encoding and the daemon's decoding together: frames converted once, each its own way."""
    sc = parse_scenario(
        {**_doc(), "obstacles": [{"type": "polygon", "points": [[50, -40], [52, -40], [52, 40], [50, 40]]}]}
    )
    for fmt in ("obstacle_distance", "distance_sensor"):
        pub = LidarPublisher(sc, lidar_of(sc, fmt).__class__(**{**lidar_of(sc, fmt).__dict__, "dropout": 0.0}), fmt)
        north = VehicleState(0.0, 0.0, math.pi / 2)  # heading north: east (+x) is to the right of the nose
        for k in range(3):
            pub.observe(0.1 * k, north)
        conn = Connection(autopilot_sysid=1, autopilot_compid=1)
        scans = [ev for frame in pub.poll(1.0) for ev in conn.receive_data(frame) if isinstance(ev, ScanReceived)]
        assert scans and all(s.scan.frame.value == "body" for s in scans)
        feed = RangeFeed(RangeSensingConfig(range_m=60.0), "local")
        feed.start(sc.limits)
        feed.on_event(Attitude(math.pi / 2, 0.0, 0.0, 0.0, 0), 0.0)
        for t_ms in (0, 100, 200, 300):
            feed.on_event(Attitude(math.pi / 2, 0.0, 0.0, 0.0, t_ms), t_ms / 1000)
            feed.on_event(Position(0.0, 0.0, 0.0, 0.0, t_ms, "local"), t_ms / 1000)
        for s in scans:
            feed.on_event(s, 0.3)
        feed.drain()
        g = feed.mapping.grid
        rows, cols = np.nonzero(g.known)  # [j - j0, i - i0]: rows north, columns east
        xs = (g.i0 + cols + 0.5) * g.cell_m
        assert feed.applied == len(scans) and len(xs) > 0
        # Every known cell to the east (a sector's shadow starts at its least distance over its whole width,
        # so a little short of the wall where the sector meets it obliquely); a sign error would put it west.
        assert xs.min() > 40.0 and float(np.mean(xs)) > 48.0, fmt


def _doc() -> dict[str, object]:
    return {
        "name": "wall_right",
        "vehicle": {"speed_m_s": 10.0, "max_turn_rate_rad_s": 0.5, "delay_s": 0.05, "step_s": 0.05},
        "sensing": {"model": "ranges", "range_m": 60.0, "noise_m": 0.05, "latency_s": 0.05},
        "start": [0.0, 0.0, 90.0],
        "target": [0.0, 300.0],
    }


def mavlink_doc(**world: object) -> dict[str, object]:
    return {
        "connection": "udpin:127.0.0.1:0",
        "vehicle": {"speed_m_s": 10.0, "max_turn_rate_rad_s": 0.5, "delay_s": 0.05},
        "target": [300.0, 0.0],
        "world": {"sensing": "mavlink", "range_m": 60.0, **world},
    }


@pytest.mark.parametrize(
    ("world", "key"),
    [
        ({"range_m": 20.0}, "world.range_m"),  # under (R1): refused
        ({"sources": {"l": {"beam": "sector"}}}, "world.sources.l.component"),
        ({"sources": {"l": {"component": 158, "beam": "cone"}}}, "world.sources.l.beam"),
        ({"sources": {"l": {"component": 158, "range_error_m": -1}}}, "world.sources.l.range_error_m"),
        ({"sources": {"a": {"component": 158}, "b": {"component": 158}}}, "world.sources.b.component"),
        ({"scenario": "x.yaml"}, "world.scenario"),
        ({"fence": True}, "world.fence"),
        ({"colour": "red"}, "world.colour"),
    ],
)
def test_bad_mavlink_sensing_is_one_line_naming_the_key(world: dict[str, object], key: str) -> None:
    with pytest.raises(InputError) as e:
        parse_config(mavlink_doc(**world), "avoidd.yaml")
    assert f"avoidd.yaml: {key}" in str(e.value) and "\n" not in str(e.value)


def test_a_short_range_flies_with_a_warning_when_allowed(caplog: pytest.LogCaptureFixture) -> None:
    cfg = parse_config(mavlink_doc(range_m=20.0, allow_short_range=True), "avoidd.yaml")
    assert cfg.world.ranges is not None and cfg.world.ranges.range_m == 20.0
    assert "flying without the guarantee" in caplog.text


def test_no_scan_is_an_error_never_a_fall_back(tmp_path: Path) -> None:
    """world: {sensing: mavlink} and a vehicle that publishes no range message: the daemon stops, saying why."""
    path = scenario_file(tmp_path)
    config = {**base_config(), **lidar_world(load_scenario(path), tick_s=0.05)}
    with pytest.raises(BaseExceptionGroup) as e:
        asyncio.run(fly(path, config, speedup=8.0, max_s=20.0))  # no lidar on the emulator
    (err,) = e.value.exceptions
    assert "no range scan was applied within 10 s" in str(err) and "from system 1" in str(err)


def test_check_config_names_the_range_sensors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import yaml

    from avoidd.cli import main

    p = tmp_path / "avoidd.yaml"
    p.write_text(yaml.safe_dump(mavlink_doc(sources={"lidar": {"component": 158, "beam": "sector"}})))
    p.chmod(0o600)
    assert main(["check-config", str(p)]) == 0
    assert "world: range sensors over MAVLink (range 60 m, 1 source(s))" in capsys.readouterr().out


def test_scans_that_stop_are_said_to_the_log_and_the_ground_station(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    path = scenario_file(tmp_path)
    sc = load_scenario(path)
    config = {**base_config(), **lidar_world(sc, tick_s=0.05)}
    said: list[str] = []

    async def unplug(flight: Any) -> None:
        while flight.emu.now_s() < 4.0:
            await asyncio.sleep(0.01)
        flight.emu.lidar = None  # the lidar's cable out, mid-flight
        flight.svc.sensing.say = lambda s: said.append(s.text)
        while not flight.svc.sensing.stale:
            await asyncio.sleep(0.01)

    lidar = LidarPublisher(sc, lidar_of(sc, "obstacle_distance"), "obstacle_distance")
    f = asyncio.run(fly(path, config, speedup=8.0, emulator={"lidar": lidar}, max_s=8.0, during=unplug))
    assert f.svc.sensing.stale  # type: ignore[union-attr]
    assert said and said[0].startswith("range scans stopped: none applied for 1.")
    assert "range scans stopped" in caplog.text and "knowledge frozen" in caplog.text
