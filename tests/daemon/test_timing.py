"""The daemon's timing model without I/O (docs/timing.md): the margin, the send lead, the prediction, eps auto."""

from __future__ import annotations

from pathlib import Path

import pytest

from avoidd.daemon.config import parse_config
from avoidd.daemon.timing import SendLead, carried, prediction_margin_m, reissued, timing_allowance_s
from avoidd.vehicle import DelayLine, VehicleState, arc
from avoidd.world import KnownWorld
from tests.loopback import base_config

START = VehicleState(0.0, 0.0, 0.5)


def test_the_margin_is_two_u_times_the_allowance() -> None:
    assert timing_allowance_s(0.02) == pytest.approx(0.004 + 0.25 * 0.02)
    assert prediction_margin_m(300.0, 0.02) == pytest.approx(2 * 300.0 * 0.009)  # 5.4 m, the thesis aircraft
    assert prediction_margin_m(10.0, 0.02) == pytest.approx(0.18)


def test_a_sample_is_carried_with_the_commands_that_take_effect_after_it() -> None:
    """Sampled at 1.000 turning at 0.1, a command of 0.3 acting from 1.004: at 1.010 the vehicle has flown both."""
    line = DelayLine(0.0, ((0.99, 0.1), (1.004, 0.3)))
    got = carried(START, 0.1, line, 1.0, 1.01, 300.0)
    want = arc(arc(START, 0.1, 0.004, 300.0), 0.3, 0.006, 300.0)
    assert (got.x_m, got.y_m, got.heading_rad) == pytest.approx((want.x_m, want.y_m, want.heading_rad))
    at_its_rate = arc(START, 0.1, 0.01, 300.0)
    assert abs(at_its_rate.heading_rad - want.heading_rad) == pytest.approx(0.2 * 0.006)  # 1.2 mrad: the error fixed


def test_a_command_acts_from_when_it_went_out() -> None:
    line = DelayLine(0.0, ((1.02, 0.1), (1.041, 0.2)))  # decided at 1.020 (+ 1 ms lead), T_d = 20 ms
    assert reissued(line, 1.0235, 0.02).pending == ((1.02, 0.1), (1.0435, 0.2))  # sent 2.5 ms after deciding
    assert reissued(line, 1.0205, 0.02).pending[-1] == (1.0405, 0.2)  # earlier than the lead, too
    assert reissued(line, 0.99, 0.02) is line  # never before the command ahead of it
    assert reissued(DelayLine(0.3), 1.0, 0.02) == DelayLine(0.3)


def test_the_send_lead_follows_the_ticks_latency_and_ignores_a_blocked_loop() -> None:
    start = SendLead()
    lead = start.observed(0.002)
    assert lead.lead_s == pytest.approx(0.002) and lead.seen == 1 and start == SendLead()  # a new value, not a change
    for _ in range(50):
        lead = lead.observed(0.001)
    assert lead.lead_s == pytest.approx(0.001, abs=1e-5) and lead.seen == 51
    assert lead.observed(0.5) is lead and lead.observed(-0.001) is lead  # the loop was blocked: not a lead


def test_a_sent_setpoint_teaches_the_lead_and_acts_from_when_it_went_out() -> None:
    """Controller.sent: the tick at 1.000 s sent its setpoint at 1.002 s: L = 2 ms learnt, the command acts at 1.022."""
    from avoidd.daemon.control import Controller

    doc = {"connection": "udpout:127.0.0.1:14550", "vehicle": {"speed_m_s": 10, "max_turn_rate_rad_s": 0.5},
           "target": [500, 0]}  # fmt: skip
    cfg = parse_config(doc, "<test>", Path("."))
    c = Controller(cfg, KnownWorld(()), cfg.limits())
    c.memory = c.memory._replace(line=DelayLine(0.0, ((1.0 + c.limits.delay_s, 0.1),)))
    c.sent(1.0, 1.002)
    assert c.send_lead == SendLead(pytest.approx(0.002), 1)  # type: ignore[arg-type]
    assert c.memory.line.pending == ((pytest.approx(1.002 + c.limits.delay_s), 0.1),)


def _scenario(tmp_path: Path, tolerance: str) -> Path:
    p = tmp_path / "world.yaml"
    p.write_text(
        "vehicle: {speed_m_s: 300.0, max_turn_rate_rad_s: 0.3, delay_s: 0.02, step_s: 0.01, "
        f"tolerance_m: {tolerance}}}\nstart: [0.0, 0.0, 0.0]\ntarget: [9000.0, 0.0]\n"
    )
    return p


@pytest.mark.parametrize(
    ("tolerance", "tick_hz", "eps_m"), [("auto", 50.0, 48.0), ("auto", 100.0, 27.0), ("30.0", 50.0, 30.0)]
)
def test_a_scenarios_auto_tolerance_is_the_rule_at_the_daemons_tick(
    tmp_path: Path, tolerance: str, tick_hz: float, eps_m: float
) -> None:
    """from_scenario with the file's tolerance_m: auto: (T_d + 7 tau) U at the daemon's tau; a number stays."""
    world = _scenario(tmp_path, tolerance)
    doc = {**base_config(tick_hz), "connection": "udpout:127.0.0.1:14550", "world": {"scenario": str(world)},
           "vehicle": "from_scenario"}  # fmt: skip
    cfg = parse_config(doc, "<test>", tmp_path)
    assert cfg.limits().tolerance_m == pytest.approx(eps_m)
    assert cfg.limits().step_s == pytest.approx(1.0 / tick_hz)
