"""`avoidd --sim SCENARIO.yaml`: the emulator and the daemon on loopback, over real MAVLink, in one process.

sim_bridge's `Emulator` listens on ``udpin:127.0.0.1:<free port>``; the daemon
connects to it with ``udpout:`` exactly as it would to an autopilot. Both
run on one clock, K times faster with ``--speedup K``. The outputs are those
of `avoidd simulate` (trajectory.csv, summary.json, plot.png), but the
trajectory is the emulator's own (one row per scenario step), with the mode
the daemon last reported and the turn-rate command the emulator last
received; ``session.tlog`` holds every frame of the session, both directions.

avoidd's core never imports sim_bridge; this entry point (a shell, like the
command line) does, lazily, because flying the emulator is what it is for.

Also here: `run_daemon`, the body of ``avoidd run --config FILE``.
"""

from __future__ import annotations

import argparse
import asyncio
import logging
import math
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from avoidd.config import load_config, parse_config
from avoidd.control import TickReport
from avoidd.errors import InputError
from avoidd.scenario import Scenario, load_scenario
from avoidd.service import Service, ServiceError
from avoidd.simulate import SimulationResult, Trajectory, write_outputs
from avoidd.supervisor import Mode
from avoidd.tlog import TlogWriter

log = logging.getLogger("avoidd.sim")

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def setup_logging(level: str = "info", file: Path | None = None) -> None:
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stderr)]
    if file is not None:
        handlers.append(logging.FileHandler(file))
    logging.basicConfig(
        level=getattr(logging, level.upper()),
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        handlers=handlers,
        force=True,
    )


# ---------------------------------------------------------------------- avoidd run


def run_daemon(config_path: str, log_level: str | None = None) -> int:
    """``avoidd run --config FILE``: 0 on a clean stop (SIGINT, SIGTERM), 1 when a task failed, 2 bad input."""
    cfg = load_config(config_path)
    setup_logging(log_level or cfg.logging.level, cfg.logging.file)

    async def main() -> None:
        task = asyncio.current_task()
        assert task is not None
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, task.cancel)
        await Service(cfg).run()

    try:
        asyncio.run(main())
    except (asyncio.CancelledError, KeyboardInterrupt):
        log.info("stopped")
        return EXIT_OK
    except InputError:
        raise
    except BaseExceptionGroup as eg:  # a task failed: the TaskGroup cancelled the others
        for e in eg.exceptions:
            log.error("avoidd stopped: %s: %s", type(e).__name__, e)
        return EXIT_FAILED
    except (ServiceError, OSError) as e:
        log.error("avoidd stopped: %s", e)
        return EXIT_FAILED
    return EXIT_OK


# ---------------------------------------------------------------------- avoidd --sim


@dataclass
class SimOutcome:
    result: SimulationResult
    out_dir: Path
    tlog_path: Path


def _sim_config(
    sc: Scenario, scenario_path: str, port: int, origin: tuple[float, float, float], autopilot: str, vtype: str
):  # type: ignore[no-untyped-def]
    doc = {
        "connection": f"udpout:127.0.0.1:{port}",
        "autopilot": {"flavour": autopilot, "type": vtype, "sysid": 1, "compid": 1},
        "world": {"scenario": str(Path(scenario_path).resolve())},
        "vehicle": "from_scenario",
        "mission": "point_and_go",
        "origin": {"lat_deg": origin[0], "lon_deg": origin[1], "alt_m": origin[2]},
        "failsafe": {"telemetry_timeout_s": max(0.5, 5.0 * sc.limits.step_s)},
    }
    return parse_config(doc, f"--sim {scenario_path}")


async def fly(
    scenario_path: str,
    out_dir: Path,
    *,
    speedup: float = 1.0,
    autopilot: str = "ardupilot",
    vehicle_type: str = "copter",
    plot: bool = True,
) -> SimOutcome:
    """Fly the scenario over MAVLink; write the outputs; return the result."""
    from sim_bridge import Emulator, ScaledClock  # the emulator: only this entry point needs it

    sc = load_scenario(scenario_path)
    clock = ScaledClock(speedup)
    # A copter or rover waits at the start in HOLD until the daemon takes it into GUIDED, so that the
    # supervisor has it from the first metre, as headless; a plane cannot wait: it starts in GUIDED.
    start_mode = "guided" if vehicle_type == "plane" else "hold"
    emu = Emulator(sc, autopilot=autopilot, vehicle_type=vehicle_type, clock=clock, mode=start_mode)
    out_dir.mkdir(parents=True, exist_ok=True)
    tlog_path = out_dir / "session.tlog"
    epoch = time.time()  # the tlog convention is unix time: one reading at the start, the scaled clock after
    t_start = clock.now_s()
    modes: list[tuple[float, Mode]] = []

    with tlog_path.open("wb") as f:
        writer = TlogWriter(f, clock=lambda: epoch + (clock.now_s() - t_start))

        def tap(frame: bytes, outgoing: bool) -> None:
            writer.write(frame)

        def on_tick(r: TickReport) -> None:
            if r.decision is not None and (not modes or modes[-1][1] is not r.decision.mode):
                modes.append((emu.now_s(), r.decision.mode))

        wall0 = time.perf_counter()
        async with emu.running("udpin:127.0.0.1:0"):
            _, port = await emu.wait_ready()
            o = emu.origin
            cfg = _sim_config(sc, scenario_path, port, (o.lat_deg, o.lon_deg, o.alt_m), autopilot, vehicle_type)
            svc = Service(cfg, clock=clock, tap=tap, on_tick=on_tick)
            async with asyncio.TaskGroup() as tg:
                daemon = tg.create_task(svc.run(), name="daemon")
                tg.create_task(_until_done(emu, sc, clock, daemon), name="watch")
        wall = time.perf_counter() - wall0
    result = _result(sc, emu.trajectory, modes, wall)
    write_outputs(result, out_dir, plot=plot)
    return SimOutcome(result, out_dir, tlog_path)


async def _until_done(emu, sc: Scenario, clock, daemon: asyncio.Task[None]) -> None:  # type: ignore[no-untyped-def]
    """Wait until the vehicle arrives or the scenario's time is up, then stop the daemon."""
    tx, ty = sc.target
    try:
        while emu.now_s() <= sc.max_time_s and not daemon.done():
            p = emu.pose
            if math.hypot(tx - p.x_m, ty - p.y_m) <= sc.arrival_radius_m:
                break
            await clock.sleep(sc.limits.step_s)
    finally:
        daemon.cancel()


def _result(sc: Scenario, rows, modes: list[tuple[float, Mode]], wall_s: float) -> SimulationResult:  # type: ignore[no-untyped-def]
    world = sc.world()
    tx, ty = sc.target
    ts: list[float] = []
    xs: list[float] = []
    ys: list[float] = []
    ths: list[float] = []
    ms: list[Mode] = []
    cmds: list[float] = []
    mode_time = {m.value: 0.0 for m in Mode}
    i, mode = 0, Mode.STANDBY
    reached, min_clear, transitions = False, math.inf, 0
    rc = sc.limits.turn_radius_m
    for row in rows:
        while i < len(modes) and modes[i][0] <= row.time_s + 1e-9:
            if modes[i][1] is not mode:
                transitions += 1
            mode = modes[i][1]
            i += 1
        hood = world.near(row.x_m, row.y_m, 4.0 * rc)
        d = min((world.obstacles[k].distance(row.x_m, row.y_m) for k in hood), default=math.inf)
        min_clear = min(min_clear, d)
        if ts:
            mode_time[ms[-1].value] += row.time_s - ts[-1]
        ts.append(row.time_s)
        xs.append(row.x_m)
        ys.append(row.y_m)
        ths.append(row.heading_rad)
        ms.append(mode)
        cmds.append(row.command_rad_s if math.isfinite(row.command_rad_s) else 0.0)
        if math.hypot(tx - row.x_m, ty - row.y_m) <= sc.arrival_radius_m:
            reached = True
            break
    traj = Trajectory(tuple(ts), tuple(xs), tuple(ys), tuple(ths), tuple(ms), tuple(cmds))
    return SimulationResult(
        sc, traj, reached, min_clear <= 0.0, min_clear, ts[-1] if ts else 0.0, mode_time, transitions, 0, wall_s
    )


def run_sim(scenario: str, out: str, speedup: float, autopilot: str, vehicle_type: str, plot: bool = True) -> int:
    """``avoidd --sim``: 0 reached with no collision, 1 not, 2 bad input."""
    if not (math.isfinite(speedup) and speedup > 0.0):
        raise InputError("--speedup", f"must be a positive number, got {speedup!r}")
    setup_logging("warning")
    try:
        outcome = asyncio.run(
            fly(scenario, Path(out), speedup=speedup, autopilot=autopilot, vehicle_type=vehicle_type, plot=plot)
        )
    except BaseExceptionGroup as eg:
        for e in eg.exceptions:
            if isinstance(e, InputError):
                raise e from None
            print(f"avoidd: error: {type(e).__name__}: {e}", file=sys.stderr)
        return EXIT_FAILED
    r = outcome.result
    s = r.summary()
    status = "reached" if r.reached else "NOT reached"
    if r.collided:
        status += ", COLLISION"
    print(
        f"{r.scenario.name} over MAVLink ({autopilot} {vehicle_type}, x{speedup:g}): {status} in {s['time_s']:.2f} s, "
        f"min clearance {s['min_clearance_m']:.1f} m -> {outcome.out_dir} (+ {outcome.tlog_path.name})"
    )
    return EXIT_OK if r.ok else EXIT_FAILED


# ---------------------------------------------------------------------- the command line's part


def add_service_arguments(p: argparse.ArgumentParser, sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """``avoidd run --config FILE`` and ``avoidd --sim SCENARIO ...`` on the command line's parser."""
    run = sub.add_parser("run", help="the MAVLink daemon: supervise a vehicle over a connection (see --config)")
    run.add_argument("--config", required=True, help="the daemon's YAML configuration")
    run.add_argument("--log-level", choices=("debug", "info", "warning", "error"), help="overrides logging.level")
    run.set_defaults(func=lambda a: run_daemon(a.config, a.log_level))
    g = p.add_argument_group("one-command demo: the emulator and the daemon over loopback MAVLink")
    g.add_argument("--sim", metavar="SCENARIO", help="fly SCENARIO.yaml over MAVLink against sim_bridge's emulator")
    g.add_argument("--out", default="out/sim", help="output directory for --sim (default out/sim)")
    g.add_argument("--speedup", type=float, default=1.0, help="run emulator and daemon K times faster (default 1)")
    g.add_argument("--autopilot", choices=("ardupilot", "px4"), default="ardupilot", help="emulated autopilot")
    g.add_argument("--type", dest="vehicle_type", choices=("copter", "plane", "rover"), default="copter")
    g.add_argument("--no-plot", action="store_true", help=argparse.SUPPRESS)
    p.set_defaults(func=_sim_or_usage)


def _sim_or_usage(a: argparse.Namespace) -> int:
    if a.sim is None:
        raise InputError("", "a command (simulate, replay, run) or --sim SCENARIO is required; see avoidd --help")
    return run_sim(a.sim, a.out, a.speedup, a.autopilot, a.vehicle_type, plot=not a.no_plot)
