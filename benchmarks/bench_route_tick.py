"""Benchmark of what ``mission: route`` adds to the daemon's control tick (docs/planner.md, P10).

    python benchmarks/bench_route_tick.py            # the U trap, 10,000 ticks
    python benchmarks/bench_route_tick.py --ticks 2000

The daemon's tick is `Controller`'s supervisor step; with ``mission: route`` it is followed by
`DaemonRoute.after_tick` (adopting a finished plan, the pilot's observe, starting a plan in its thread,
the mission handed to the supervisor). The plan itself runs in a worker thread and is not in the tick.
The loop flies examples/route_u_trap.yaml headless (the plant is the unicycle, as `avoidd simulate`):
each tick times the supervisor's step (the baseline, in the same process) and after_tick separately;
each plan is waited for after the tick that started it (the daemon does not wait: it flies on), so the
same ticks run whatever the machine's load. Reported: medians and p99 of both (CPU time), their ratio,
and the plans' wall times in their thread. (process_time counts every thread: the tick that starts a plan
counts what the plan ran meanwhile, so after_tick's figures are an upper bound.)
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from avoidd.daemon.config import parse_config  # noqa: E402
from avoidd.daemon.control import Controller  # noqa: E402
from avoidd.daemon.engage import Phase  # noqa: E402
from avoidd.daemon.route_mission import DaemonRoute  # noqa: E402
from avoidd.daemon.tick_values import TickReport  # noqa: E402
from avoidd.vehicle import arc  # noqa: E402


def p99(xs: list[float]) -> float:
    return sorted(xs)[min(len(xs) - 1, int(0.99 * len(xs)))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ticks", type=int, default=10_000)
    n = ap.parse_args().ticks
    world = ROOT / "examples" / "route_u_trap.yaml"
    cfg = parse_config({"connection": "udpin:127.0.0.1:0", "world": {"scenario": str(world)},
                        "vehicle": "from_scenario", "mission": "route"}, "bench")  # fmt: skip
    c = Controller(cfg, cfg.scenario.world(), cfg.limits())  # type: ignore[union-attr]
    route = DaemonRoute(c)
    lim = c.limits
    state = cfg.scenario.start  # type: ignore[union-attr]
    steps: list[float] = []
    afters: list[float] = []
    tx, ty = cfg.target  # type: ignore[misc]
    for k in range(n):
        t = k * lim.step_s
        t0 = time.process_time()
        c.memory, d = c.supervisor.step(c.memory, state, t)
        t1 = time.process_time()
        route.after_tick(t, c, TickReport(Phase.COMMANDING, d, state, 0.0))
        t2 = time.process_time()
        steps.append(t1 - t0)
        afters.append(t2 - t1)
        if route.running is not None:
            route.running.thread.join()
        state = arc(state, d.omega_cmd_rad_s, lim.step_s, lim.speed_m_s)
        if (state.x_m - tx) ** 2 + (state.y_m - ty) ** 2 <= c.arrival_radius_m**2:  # arrived: fly it again
            route = DaemonRoute(c)
            state = cfg.scenario.start  # type: ignore[union-attr]
            c.memory = c.supervisor.initial_state()
    ms = 1e3
    s50, s99 = statistics.median(steps) * ms, p99(steps) * ms
    a50, a99 = statistics.median(afters) * ms, p99(afters) * ms
    print(f"{n} ticks of {world.name} ({lim.step_s * 1e3:.0f} ms tick), CPU time per tick:")
    print(f"  supervisor step      p50 {s50:.3f} ms  p99 {s99:.3f} ms")
    print(f"  route after_tick     p50 {a50:.3f} ms  p99 {a99:.3f} ms  (x{a50 / s50:.2f} / x{a99 / s99:.2f} the step)")
    w = sorted(route.plan_wall_s) or [0.0]
    print(f"  plans in the thread (last flight): {len(route.plan_wall_s)}, wall max {max(w) * ms:.1f} ms")


if __name__ == "__main__":
    main()
