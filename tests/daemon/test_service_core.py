"""The daemon's pure parts: the phase table, the rate loop, the conformance watch, the age estimate."""

from __future__ import annotations

import asyncio
from dataclasses import replace

import pytest

from avoidd.daemon.config import Conformance, parse_config
from avoidd.daemon.conformance import AgeEstimator, ConformanceWatch, RateLoop
from avoidd.daemon.engage import TABLES, Facts, Phase, next_phase
from avoidd.daemon.service import Service, ServiceError
from avoidd.vehicle import VehicleLimits
from tests.daemon.clocks import StepClock

LIM = VehicleLimits(10.0, 0.25, 0.1, 0.02, 4.0)
F = Facts(
    heartbeat_fresh=True,
    telemetry_fresh=True,
    guided=True,
    mode=4,
    found_mode=None,
    avoiding=False,
    may_engage=True,
    pilot_override=False,
    phase_age_s=0.0,
    takeover_timeout_s=3.0,
    armed=True,  # the arming rule's phases: tests/daemon/test_arming.py
)


@pytest.mark.parametrize(
    ("mission", "phase", "facts", "expected"),
    [
        ("point_and_go", Phase.WAITING, F, Phase.READY),
        ("point_and_go", Phase.READY, F, Phase.COMMANDING),
        ("point_and_go", Phase.READY, replace(F, guided=False), Phase.READY),
        ("point_and_go", Phase.READY, replace(F, may_engage=False), Phase.READY),  # refuse to engage
        ("point_and_go", Phase.COMMANDING, replace(F, guided=False, mode=5), Phase.PILOT),
        ("point_and_go", Phase.COMMANDING, replace(F, telemetry_fresh=False), Phase.BLIND),
        ("point_and_go", Phase.COMMANDING, replace(F, heartbeat_fresh=False), Phase.WAITING),
        ("point_and_go", Phase.BLIND, F, Phase.COMMANDING),
        ("point_and_go", Phase.BLIND, replace(F, guided=False), Phase.PILOT),
        ("point_and_go", Phase.PILOT, replace(F, guided=False), Phase.PILOT),
        ("point_and_go", Phase.PILOT, F, Phase.COMMANDING),
        ("point_and_go", Phase.WAITING, replace(F, guided=False, pilot_override=True), Phase.PILOT),
        ("autopilot", Phase.WAITING, F, Phase.MONITORING),
        ("autopilot", Phase.MONITORING, replace(F, guided=False, mode=3), Phase.MONITORING),
        ("autopilot", Phase.MONITORING, replace(F, guided=False, mode=3, avoiding=True), Phase.TAKING_OVER),
        ("autopilot", Phase.MONITORING, replace(F, guided=False, avoiding=True, may_engage=False), Phase.MONITORING),
        ("autopilot", Phase.TAKING_OVER, replace(F, avoiding=True), Phase.COMMANDING),
        (
            "autopilot",
            Phase.TAKING_OVER,
            replace(F, guided=False, mode=3, found_mode=3, phase_age_s=4.0),
            Phase.MONITORING,
        ),
        ("autopilot", Phase.TAKING_OVER, replace(F, guided=False, mode=5, found_mode=3), Phase.PILOT),
        ("autopilot", Phase.COMMANDING, replace(F, avoiding=True), Phase.COMMANDING),
        ("autopilot", Phase.COMMANDING, F, Phase.HANDING_BACK),
        ("autopilot", Phase.HANDING_BACK, replace(F, guided=False, mode=3, found_mode=3), Phase.MONITORING),
        ("autopilot", Phase.HANDING_BACK, replace(F, guided=False, mode=5, found_mode=3), Phase.PILOT),
        ("autopilot", Phase.PILOT, replace(F, guided=False, mode=3, found_mode=3), Phase.MONITORING),
    ],
)
def test_phase_table(mission: str, phase: Phase, facts: Facts, expected: Phase) -> None:
    assert next_phase(mission, phase, facts)[0] is expected


def test_a_phase_without_a_row_for_what_is_seen_stays() -> None:
    assert next_phase("point_and_go", Phase.PILOT, replace(F, guided=False)) == (Phase.PILOT, None)


@pytest.mark.parametrize("mission", ["point_and_go", "autopilot"])
def test_commanding_is_left_at_once_when_guided_is_lost(mission: str) -> None:
    """Never fight the pilot: from every phase that sends setpoints, leaving GUIDED stops them."""
    for phase in (p for p in TABLES[mission] if p.commanding):
        new, _ = next_phase(mission, phase, replace(F, guided=False, mode=5, found_mode=3, avoiding=True))
        assert not new.commanding, phase


def test_rate_loop_learns_a_tilt_coupling_gain() -> None:
    loop = RateLoop(LIM)
    t, g_true = 0.0, 1.15  # the vehicle turns 15 % faster than commanded
    sent = 0.0
    for _ in range(600):
        sent = loop.command(0.2, t)
        loop.observe(t, g_true * (loop.history[-12][2] if len(loop.history) > 12 else sent))
        t += LIM.step_s
    assert loop.gain == pytest.approx(g_true, rel=0.03)
    assert sent == pytest.approx(0.2 / g_true, rel=0.03)


def test_rate_loop_disabled_sends_what_is_asked() -> None:
    loop = RateLoop(LIM, enabled=False)
    assert loop.command(0.2, 0.0) == 0.2


@pytest.mark.parametrize(("action", "may_engage", "widened"), [("widen", True, True), ("refuse", False, False)])
def test_conformance_departure_widens_or_refuses(action: str, may_engage: bool, widened: bool) -> None:
    w = ConformanceWatch(Conformance(on_departure=action), LIM)
    for k in range(300):
        w.observe(k * 0.02, 7.0, 0.0, None)  # 30 % slower than U
    assert w.departed and w.may_engage is may_engage
    assert (w.tolerance_m() > LIM.tolerance_m) is widened
    assert w.tolerance_m() <= LIM.tolerance_m + LIM.turn_radius_m


def test_conformance_within_bounds_changes_nothing() -> None:
    w = ConformanceWatch(Conformance(), LIM)
    for k in range(300):
        w.observe(k * 0.02, 10.5, 0.2, 0.21)
    assert not w.departed and w.may_engage and w.tolerance_m() == LIM.tolerance_m


def test_age_estimator_measures_delay_beyond_the_fastest_and_survives_a_restart() -> None:
    a = AgeEstimator()
    assert a.sample_time(70.0, 60_000) == 70.0
    assert a.sample_time(70.03, 60_020) == pytest.approx(70.02, abs=1e-3)  # 10 ms late: dated by its stamp
    assert a.sample_time(70.05, 60_010) == pytest.approx(70.01, abs=1e-3)  # reordered: an older sample
    assert a.sample_time(75.0, 0) == pytest.approx(75.0)  # the vehicle rebooted: time_boot_ms went back


class FailingTransport:
    sent_errors = 0
    dropped = 0

    async def recv(self) -> bytes:
        await asyncio.sleep(3600)
        return b""

    def send(self, data: bytes) -> None:
        raise OSError("network is unreachable")

    def close(self) -> None:
        pass

    @property
    def local_address(self) -> tuple[str, int]:
        return ("127.0.0.1", 0)


@pytest.mark.asyncio
async def test_persistent_send_failure_stops_the_service_with_an_error() -> None:
    cfg = parse_config(
        {
            "connection": "udpout:127.0.0.1:9",
            "vehicle": {"speed_m_s": 10.0, "max_turn_rate_rad_s": 0.25},
            "target": [100.0, 0.0],
            "failsafe": {"send_failure_timeout_s": 1.5},
            "rates": {"heartbeat_hz": 5.0},
        }
    )
    svc = Service(cfg, transport=FailingTransport())
    with pytest.raises(ExceptionGroup) as eg:
        async with asyncio.timeout(10.0):
            await svc.run()
    assert eg.group_contains(ServiceError)
    assert svc.send_failures >= 2


class SilentTransport(FailingTransport):
    def send(self, data: bytes) -> None:
        pass


@pytest.mark.asyncio
async def test_a_turn_limit_from_an_autopilot_that_never_answers_stops_the_service() -> None:
    cfg = parse_config(
        {
            "connection": "udpout:127.0.0.1:9",
            "vehicle": {"speed_m_s": 10.0, "max_turn_rate_rad_s": "from_autopilot"},
            "target": [100.0, 0.0],
        }
    )
    svc = Service(cfg, clock=StepClock(), transport=SilentTransport())
    with pytest.raises(ExceptionGroup) as eg:
        async with asyncio.timeout(10.0):  # wall time: the fake clock makes the 10 s deadline instant
            await svc.run()
    assert eg.group_contains(ServiceError, match="WPNAV_ACCEL")
