"""`avoidd replay` in wind: the SITL plane log's WIND (5 Hz) flown as the daemon would fly it, said in summary.json;
a log without WIND replayed in calm air, and said so too."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from avoidd.cli import main
from avoidd.files.tlog import TlogStats, encode_record, read_tlog
from avoidd.offline.replay import load_world, replay
from tests.sim_bridge.sitl_replay import HOME, PLANE_LOG, SITL, SITL_MISSING

if SITL_MISSING and os.environ.get("CI"):
    raise RuntimeError(f"CI: the SITL logs are missing (looked in {SITL})")
pytestmark = pytest.mark.skipif(SITL_MISSING, reason="the SITL logs (../shared/data/sitl) are not here")

# The plane flies north from home; a mast on its way, 2.3 km out, on the track.
FIELD = """
name: sitl plane field
vehicle: {speed_m_s: 22.0, max_turn_rate_rad_s: 0.4, delay_s: 0.2, step_s: 0.1}
start: [0.0, 0.0, 1.5708]
target: [0.0, 5000.0]
obstacles:
  - {type: circle, center: [-200.0, 2330.0], radius: 40.0}
"""


@pytest.fixture(scope="module")
def plane_log() -> bytes:
    return (SITL / f"{PLANE_LOG}.tlog").read_bytes()


@pytest.fixture
def field(tmp_path: Path) -> Path:
    p = tmp_path / "field.yaml"
    p.write_text(FIELD)
    return p


def without_wind(data: bytes) -> bytes:
    """The same log with its WIND messages taken out."""
    out = bytearray()
    for r in read_tlog(data, TlogStats()):
        if r.msg.get_type() != "WIND":
            out += encode_record(r.raw_t_us, r.msg.get_msgbuf())
    return bytes(out)


def test_the_sitl_plane_log_is_replayed_in_its_logged_wind(plane_log: bytes, field: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    code = main(["replay", str(SITL / f"{PLANE_LOG}.tlog"), "--world", str(field), "--out", str(out),
                 f"--origin={HOME.lat_deg},{HOME.lon_deg}", "--quiet", "--no-plot"])  # fmt: skip
    assert code == 0
    s = json.loads((out / "summary.json").read_text())
    w = s["wind"]
    assert w["source"] == "WIND (the autopilot's estimate)" and w["messages"] == 1390 and w["refused_messages"] == 0
    assert 0.5 < w["max_estimate_m_s"] < 1.6  # the README: the estimate stayed below 1.5 m/s (SIM_WIND_SPD 0)
    first = w["flown"][0]
    assert first["why"] == "the autopilot's estimate (WIND)" and first["wind"].startswith("wind 0.0 m/s")
    rc = 22.0 / 0.4
    assert all(f["turn_radius_m"] > rc for f in w["flown"])  # each wind's ground circle, larger than r_c
    assert w["winds_flown"] == len(w["flown"]) >= 2  # the estimate wandered past the hysteresis, and said why
    assert all("moved" in f["why"] for f in w["flown"][1:])
    assert w["ticks_without_a_usable_wind"] == 0 and w["ticks_with_no_feasible_maneuver"] == 0
    assert any(t["to"] == "fail_left" for t in s["transitions"])  # the mast made the right maneuver fail


def test_the_same_log_without_wind_is_replayed_in_calm_air(plane_log: bytes, field: Path) -> None:
    world = load_world(str(field))
    windy = replay(plane_log, world, origin=HOME)
    calm = replay(without_wind(plane_log), world, origin=HOME)
    assert calm.summary()["wind"] == {"source": "none: the log has no WIND or WIND_COV; replayed in calm air"}
    assert windy.wind.active and not calm.wind.active
    # The same ticks; in wind the maneuvers are the wind's larger ground circles, so the mast is a risk sooner.
    assert windy.ticks == calm.ticks and windy.positions_used == calm.positions_used
    first = [next(t["t_s"] for t in r.transitions if t["to"] == "test") for r in (windy, calm)]
    assert first[0] < first[1] - 1.0


def test_a_scenario_wind_gives_the_replay_its_gusts_and_a_fallback(plane_log: bytes, tmp_path: Path) -> None:
    p = tmp_path / "gusty.yaml"
    p.write_text(FIELD + "wind: {speed_m_s: 0.0, from_deg: 0.0, gust_m_s: 3.0, uncertainty_m_s: 2.0}\n")
    res = replay(plane_log, load_world(str(p)), origin=HOME)
    flown = res.summary()["wind"]["flown"]
    assert "gusts 3.0 m/s" in flown[0]["wind"] and flown[0]["max_wind_m_s"] >= 3.0 + 2.0
