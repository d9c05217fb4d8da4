"""The daemon's wind source: the estimate followed with hysteresis, stale and NaN messages refused aloud, fallback."""

from __future__ import annotations

import logging
import math

import pytest

from avoidd.daemon.config import WindConfig
from avoidd.daemon.protocol import WindEstimate
from avoidd.daemon.wind_source import WindSource, WindState, transitions, wind_streams
from avoidd.wind.model import Wind

FALLBACK = Wind.from_meteorological(0.0, 0.0, 2.0, 2.0, 9.0)  # "any wind up to 9 m/s", with gusts
CFG = WindConfig(source="autopilot", gust_m_s=2.0, estimate_uncertainty_m_s=1.0, hysteresis_m_s=0.5, stale_s=2.0)


def est(east: float, north: float, var: float = math.nan, problem: str = "") -> WindEstimate:
    return WindEstimate(east, north, var, "WIND", problem)


def test_the_table_has_a_row_for_every_state_and_event() -> None:
    for stale_target in (WindState.FALLBACK, WindState.REFUSING):
        table = transitions(stale_target)
        assert set(table) == set(WindState)
        assert all(set(row) == {"fresh", "stale"} for row in table.values())
        assert table[WindState.ESTIMATE]["stale"] is stale_target
        assert all(table[s]["fresh"] is WindState.ESTIMATE for s in (WindState.FALLBACK, WindState.REFUSING))


def test_configured_wind_is_flown_once_and_never_refused() -> None:
    w = Wind.from_meteorological(8.0, 270.0, 2.0)
    src = WindSource(WindConfig(source="configured", configured=w))
    assert src.state is WindState.CONFIGURED and src.flown == w and src.refusal == ""
    assert src.update(0.0, None, None) is True  # the first call says: build around it
    assert src.update(100.0, est(30.0, 0.0), 99.0) is False  # an autopilot's message changes nothing
    assert src.flown == w


def test_estimate_is_followed_with_hysteresis(caplog: pytest.LogCaptureFixture) -> None:
    src = WindSource(CFG)
    assert src.state is WindState.REFUSING and src.flown is None
    assert src.update(0.0, est(8.0, 0.0), 0.0) is True
    w = src.flown
    assert src.state is WindState.ESTIMATE and w is not None
    assert (w.east_m_s, w.north_m_s, w.gust_m_s, w.uncertainty_m_s) == (8.0, 0.0, 2.0, 1.5)  # delta_b = d + h
    # Within the hysteresis: the bound flown still covers the truth, nothing is rebuilt.
    assert src.update(0.5, est(8.4, 0.2), 0.5) is False and src.flown is w
    # Past it: rebuilt around the new estimate, and the reason names the numbers.
    with caplog.at_level(logging.INFO, "avoidd.wind"):
        assert src.update(1.0, est(8.0, 0.6), 1.0) is True
    assert src.flown is not None and src.flown.north_m_s == 0.6
    assert "moved 0.60 m/s" in src.reason and "hysteresis 0.5" in src.reason


def test_wind_cov_variance_raises_the_bound() -> None:
    src = WindSource(CFG)
    src.update(0.0, WindEstimate(3.0, 4.0, 1.0, "WIND_COV"), 0.0)  # sigma 1 m/s: 3 sigma beats the configured 1
    assert src.flown is not None and src.flown.uncertainty_m_s == pytest.approx(3.0 + 0.5)
    # The variance shrinking by more than the hysteresis lets the bound shrink too.
    assert src.update(0.1, WindEstimate(3.0, 4.0, 0.01, "WIND_COV"), 0.1) is True
    assert src.flown.uncertainty_m_s == pytest.approx(1.0 + 0.5)


@pytest.mark.parametrize("configured", [FALLBACK, None], ids=["fallback", "no-fallback"])
def test_stale_estimate_falls_back_or_refuses(configured: Wind | None, caplog: pytest.LogCaptureFixture) -> None:
    src = WindSource(WindConfig("autopilot", configured, 2.0, 2.0, 1.0, 0.5, 2.0))
    src.update(0.0, est(8.0, 0.0), 0.0)
    estimate = src.flown
    with caplog.at_level(logging.WARNING, "avoidd.wind"):
        assert src.update(2.0, None, None) is False  # 2.0 s old: still fresh
        changed = src.update(2.5, None, None)
    assert "no usable estimate from the autopilot (the last usable one 2.5 s old)" in caplog.text
    if configured is not None:
        assert changed and src.state is WindState.FALLBACK and src.flown == configured and src.refusal == ""
    else:  # never calm air: engagement refused, the last wind kept for a vehicle already commanded
        assert not changed and src.state is WindState.REFUSING and src.flown is estimate
        assert "stale" in src.refusal
    assert src.update(3.0, est(7.0, 0.0), 3.0) is True  # a fresh estimate again: rebuilt around it
    assert src.state is WindState.ESTIMATE and src.flown is not None and src.flown.east_m_s == 7.0


def test_nan_and_absurd_messages_are_refused_aloud_and_do_not_refresh(caplog: pytest.LogCaptureFixture) -> None:
    src = WindSource(CFG)
    with caplog.at_level(logging.WARNING, "avoidd.wind"):
        src.update(0.0, est(math.nan, math.nan, problem="speed or direction not finite"), 0.0)
    assert src.state is WindState.REFUSING and src.flown is None  # never taken as calm air
    assert src.refusal == "no wind estimate from the autopilot yet"
    assert "WIND refused: speed or direction not finite" in caplog.text
    src.update(0.5, est(8.0, 0.0), 0.5)
    for k in range(20):  # a run of bad ones: logged once in BAD_REPORT_S, counted, the estimate ages
        src.update(1.0 + 0.1 * k, est(math.nan, 0.0, problem="speed or direction not finite"), 1.0 + 0.1 * k)
    assert src.refused_messages == 21 and caplog.text.count("refused") == 1
    src.update(2.6, None, None)
    assert src.state is WindState.REFUSING


def test_wind_streams_ask_the_autopilot_for_its_own_message() -> None:
    assert wind_streams(CFG, "ardupilot") == ((168, 5.0),)
    assert wind_streams(CFG, "px4") == ((231, 5.0),)
    assert wind_streams(WindConfig(source="configured", configured=FALLBACK), "ardupilot") == ()
    assert wind_streams(None, "ardupilot") == ()
