"""The scenario's `wind:` block (docs/wind.md, section 10): its keys, its convention, and one-line errors."""

from __future__ import annotations

import copy
import csv
import json
import math
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from avoidd.cli import main
from avoidd.errors import ScenarioError
from avoidd.files.scenario import load_scenario, parse_scenario
from tests.common import EXAMPLES

WINDY = yaml.safe_load((EXAMPLES / "wind_02_polygon.yaml").read_text())


def with_wind(**wind: object) -> dict:
    doc = copy.deepcopy(WINDY)
    doc["wind"] = {**doc["wind"], **wind}
    for k, v in wind.items():
        if v is None:
            del doc["wind"][k]
    return doc


def test_the_windy_example_loads_with_the_winds_limits() -> None:
    sc = parse_scenario(WINDY, "w.yaml")
    assert sc.wind is not None
    assert (sc.wind.east_m_s, sc.wind.north_m_s) == pytest.approx((8.0, 0.0))  # from 270: blowing east
    wl = sc.wind_limits
    assert wl is not None
    assert wl.wind.max_speed_m_s == pytest.approx(10.0)
    assert wl.turn_radius_m == pytest.approx(30.0**2 / (20.0 * (0.3 - 1.0 / math.sqrt(20.0**2 - 10.0**2))))
    assert sc.limits.tolerance_m == pytest.approx((0.1 + 7 * 0.02) * 30.0)  # auto: (T_d + 7 tau)(U + W_max)
    assert sc.track_limits.turn_radius_m == pytest.approx(wl.turn_radius_m)
    assert sc.world().cell_m == pytest.approx(2.0 * wl.turn_radius_m)


def test_calm_scenarios_are_unchanged_and_have_no_wind() -> None:
    sc = load_scenario(EXAMPLES / "fig7_01_wall.yaml")
    assert sc.wind is None and sc.wind_limits is None and sc.track_limits is sc.limits


BAD = [
    ("at the airspeed", with_wind(speed_m_s=20.0, gust_m_s=0.0), r"wind.speed_m_s: .* at or above the airspeed"),
    ("above it", with_wind(speed_m_s=30.0), r"wind.speed_m_s: .* at or above the airspeed .*vehicle.speed_m_s"),
    ("with its gusts", with_wind(speed_m_s=18.5, gust_m_s=1.5), r"wind.speed_m_s: .* 20 m/s, is at or above"),
    ("negative", with_wind(speed_m_s=-1.0), r"wind.speed_m_s: must not be negative"),
    ("direction 360", with_wind(from_deg=360.0), r"wind.from_deg: must be the direction the wind blows from"),
    ("direction negative", with_wind(from_deg=-10.0), r"wind.from_deg: .*clockwise from north, in \[0, 360\)"),
    ("nan speed", with_wind(speed_m_s=math.nan), r"wind.speed_m_s: must be a finite number"),
    ("nan direction", with_wind(from_deg=math.nan), r"wind.from_deg: must be a finite number"),
    ("text", with_wind(gust_m_s="strong"), r"wind.gust_m_s: must be a finite number"),
    ("missing direction", with_wind(from_deg=None), r"wind.from_deg: is required \(from_deg: the direction"),
    ("unknown key", with_wind(direction_deg=10.0), r"wind.direction_deg: unknown key"),
    ("not a mapping", {**WINDY, "wind": 8.0}, r"wind: must be a mapping"),
    ("zero rise", with_wind(gust_rise_s=0.0), r"wind.gust_rise_s: must be positive"),
    ("bad seed", with_wind(seed=-3), r"wind.seed: must be a non-negative integer"),
    ("gusts too fast", with_wind(gust_m_s=2.0, gust_rise_s=0.2), r"wind.gust_m_s: .* no maneuver is feasible"),
    (
        "tolerance too small for the wind",
        {**WINDY, "vehicle": {**WINDY["vehicle"], "tolerance_m": 0.25}},
        r"vehicle.tolerance_m: must exceed half the ground flown in one step in this wind",
    ),
    (
        "separation in wind",
        {**WINDY, "obstacles": [*WINDY["obstacles"], {"type": "circle", "center": [1300.0, 450.0], "radius": 50.0}]},
        r"theorem 3 in this wind needs at least 2 \(R_w \+ eps \+ M_max\) = [0-9.]+ m .* in wind 8.0 m/s from 270",
    ),
    (
        "start maneuver in wind",
        {**WINDY, "start": [700.0, 0.0, 0.0]},
        r"start: the (left|right) avoidance maneuver .* R_w \+ eps \+ M_max in wind 8.0 m/s from 270",
    ),
]


@pytest.mark.parametrize(("name", "doc", "pattern"), BAD, ids=[b[0] for b in BAD])
def test_bad_winds_name_the_file_and_the_field(name: str, doc: dict, pattern: str) -> None:
    with pytest.raises(ScenarioError, match=pattern) as err:
        parse_scenario(doc, "bad.yaml")
    assert str(err.value).startswith("bad.yaml: ")
    assert "\n" not in str(err.value)


def test_a_world_valid_in_calm_air_can_be_refused_in_wind() -> None:
    calm = copy.deepcopy(WINDY)
    del calm["wind"]
    calm["obstacles"] = [*calm["obstacles"], {"type": "circle", "center": [1300.0, 450.0], "radius": 50.0}]
    parse_scenario(calm, "calm.yaml")  # 2 (r_c + eps) is enough for these two
    with pytest.raises(ScenarioError, match="theorem 3 in this wind"):
        parse_scenario({**calm, "wind": WINDY["wind"]}, "windy.yaml")


def test_cli_in_wind_writes_the_ground_track_with_the_wind_columns(tmp_path: Path) -> None:
    out = tmp_path / "out"
    assert main(["simulate", str(EXAMPLES / "wind_02_polygon.yaml"), "--out", str(out)]) == 0
    rows = list(csv.reader((out / "trajectory.csv").open()))
    assert rows[0] == [
        "t_s", "x_east_m", "y_north_m", "theta_ccw_rad", "supervisor_mode", "omega_cmd_ccw_rad_s",
        "course_ccw_rad", "wind_east_m_s", "wind_north_m_s", "heading_rate_abs_rad_s",
    ]  # fmt: skip
    first = rows[1]
    assert float(first[7]) == pytest.approx(8.0) and float(first[8]) == pytest.approx(0.0)
    summary = json.loads((out / "summary.json").read_text())
    w = summary["wind"]
    assert w["wind"] == "wind 8.0 m/s from 270 deg, gusts 2.0 m/s"
    assert w["max_heading_rate_needed_rad_s"] <= w["max_turn_rate_rad_s"]
    assert w["max_wind_seen_m_s"] <= w["max_wind_m_s"] + 1e-9
    assert (out / "plot.png").stat().st_size > 10_000


def test_cli_bad_wind_is_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(with_wind(speed_m_s=25.0)))
    assert main(["simulate", str(p), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "Traceback" not in err
    assert f"{p}: wind.speed_m_s:" in err and "at or above the airspeed" in err


_values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**6), 10**6),
    st.text(max_size=5),
    st.none(),
    st.booleans(),
    st.lists(st.floats(), max_size=2),
)


@settings(max_examples=200, deadline=None)
@given(
    st.dictionaries(
        st.sampled_from(["speed_m_s", "from_deg", "gust_m_s", "gust_rise_s", "uncertainty_m_s", "seed", "colour"]),
        _values,
        max_size=7,
    )
)
def test_any_wind_block_loads_or_is_one_line(wind: dict) -> None:
    try:
        sc = parse_scenario({**WINDY, "wind": wind}, "fuzz.yaml")
    except ScenarioError as e:
        assert str(e).startswith("fuzz.yaml: ") and "\n" not in str(e)
        return
    assert sc.wind is not None and sc.wind.max_speed_m_s < sc.limits.speed_m_s
