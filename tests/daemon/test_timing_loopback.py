"""The daemon's timing over MAVLink (docs/timing.md): no degraded tick while it skirts an obstacle at the margin.

Figure 7.2 of the thesis (300 m/s, r_c = 1 km), flown through the daemon against sim_bridge's ideal
emulator on 127.0.0.1 (`vehicle: from_scenario`, the daemon's own 50 Hz tick). The supervisor skirts the
polygon with no slack, so any error in its prediction of the effect state showed as a degraded tick (no
maneuver viable by the strict test): 15.6 % of the commanding ticks at 2x and 4x (154 of 976 at 3x) before
the timing model (the pose older than its stamp, commands acting later than predicted, the measured rate
propagated past a command's switch). With it: 0 in every flight measured at 1x-4x on a quiet machine.
Each claim is checked apart from the supervisor's word too: arrival by the emulator's own pose, no
collision by the swept check of its trajectory (tests/swept.py).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from avoidd.daemon.control import TickReport
from avoidd.files.scenario import load_scenario
from tests.common import ROOT
from tests.loopback import base_config, commanding_ticks, fly
from tests.swept import assert_no_collision

pytestmark = pytest.mark.asyncio
FIG7_2 = ROOT / "examples" / "fig7_02_convex_polygon.yaml"
# About 12 s of wall time. The timing allowance is in scenario time and the loop's wall latency is scaled by the
# speedup: at 3x one run of the whole suite on the shared machine had 267 degraded ticks (its intervals not
# recorded; 0 in 6 runs alone), at 2x none in every run measured (docs/timing.md, section 5).
SPEEDUP = 2.0


async def test_a_loopback_flight_along_an_obstacle_has_no_degraded_tick() -> None:
    ticks: list[TickReport] = []
    times: list[float] = []

    cfg = {**base_config(tick_hz=50.0), "world": {"scenario": str(FIG7_2)}, "vehicle": "from_scenario"}
    f = await fly(FIG7_2, cfg, speedup=SPEEDUP, during=commanding_ticks(ticks, times))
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
    gaps = sorted(b - a for a, b in zip(times, times[1:], strict=False))
    late = f"tick interval p99 {1e3 * gaps[int(0.99 * (len(gaps) - 1))]:.1f} ms, max {1e3 * gaps[-1]:.1f} ms"
    first = degraded[0].decision.clearance_m if degraded and degraded[0].decision else math.nan
    assert not degraded, f"{len(degraded)} of {len(ticks)} ticks degraded (first at {first:.3f} m; {late} for 20)"
