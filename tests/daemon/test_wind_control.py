"""The controller's wind, without I/O: the limits derived for the wind flown, eps following it, an infeasible wind
refused aloud while the last feasible limits are kept for a vehicle already commanded."""

from __future__ import annotations

import logging
from dataclasses import replace

import pytest

from avoidd.daemon.config import parse_config
from avoidd.daemon.protocol import WindEstimate
from avoidd.daemon.wind_control import WindControl
from avoidd.wind import derive
from avoidd.wind.model import Wind

CFG = parse_config(
    {
        "connection": "udpin:127.0.0.1:0",
        "autopilot": {"type": "plane"},
        "vehicle": {"speed_m_s": 20.0, "max_turn_rate_rad_s": 0.3, "delay_s": 0.1},
        "target": [1000, 0],
        "wind": {"source": "autopilot", "gust_m_s": 2.0},
    }
)


def east(speed: float) -> WindEstimate:
    return WindEstimate(speed, 0.0, float("nan"), "WIND")


def test_limits_follow_the_wind_flown_and_eps_follows_it_when_auto() -> None:
    air = CFG.limits()
    wc = WindControl(CFG, air)
    assert wc.limits is None and wc.refusal == "no wind estimate from the autopilot yet"
    assert wc.supervisor_limits(air) == (air, None)  # the airframe's until a wind is known (engagement refused)
    assert wc.update(0.0, east(8.0), 0.0, air) is True
    want = derive(air, Wind(8.0, 0.0, 2.0, 2.0, 1.5))
    track, margins = wc.supervisor_limits(air)
    assert track == want.track and margins == want.margins and wc.refusal == ""
    assert air.step_s == pytest.approx(0.04)  # a plane ticks at 25 Hz by default (docs/fixed_wing.md, section 5)
    assert track.tolerance_m == pytest.approx((0.1 + 7 * 0.04) * (20.0 + 8.0 + 1.5 + 2.0))  # auto: eps_w
    # The conformance watch widens the airframe's eps by 2 m: the wind's eps grows by the same 2 m.
    wider = replace(air, tolerance_m=air.tolerance_m + 2.0)
    assert wc.supervisor_limits(wider)[0].tolerance_m == pytest.approx(track.tolerance_m + 2.0)


def test_an_infeasible_wind_is_refused_and_the_last_limits_kept(caplog: pytest.LogCaptureFixture) -> None:
    air = CFG.limits()
    wc = WindControl(CFG, air)
    wc.update(0.0, east(8.0), 0.0, air)
    kept = wc.limits
    with caplog.at_level(logging.INFO, "avoidd.wind"):
        assert wc.update(0.2, east(19.0), 0.2, air) is False  # W_max 22.5 m/s > U: nothing to rebuild to
        assert wc.refusal.startswith("no avoidance maneuver is feasible in wind 19.0 m/s")
        assert wc.limits is kept
        # Back to the wind the supervisor still flies: engageable again, nothing to rebuild.
        assert wc.update(0.4, east(8.0), 0.4, air) is False
    assert wc.refusal == "" and wc.limits == kept and "a maneuver is feasible again" in caplog.text
    (err,) = [r for r in caplog.records if r.levelno == logging.ERROR]
    assert "refusing to engage; flying on with the last feasible limits (R_w" in err.getMessage()


def test_the_timing_margin_follows_the_wind_flown() -> None:
    """docs/timing.md: the timing margin m_p = 2 (U + W_max) dt_max in wind (the track's centre moves at the ground
    speed); a wind that arrives after the controller was built (source autopilot) rebuilds it, not only the
    limits."""
    from avoidd.daemon.control import Controller
    from avoidd.daemon.timing import prediction_margin_m
    from avoidd.world import KnownWorld

    c = Controller(CFG, KnownWorld(()), CFG.limits())
    assert c.supervisor.prediction_margin_m == pytest.approx(prediction_margin_m(20.0, CFG.tick_s))  # no wind yet
    assert c.wind is not None and c.wind.update(0.0, east(8.0), 0.0, c.limits)
    c._rebuild(c.limits)  # as the tick does when the wind changed
    _, margins = c.wind.supervisor_limits(c.limits)
    assert margins is not None and margins.ground_speed_max_m_s > 28.0
    want = prediction_margin_m(20.0, CFG.tick_s, margins)
    assert want == pytest.approx(2.0 * margins.ground_speed_max_m_s * (0.004 + 0.25 * CFG.tick_s))
    assert c.supervisor.prediction_margin_m == pytest.approx(want)
