"""The daemon in wind against the emulator over loopback MAVLink (127.0.0.1, a scaled clock): it reads the
autopilot's WIND (ArduPilot) or WIND_COV (PX4), flies the wind's limits and arrives with no collision (checked on
the emulator's own swept ground track), and refuses NaN and stale winds aloud, never flying them as calm air."""

from __future__ import annotations

import asyncio
import logging
import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from avoidd.daemon.engage import Phase
from avoidd.daemon.wind_source import WindState
from avoidd.files.scenario import load_scenario
from avoidd.wind import derive
from tests.loopback import Flight, base_config, fly
from tests.swept import assert_no_collision

WINDY = """
name: a circle in wind
vehicle: {speed_m_s: 20.0, max_turn_rate_rad_s: 0.3, delay_s: 0.1, step_s: 0.05}
wind: {speed_m_s: 6.0, from_deg: 270.0, gust_m_s: 1.5, seed: 3}
start: [0.0, 0.0, 0.0]
target: [1000.0, 30.0]
arrival_radius_m: 20.0
max_time_s: 120.0
obstacles:
  - {type: circle, center: [500.0, 0.0], radius: 60.0}
"""
SPEEDUP = 8.0


@pytest.fixture
def windy(tmp_path: Path) -> Path:
    p = tmp_path / "windy.yaml"
    p.write_text(WINDY)
    return p


def config(path: Path, flavour: str = "ardupilot", vtype: str = "plane", **wind: Any) -> dict[str, Any]:
    cfg = base_config(tick_hz=20.0)
    cfg["autopilot"] = {**cfg["autopilot"], "flavour": flavour, "type": vtype}
    cfg["world"] = {"scenario": str(path)}
    cfg["vehicle"] = "from_scenario"
    cfg["wind"] = {"source": "autopilot", "gust_m_s": 1.5, **wind}
    return cfg


def emulator(flavour: str = "ardupilot", vtype: str = "plane") -> dict[str, Any]:
    return {"autopilot": flavour, "vehicle_type": vtype, "mode": "guided"}


def at(t_s: float, change: Any) -> Any:
    """A `during` hook: `change(flight)` once the emulator's clock passes t_s."""

    async def hook(f: Flight) -> None:
        while f.emu.now_s() < t_s:
            await asyncio.sleep(0.005)
        change(f)

    return hook


@pytest.mark.parametrize(
    ("flavour", "vtype", "message"), [("ardupilot", "plane", "WIND"), ("px4", "copter", "WIND_COV")]
)
def test_the_daemon_reads_the_autopilots_wind_over_loopback(
    windy: Path, flavour: str, vtype: str, message: str
) -> None:
    sc = load_scenario(windy)
    f = asyncio.run(fly(windy, config(windy, flavour, vtype), speedup=SPEEDUP, emulator=emulator(flavour, vtype),
                        max_s=3.0))  # fmt: skip
    c = f.svc.controller
    assert c is not None and c.wind is not None
    src = c.wind.source
    assert src.state is WindState.ESTIMATE and src.estimate is not None and src.estimate.message == message
    assert (src.flown.east_m_s, src.flown.north_m_s) == pytest.approx(sc.wind.steady_m_s, abs=0.01)  # type: ignore[union-attr]
    # The supervisor flies the wind's ground circle: R_w of the estimate, its bound and the gusts.
    assert c.supervisor.limits.turn_radius_m == pytest.approx(derive(c.limits, src.flown).turn_radius_m)  # type: ignore[arg-type]
    assert c.supervisor.limits.turn_radius_m > 1.5 * sc.limits.turn_radius_m and c.supervisor.wind is not None
    # Asked for at 5 Hz and granted; the other autopilot's message is not the emulator's to send.
    other = "WIND_COV" if message == "WIND" else "WIND"
    assert f.emu.link.intervals_s[message] == pytest.approx(0.2) and f.emu.link.intervals_s[other] is None
    assert c.phase is Phase.COMMANDING


def test_a_windy_flight_over_mavlink_arrives_with_no_collision(windy: Path) -> None:
    sc = load_scenario(windy)
    f = asyncio.run(fly(windy, config(windy), speedup=SPEEDUP, emulator=emulator()))
    assert f.reached
    tr = f.emu.trajectory
    ground = SimpleNamespace(x=[r.x_m for r in tr], y=[r.y_m for r in tr])
    assert assert_no_collision(sc, ground) > 0.0  # the emulator's swept ground track, against the real circle
    assert any(m.value.startswith("avoid") for _, m in f.modes)  # it had to avoid the circle
    wind = [math.hypot(r.wind_east_m_s, r.wind_north_m_s) for r in tr[1:]]
    assert max(wind) <= sc.wind.max_speed_m_s + 1e-9 and max(wind) > sc.wind.speed_m_s  # type: ignore[union-attr]
    # The nose is not the track: in this crosswind-free start it is, after the turn it crabs.
    crab = [abs(math.remainder(r.heading_rad - r.course_rad, math.tau)) for r in tr[1:]]
    assert max(crab) > 0.1


def test_nan_wind_is_refused_and_never_flown_as_calm(windy: Path, caplog: pytest.LogCaptureFixture) -> None:
    def nan_wind(emu: Any) -> None:
        emu.vehicle.reported_wind = (math.nan, math.nan)

    with caplog.at_level(logging.INFO, "avoidd"):
        f = asyncio.run(fly(windy, config(windy), speedup=SPEEDUP, emulator=emulator(), prepare=nan_wind, max_s=3.0))
    c = f.svc.controller
    assert c is not None and c.wind is not None and c.wind.source.state is WindState.REFUSING
    assert c.wind.source.refused_messages >= 5
    assert "WIND refused: speed or direction not finite" in caplog.text
    assert "refusing to engage" in caplog.text
    assert c.phase is Phase.READY and f.emu.last_command_rad_s is None  # never commanded


def test_a_stale_wind_falls_back_to_the_configured_one(windy: Path, caplog: pytest.LogCaptureFixture) -> None:
    cfg = config(windy, speed_m_s=0.0, from_deg=0.0, uncertainty_m_s=7.5, stale_s=1.0)  # "any wind up to 7.5 m/s"

    def silence(f: Flight) -> None:
        f.emu.vehicle.reported_wind = (math.nan, math.nan)  # the estimator gives up

    with caplog.at_level(logging.INFO, "avoidd"):
        f = asyncio.run(fly(windy, cfg, speedup=SPEEDUP, emulator=emulator(), during=at(1.5, silence), max_s=4.0))
    c = f.svc.controller
    assert c is not None and c.wind is not None and c.wind.source.state is WindState.FALLBACK
    assert "no usable estimate from the autopilot (the last usable one 1." in caplog.text
    assert "flying the configured wind" in caplog.text
    assert c.wind.limits is not None and c.wind.limits.wind == cfg_wind(cfg)
    assert c.phase is Phase.COMMANDING  # it flies on, with the configured bound's limits


def cfg_wind(cfg: dict[str, Any]) -> Any:
    from avoidd.wind.model import Wind

    w = cfg["wind"]
    return Wind.from_meteorological(w["speed_m_s"], w["from_deg"], w["gust_m_s"], 2.0, w["uncertainty_m_s"])


def test_a_new_estimate_rebuilds_the_supervisor_and_says_so(windy: Path, caplog: pytest.LogCaptureFixture) -> None:
    def stronger(f: Flight) -> None:
        f.emu.vehicle.reported_wind = (9.0, 0.0)

    with caplog.at_level(logging.INFO, "avoidd.wind"):
        f = asyncio.run(fly(windy, config(windy), speedup=SPEEDUP, emulator=emulator(), during=at(1.0, stronger),
                            max_s=2.5))  # fmt: skip
    c = f.svc.controller
    assert c is not None and c.wind is not None and c.wind.source.flown is not None
    assert c.wind.source.flown.east_m_s == pytest.approx(9.0, abs=0.01)
    built = [r.getMessage() for r in caplog.records if "supervisor built for" in r.getMessage()]
    assert len(built) == 2 and "wind 9.0 m/s from 270 deg" in built[1] and "(were R_w" in built[1]
    assert "the estimate moved 3.00 m/s" in built[1]


def test_a_wind_no_maneuver_can_hold_is_refused_with_a_clear_message(
    windy: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """The autopilot reports 19 m/s for a 20 m/s airframe: with its gusts and bound that is above the airspeed."""

    def gale(emu: Any) -> None:
        emu.vehicle.reported_wind = (19.0, 0.0)

    with caplog.at_level(logging.INFO, "avoidd"):
        f = asyncio.run(fly(windy, config(windy), speedup=SPEEDUP, emulator=emulator(), prepare=gale, max_s=3.0))
    c = f.svc.controller
    assert c is not None and c.wind is not None
    assert c.wind.refusal.startswith("no avoidance maneuver is feasible in wind 19.0 m/s from 270 deg")
    errors = [r.getMessage() for r in caplog.records if r.levelno == logging.ERROR]
    assert any("no avoidance maneuver is feasible" in e and "refusing to engage" in e for e in errors), errors
    assert c.phase is Phase.READY and f.emu.last_command_rad_s is None  # never commanded
