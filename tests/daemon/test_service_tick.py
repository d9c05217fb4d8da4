"""The tick's rate: the metronome's absolute grid, ticks on telemetry, and the periods it misses.

The daemon's metronome and tick run on a virtual clock that a driver advances from one sleeper's
wake-up to the next (each wake-up optionally late), so that rates and lateness are exact.
"""

from __future__ import annotations

import asyncio
import itertools

import pytest

from avoidd.daemon.config import parse_config
from avoidd.daemon.protocol import Position
from avoidd.daemon.service import Service, missed_periods
from tests.daemon.clocks import JumpClock

PERIOD_S = 0.02  # 50 Hz


def tick_service(clock: JumpClock) -> tuple[Service, list[float]]:
    cfg = parse_config(
        {
            "connection": "udpout:127.0.0.1:9",
            "vehicle": {"speed_m_s": 10.0, "max_turn_rate_rad_s": 0.25},
            "target": [100.0, 0.0],
            "rates": {"tick_hz": 1.0 / PERIOD_S},
        }
    )
    ticks: list[float] = []
    svc = Service(cfg, clock=clock, on_tick=lambda r: ticks.append(clock.now_s()))
    return svc, ticks


async def run_ticks(
    clock: JumpClock,
    svc: Service,
    end_s: float,
    position_period_s: float | None = None,
    phase: float = 0.5,
    jitter_s: float = 0.0,
    delays_s: dict[int, float] | None = None,
) -> None:
    """The metronome and the tick for end_s of virtual time, and positions every position_period_s.

    The positions are on the autopilot's own grid, `phase` periods before the daemon's (the phase is
    arbitrary), each one `jitter_s` early or late in turn, position k delays_s[k] later.
    """

    async def positions() -> None:
        assert position_period_s is not None
        k = 0
        while True:
            k += 1
            late_s = (-1) ** k * jitter_s + (delays_s or {}).get(k, 0.0)
            await clock.sleep((k - phase) * position_period_s + late_s - clock.now_s())
            svc._on_event(Position(0.0, 0.0, 10.0, 0.0, int(1e3 * clock.now_s()), "global"), clock.now_s())

    tasks = [asyncio.create_task(svc.metronome.run()), asyncio.create_task(svc._tick())]
    if position_period_s is not None:
        tasks.append(asyncio.create_task(positions()))
    try:
        await clock.run_until(end_s)
    finally:
        for t in tasks:
            t.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)


@pytest.mark.asyncio
@pytest.mark.parametrize(
    ("lateness_periods", "position_hz"),
    [
        (0.0, None),  # no telemetry: the metronome alone
        (0.4, None),  # every wake-up 0.4 periods late: the rate does not drift (it was 50 / 1.4 Hz)
        (0.0, 40.0),  # telemetry slower than the tick: 50 Hz all the same (it was the telemetry's 40)
        (0.1, 47.0),  # the emulator's old rate at x1
    ],
)
async def test_the_tick_runs_at_least_at_tick_hz(lateness_periods: float, position_hz: float | None) -> None:
    clock = JumpClock(lambda t: lateness_periods * PERIOD_S)
    svc, ticks = tick_service(clock)
    await run_ticks(clock, svc, 10.0, None if position_hz is None else 1.0 / position_hz)
    assert len(ticks) >= 10.0 / PERIOD_S - 2
    assert max(b - a for a, b in itertools.pairwise(ticks)) < 2 * PERIOD_S
    assert svc.overruns == 0


@pytest.mark.asyncio
@pytest.mark.parametrize(
    ("phase", "jitter_periods"),
    [(0.5, 0.0), (0.0, 0.1), (0.05, 0.2), (0.9, 0.05)],  # arrivals straddling the daemon's deadlines too
)
async def test_positions_at_the_tick_rate_are_ticked_on_and_no_more(phase: float, jitter_periods: float) -> None:
    """Telemetry at the tick rate: every tick is on a new position, none is added by the metronome."""
    clock = JumpClock()
    svc, ticks = tick_service(clock)
    # A hair slower than the grid, as a real autopilot's clock.
    await run_ticks(clock, svc, 10.0, PERIOD_S * 1.0001, phase, jitter_periods * PERIOD_S)
    rx = [round(t, 9) for t in ticks]
    assert 10.0 / PERIOD_S - 2 <= len(ticks) <= 10.0 / PERIOD_S * 1.01
    assert all(b - a > (0.9 - 2 * jitter_periods) * PERIOD_S for a, b in itertools.pairwise(rx))  # none between


@pytest.mark.asyncio
async def test_a_blocked_loop_counts_the_periods_it_skipped_and_does_not_burst() -> None:
    """One wake-up 3.5 periods late: 3 periods passed without a tick, and no catch-up burst follows."""
    blocked_at = 5.0
    once = [True]

    def lateness(t: float) -> float:
        if t >= blocked_at and once[0]:
            once[0] = False
            return 3.5 * PERIOD_S
        return 0.0

    clock = JumpClock(lateness)
    svc, ticks = tick_service(clock)
    await run_ticks(clock, svc, 10.0)
    assert svc.overruns == 3
    assert abs(len(ticks) - (10.0 / PERIOD_S - 3)) <= 2
    assert min(b - a for a, b in itertools.pairwise(ticks)) > 0.4 * PERIOD_S  # skipped ahead, no burst


@pytest.mark.parametrize(
    ("first", "behind", "served", "missed"),
    [
        (7, 3, [4, 5, 6], 3),  # the last tick before all three periods
        (7, 3, [5, 6, 7], 2),  # a tick stood for the first
        (7, 3, [7, 8, 9, 10], 0),  # a tick for each (telemetry ticks while the metronome overslept)
        (7, 1, [6, 8], 1),  # a tick after the period does not stand for it
    ],
)
def test_missed_periods(first: int, behind: int, served: list[int], missed: int) -> None:
    assert missed_periods(first, behind, served) == missed


@pytest.mark.asyncio
async def test_positions_just_after_a_late_metronome_are_still_ticked_on() -> None:
    """Every wake-up 0.3 periods late, positions a little after the metronome's: each is ticked on at once.

    One position comes late, 0.4 periods before the next, which waits (half a period) and is used by
    the metronome's tick just before the one after it arrives. Measured from that tick instead of
    between receptions, the half-period wait held off every position after it for good.
    """
    clock = JumpClock(lambda t: 0.3 * PERIOD_S)
    svc, _ = tick_service(clock)
    at_reception: list[bool] = []

    def on_tick(report: object) -> None:
        pos = svc.telemetry.position
        at_reception.append(pos is not None and pos.rx_s == clock.now_s())

    svc.on_tick = on_tick
    await run_ticks(clock, svc, 10.0, PERIOD_S, phase=-0.3, delays_s={100: 0.6 * PERIOD_S})
    assert len(at_reception) <= 10.0 / PERIOD_S + 3
    assert sum(at_reception) >= 0.98 * len(at_reception)
