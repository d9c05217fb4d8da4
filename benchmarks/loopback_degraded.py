"""Degraded ticks over loopback MAVLink (docs/timing.md): a scenario flown through the daemon against the emulator.

    python benchmarks/loopback_degraded.py examples/fig7_02_convex_polygon.yaml [--speedup 2] [--tick-hz 50]
        [--type copter|plane] [--realism ideal|ardupilot] [--file-eps]

One flight (tests.loopback.fly: the daemon and sim_bridge's emulator on 127.0.0.1, one scaled clock),
`vehicle: from_scenario` (eps auto at the daemon's tick) or, with --file-eps, the file's own eps as
`avoidd --sim` gives it. Counted on the daemon's commanding ticks: how many were degraded (no maneuver
proven viable at r_c + eps), the tick intervals (median, p99, max), the least clearance reported while
avoiding, and the swept clearance of the emulator's trajectory. A measurement, not a test (the test is
tests/daemon/test_timing_loopback.py).
"""

from __future__ import annotations

import argparse
import asyncio
import math
import statistics
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from avoidd.daemon.control import TickReport  # noqa: E402
from avoidd.files.scenario import load_scenario  # noqa: E402
from avoidd.offline.verify import swept_clearance  # noqa: E402
from tests.loopback import base_config, commanding_ticks, fly  # noqa: E402


async def measure(path: Path, speedup: float, tick_hz: float, vtype: str, realism: str, file_eps: bool) -> str:
    sc = load_scenario(path)
    lim = sc.limits
    cfg: dict[str, Any] = {**base_config(tick_hz=tick_hz), "world": {"scenario": str(path)}}
    cfg["vehicle"] = "from_scenario"
    if file_eps:
        cfg["vehicle"] = {"speed_m_s": lim.speed_m_s, "max_turn_rate_rad_s": lim.max_turn_rate_rad_s,
                          "delay_s": lim.delay_s, "tolerance_m": lim.tolerance_m}  # fmt: skip
    emulator: dict[str, Any] = {"vehicle_type": vtype, "realism": realism}
    if vtype == "plane":
        cfg["autopilot"] = {"flavour": "ardupilot", "type": "plane", "sysid": 1, "compid": 1}
        emulator["mode"] = "guided"
        if realism == "ideal":
            cfg["setpoint"] = {"turn_efficiency": 1.0}  # the ideal plane is a coordinated unicycle
    times: list[float] = []
    reports: list[TickReport] = []

    f = await fly(path, cfg, speedup=speedup, emulator=emulator, during=commanding_ticks(reports, times))
    rows = f.emu.trajectory
    swept, _ = swept_clearance(sc, SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows]))
    gaps = sorted(b - a for a, b in zip(times, times[1:], strict=False))
    degraded = sum(1 for r in reports if r.decision is not None and r.decision.degraded)
    avoiding = [r.decision.clearance_m for r in reports if r.decision is not None and r.decision.mode.avoiding]
    eps = f.svc.controller.limits.tolerance_m if f.svc.controller is not None else math.nan
    p99 = gaps[int(0.99 * (len(gaps) - 1))] if gaps else math.nan
    return (
        f"{path.name} x{speedup:g} {vtype} {realism}: reached {f.reached}, {len(reports)} commanding ticks, "
        f"{degraded} degraded ({100.0 * degraded / max(1, len(reports)):.1f} %); eps {eps:.2f} m; tick interval "
        f"median {1e3 * statistics.median(gaps):.1f} p99 {1e3 * p99:.1f} max {1e3 * gaps[-1]:.1f} ms; least "
        f"clearance avoiding {min(avoiding) if avoiding else math.nan:.3f} m; swept clearance {swept:.2f} m"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenario", type=Path)
    p.add_argument("--speedup", type=float, default=2.0)
    p.add_argument("--tick-hz", type=float, default=50.0)
    p.add_argument("--type", choices=("copter", "plane"), default="copter")
    p.add_argument("--realism", choices=("ideal", "ardupilot"), default="ideal")
    p.add_argument("--file-eps", action="store_true", help="the file's eps, as avoidd --sim gives it")
    a = p.parse_args()
    path = a.scenario.resolve()
    print(asyncio.run(measure(path, a.speedup, a.tick_hz, a.type, a.realism, a.file_eps)))


if __name__ == "__main__":
    main()
