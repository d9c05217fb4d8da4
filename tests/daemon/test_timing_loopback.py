"""The daemon's timing over MAVLink (docs/timing.md): no degraded tick while it skirts an obstacle at the margin.

Figure 7.2 of the thesis (300 m/s, r_c = 1 km), flown through the daemon against sim_bridge's ideal
emulator on 127.0.0.1 (`vehicle: from_scenario`, the daemon's own 50 Hz tick). The supervisor skirts the
polygon with no slack, so any error in its prediction of the effect state showed as a degraded tick (no
maneuver viable by the strict test): 15.6 % of the commanding ticks at 2x and 4x before the timing model (the
pose older than its stamp, commands acting later than predicted, the measured rate propagated past a
command's switch). With it: 0 in every flight measured at 1x, 2x and 4x. Each claim is checked apart from
the supervisor's word too: arrival by the emulator's own pose, no collision by the swept check of its
trajectory (tests/swept.py).
"""

from __future__ import annotations

import asyncio
from types import SimpleNamespace

import pytest

from avoidd.daemon.control import TickReport
from avoidd.daemon.engage import Phase
from avoidd.files.scenario import load_scenario
from tests.common import ROOT
from tests.loopback import Flight, base_config, fly
from tests.swept import assert_no_collision

pytestmark = pytest.mark.asyncio
FIG7_2 = ROOT / "examples" / "fig7_02_convex_polygon.yaml"
SPEEDUP = 3.0  # about 8 s of wall time; the allowance is in scenario time, the loop's latency scales with this


async def test_a_loopback_flight_along_an_obstacle_has_no_degraded_tick() -> None:
    ticks: list[TickReport] = []

    async def during(f: Flight) -> None:
        seen = f.svc.on_tick

        def count(r: TickReport) -> None:
            if seen is not None:
                seen(r)
            if r.phase is Phase.COMMANDING and r.decision is not None:
                ticks.append(r)

        f.svc.on_tick = count
        await asyncio.Event().wait()

    cfg = {**base_config(tick_hz=50.0), "world": {"scenario": str(FIG7_2)}, "vehicle": "from_scenario"}
    f = await fly(FIG7_2, cfg, speedup=SPEEDUP, during=during)
    sc = load_scenario(FIG7_2)
    assert f.reached, "the vehicle did not reach the target"
    skirting = [r for r in ticks if r.decision is not None and r.decision.mode.avoiding]
    degraded = [r for r in ticks if r.decision is not None and r.decision.degraded]
    rows = f.emu.trajectory
    clearance = assert_no_collision(sc, SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows]))
    eps = f.svc.controller.limits.tolerance_m if f.svc.controller is not None else float("nan")
    print(
        f"fig 7.2 over MAVLink x{SPEEDUP:g}: {len(ticks)} commanding ticks, {len(skirting)} avoiding, "
        f"{len(degraded)} degraded; eps {eps:.1f} m, swept clearance {clearance:.2f} m"
    )
    assert len(skirting) > 100, "the flight did not skirt the obstacle: it tests nothing"
    assert eps == pytest.approx((0.02 + 7 * 0.02) * 300.0)  # auto at the daemon's tick, not the file's step_s
    assert not degraded, f"{len(degraded)} of {len(ticks)} ticks degraded (first at clearance " + (
        f"{degraded[0].decision.clearance_m:.3f} m)" if degraded and degraded[0].decision else ")"
    )
