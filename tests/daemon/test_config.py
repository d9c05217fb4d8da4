"""The daemon's configuration: what is accepted, and a one-line error naming the key for what is not."""

from __future__ import annotations

from pathlib import Path

import pytest

from avoidd.cli import main
from avoidd.daemon.config import load_config, parse_config
from avoidd.daemon.protocol import Autopilot, VehicleType
from avoidd.errors import InputError
from tests.common import ROOT

SCENARIO = """
name: one_circle
vehicle: {speed_m_s: 10.0, max_turn_rate_rad_s: 0.25, delay_s: 0.1, step_s: 0.05}
start: [0.0, 0.0, 0.0]
target: [600.0, 0.0]
arrival_radius_m: 20.0
obstacles:
  - {type: circle, center: [300.0, 0.0], radius: 50.0}
"""

BASE = {
    "connection": "udpin:127.0.0.1:14550",
    "vehicle": {"speed_m_s": 10.0, "max_turn_rate_rad_s": 0.25},
    "target": [1, 2],
}


def with_(**changes: object) -> dict[str, object]:
    d = dict(BASE)
    for k, v in changes.items():
        if v is None:
            d.pop(k, None)
        else:
            d[k] = v
    return d


def test_defaults() -> None:
    cfg = parse_config(BASE)
    assert cfg.autopilot.flavour is Autopilot.ARDUPILOT and cfg.autopilot.type is VehicleType.COPTER
    assert (cfg.autopilot.sysid, cfg.autopilot.compid) == (1, 1)
    assert cfg.rates.tick_hz == 50.0 and cfg.mission == "route" and cfg.origin is None  # #11: route by default
    lim = cfg.limits()
    assert lim.step_s == 0.02 and lim.tolerance_m == pytest.approx((0.0 + 7 * 0.02) * 10.0)


def test_plane_defaults_to_a_bank_angle() -> None:
    cfg = parse_config(with_(autopilot={"type": "plane"}))
    assert cfg.setpoint.profile == "bank_angle"


def test_scenario_world_gives_vehicle_and_target(tmp_path: Path) -> None:
    (tmp_path / "w.yaml").write_text(SCENARIO)
    (tmp_path / "d.yaml").write_text(
        "connection: udpout:127.0.0.1:14550\nworld: {scenario: w.yaml}\nvehicle: from_scenario\n"
        "origin: {lat_deg: 47.0, lon_deg: 8.0}\n"
    )
    cfg = load_config(tmp_path / "d.yaml")
    assert cfg.target == (600.0, 0.0) and cfg.vehicle is None
    assert cfg.limits().speed_m_s == 10.0 and cfg.origin == (47.0, 8.0, 0.0)


def test_from_autopilot_turn_rate_is_accepted_and_unknown_until_read() -> None:
    cfg = parse_config(with_(vehicle={"speed_m_s": 10.0, "max_turn_rate_rad_s": "from_autopilot"}))
    assert cfg.vehicle is not None and cfg.vehicle.max_turn_rate_rad_s is None
    assert cfg.limits(0.2).max_turn_rate_rad_s == 0.2
    with pytest.raises(InputError, match="from_autopilot"):
        cfg.limits()


@pytest.mark.parametrize(
    ("doc", "key", "words"),
    [
        (with_(connection=None), "connection", "is required"),
        (with_(connection="udp:localhost"), "connection", "KIND:HOST:PORT"),
        (with_(connection="udpout:127.0.0.1:0"), "connection", "port 0"),
        (with_(connection="tcp:host:99999"), "connection", "0..65535"),
        (with_(connection="/dev/ttyUSB0:1234"), "connection", "baud"),
        (with_(colour="red"), "colour", "unknown key"),
        (with_(autopilot={"flavour": "inav"}), "autopilot.flavour", "ardupilot, px4"),
        (with_(autopilot={"sysid": 0}), "autopilot.sysid", "1..255"),
        (with_(autopilot={"compid": 1.5}), "autopilot.compid", "integer"),
        (with_(autopilot={"kind": "px4"}), "autopilot.kind", "unknown key"),
        (with_(vehicle=None), "vehicle", "is required"),
        (with_(vehicle={"speed_m_s": -1, "max_turn_rate_rad_s": 0.2}), "vehicle.speed_m_s", "positive"),
        (with_(vehicle={"speed_m_s": 10}), "vehicle.max_turn_rate_rad_s", "is required"),
        (with_(vehicle={"speed_m_s": 10, "max_turn_rate_rad_s": "fast"}), "vehicle.max_turn_rate_rad_s", "number"),
        (
            with_(vehicle={"speed_m_s": 10, "max_turn_rate_rad_s": 0.2, "tolerance_m": 0.05}),
            "vehicle.tolerance_m",
            "half the distance",
        ),
        (with_(mission="loiter"), "mission", "point_and_go, route, autopilot"),
        (with_(target=None), "target", "is required"),
        (with_(target=[1, 2, 3]), "target", "x_east_m"),
        (with_(origin={"lat_deg": 95, "lon_deg": 0}), "origin.lat_deg", "-90..90"),
        (with_(origin={"lat_deg": 45}), "origin.lon_deg", "is required"),
        (with_(origin="somewhere"), "origin", "mapping"),
        (with_(rates={"tick_hz": 0}), "rates.tick_hz", "positive"),
        (with_(rates={"tick_hz": "fast"}), "rates.tick_hz", "number"),
        (with_(setpoint={"profile": "bank_angle"}), "setpoint.profile", "for planes"),
        (with_(setpoint={"frame": "ecef"}), "setpoint.frame", "body_ned"),
        (with_(setpoint={"backend": "mavsdk"}), "setpoint.backend", "px4"),
        (
            with_(setpoint={"backend": "mavsdk"}, autopilot={"flavour": "px4", "type": "plane"}),
            "setpoint.backend",
            "not for planes",
        ),
        (with_(setpoint={"mavsdk_address": "udpin:0.0.0.0:14541"}), "setpoint.mavsdk_address", "MAVSDK URL"),
        (with_(failsafe={"telemetry_timeout_s": -1}), "failsafe.telemetry_timeout_s", "positive"),
        (with_(failsafe={"heartbeat_s": 1}), "failsafe.heartbeat_s", "unknown key"),
        (with_(conformance={"on_departure": "ignore"}), "conformance.on_departure", "widen, refuse"),
        (with_(conformance={"close_rate_loop": "yes"}), "conformance.close_rate_loop", "true or false"),
        (with_(logging={"level": "loud"}), "logging.level", "debug"),
        (with_(world={"scenario": "nowhere.yaml"}), "nowhere.yaml", "no such file"),
        (with_(world={}), "world.scenario", "is required"),
        (with_(position_source="gps"), "position_source", "global, local"),
    ],
)
def test_bad_config_is_one_line_naming_the_key(doc: dict[str, object], key: str, words: str) -> None:
    with pytest.raises(InputError) as e:
        parse_config(doc, "daemon.yaml")
    msg = str(e.value)
    assert "\n" not in msg and key in msg and words in msg, msg


@pytest.mark.parametrize(
    ("text", "words"),
    [("", "is empty"), ("connection: [", "not valid YAML"), ("- 1\n- 2\n", "mapping"), (None, "no such file")],
)
def test_bad_files(tmp_path: Path, text: str | None, words: str) -> None:
    p = tmp_path / "d.yaml"
    if text is not None:
        p.write_text(text)
    with pytest.raises(InputError, match=words):
        load_config(p)


@pytest.mark.parametrize(
    "body",
    ["connection: udp:nowhere\n", "connection: udpin:127.0.0.1:0\nvehicle: {speed_m_s: 1}\n", "colour: red\n", "[1"],
)
def test_run_with_a_bad_config_exits_2_with_one_line(
    tmp_path: Path, body: str, capsys: pytest.CaptureFixture[str]
) -> None:
    p = tmp_path / "d.yaml"
    p.write_text(body)
    assert main(["run", "--config", str(p)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("avoidd: error: ") and "\n" not in err


def test_the_example_config_in_systemd_is_valid() -> None:
    p = ROOT / "systemd" / "avoidd.example.yaml"
    cfg = load_config(p)
    assert cfg.connection == "udpin:0.0.0.0:14550" and cfg.scenario is not None
