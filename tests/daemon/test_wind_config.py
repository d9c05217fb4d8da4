"""The daemon's ``wind:`` section: what is accepted, one line naming the key for what is not, a windy world refused
without it, and a wind no maneuver can hold refused at load."""

from __future__ import annotations

from pathlib import Path

import pytest

from avoidd.daemon.config import WindConfig, parse_config
from avoidd.errors import InputError
from tests.common import ROOT

PLANE = {
    "connection": "udpin:127.0.0.1:14550",
    "autopilot": {"type": "plane"},
    "vehicle": {"speed_m_s": 20.0, "max_turn_rate_rad_s": 0.3, "delay_s": 0.1},
    "target": [1000, 0],
}


def test_autopilot_source_by_default_and_its_defaults() -> None:
    cfg = parse_config({**PLANE, "wind": {"gust_m_s": 2.0}})
    assert cfg.wind == WindConfig("autopilot", None, 2.0, 2.0, 1.0, 0.5, 2.0)


def test_configured_wind_uses_the_scenario_keys() -> None:
    cfg = parse_config({**PLANE, "wind": {"source": "configured", "speed_m_s": 8, "from_deg": 270, "gust_m_s": 2}})
    assert cfg.wind is not None and cfg.wind.configured is not None
    w = cfg.wind.configured
    assert (round(w.east_m_s, 9), round(w.north_m_s, 9), w.gust_m_s) == (8.0, 0.0, 2.0)  # from 270: blowing east


@pytest.mark.parametrize(
    ("wind", "where", "problem"),
    [
        ({"source": "configured", "speed_m_s": 5.0}, "wind.from_deg", "is required for source: configured"),
        ({"speed_m_s": 5.0}, "wind.from_deg", "is required with wind.speed_m_s"),
        ({"source": "mast"}, "wind.source", "must be one of autopilot, configured"),
        ({"speed_m_s": -1.0, "from_deg": 0.0}, "wind.speed_m_s", "must be at least 0"),
        ({"speed_m_s": 1.0, "from_deg": 360.0}, "wind.from_deg", "in [0, 360)"),
        ({"stale_s": 0.0}, "wind.stale_s", "must be positive"),
        ({"gust_m_s": float("nan")}, "wind.gust_m_s", "must be a finite number"),
        ({"colour": "red"}, "wind.colour", "unknown key"),
        (
            {"source": "configured", "speed_m_s": 19.0, "from_deg": 0.0, "gust_m_s": 2.0},
            "wind.speed_m_s",
            "at or above",
        ),
        ({"gust_m_s": 12.0, "gust_rise_s": 0.1, "speed_m_s": 0.0, "from_deg": 0.0}, "wind.gust_m_s", "no maneuver"),
    ],
)
def test_bad_wind_is_one_line_naming_the_key(wind: dict[str, object], where: str, problem: str) -> None:
    with pytest.raises(InputError) as e:
        parse_config({**PLANE, "wind": wind})
    assert str(e.value).startswith(f"<config>: {where}: ") and problem in str(e.value), str(e.value)
    assert "\n" not in str(e.value)


def test_a_windy_scenario_needs_a_wind_section(tmp_path: Path) -> None:
    doc = {"connection": "udpin:127.0.0.1:0", "world": {"scenario": str(ROOT / "examples/wind_02_polygon.yaml")},
           "vehicle": "from_scenario", "autopilot": {"type": "plane"}}  # fmt: skip
    with pytest.raises(InputError, match=r"<config>: wind: is required: world.scenario .* flies in wind 8.0 m/s"):
        parse_config(doc)
    cfg = parse_config({**doc, "wind": {"source": "autopilot", "gust_m_s": 2.0}})
    assert cfg.wind is not None and cfg.scenario is not None and cfg.scenario.wind is not None


def test_configured_wind_keeps_theorem_3s_separation(tmp_path: Path) -> None:
    """Two obstacles far enough apart in calm air can be too close for the wind's larger maneuver: refused."""
    (tmp_path / "w.yaml").write_text(
        "vehicle: {speed_m_s: 20.0, max_turn_rate_rad_s: 0.3, delay_s: 0.1, step_s: 0.02}\nstart: [0, 0, 0]\n"
        "target: [2000, 0]\nobstacles:\n  - {type: circle, center: [1000, 300], radius: 20}\n"
        "  - {type: circle, center: [1000, -0.0], radius: 20}\n"
    )
    doc = {"connection": "udpin:127.0.0.1:0", "world": {"scenario": str(tmp_path / "w.yaml")},
           "vehicle": "from_scenario", "autopilot": {"type": "plane"}}  # fmt: skip
    parse_config(doc)  # 260 m apart: enough for 2 (r_c + eps) = 143 m
    with pytest.raises(InputError, match=r"obstacles\[0\]: is 260.0 m from .*obstacles\[1\]; theorem 3 in this wind"):
        parse_config({**doc, "wind": {"source": "configured", "speed_m_s": 8.0, "from_deg": 270.0, "gust_m_s": 2}})
