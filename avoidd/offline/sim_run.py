"""`avoidd --sim SCENARIO.yaml`: the emulator as a child process and the daemon in this one, over loopback MAVLink.

The daemon listens on ``udpin:127.0.0.1:<free port>``; the emulator is
started as ``python -m sim_bridge SCENARIO --connect udpout:127.0.0.1:PORT
--speedup K --trajectory-out FILE``, exactly as it would be by hand in a
second terminal, and is always terminated (SIGTERM, then SIGKILL) on the way
out; its stderr and the daemon's log go to ``session.log``. Both run K times
faster with ``--speedup K`` (each on its own scaled monotonic clock). The
outputs are those of `avoidd simulate` (trajectory.csv, summary.json,
plot.png), but the trajectory is the emulator's own (one row per scenario
step, written by the emulator when it stops), with the mode the daemon last
reported and the turn-rate command the emulator last received;
``session.tlog`` holds every frame of the session, both directions.
``--realism ardupilot`` is passed to the emulator: ArduCopter or ArduPlane as
fitted to their SITL logs instead of the ideal unicycle. The trajectory's clock
starts when the vehicle leaves its start (t = 0 there, as in `avoidd simulate`).
A windy scenario (its ``wind:`` block) is flown in wind on both sides: the emulator
flies the scenario's air mass and reports its estimate in WIND (ArduPilot) or
WIND_COV (PX4), and the daemon is configured to read it (``wind: {source:
autopilot}``, the scenario's wind as the fallback, docs/wind.md, section 12).

avoidd never imports sim_bridge: the emulator is a program this entry point
runs, as a test bench would.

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
from dataclasses import dataclass, replace
from pathlib import Path

from avoidd.clock import ScaledClock
from avoidd.daemon.config import load_config, parse_config
from avoidd.daemon.control import TickReport
from avoidd.daemon.service import Service, ServiceError
from avoidd.daemon.transport import open_transport
from avoidd.errors import InputError
from avoidd.files.reader import MAX_TEXT_BYTES, frozen_for_flight, prepare_output_dir
from avoidd.files.scenario import Scenario, load_scenario
from avoidd.files.tlog import TlogWriter
from avoidd.offline.outputs import write_outputs
from avoidd.offline.sim_result import read_emulator_trajectory, sim_result
from avoidd.offline.simulate import SimulationResult
from avoidd.sensing import MAVLINK_MAX_RANGE_M
from avoidd.supervisor import Mode

log = logging.getLogger("avoidd.sim")
run_log = logging.getLogger("avoidd.run")  # `avoidd run`'s own lines: it is not the simulation

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def setup_logging(level: str = "info", file: Path | None = None) -> None:
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stderr)]
    if file is not None:
        try:
            handlers.append(logging.FileHandler(file))
        except OSError as e:  # check-config checked the directory; it may have gone since
            raise InputError("logging.file", f"cannot open {file}: {e.strerror or e}") from None
    logging.basicConfig(
        level=getattr(logging, level.upper()),
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
        handlers=handlers,
        force=True,
    )


# ---------------------------------------------------------------------- avoidd run


def run_daemon(config_path: str, log_level: str | None = None, max_bytes: int = MAX_TEXT_BYTES) -> int:
    """``avoidd run --config FILE``: 0 on a clean stop (SIGINT, SIGTERM), 1 when a task failed, 2 bad input."""
    cfg = load_config(config_path, max_bytes)
    setup_logging(log_level or cfg.logging.level, cfg.logging.file)

    async def main() -> None:
        task = asyncio.current_task()
        assert task is not None
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, task.cancel)
        svc = Service(cfg)
        with frozen_for_flight():  # what the daemon holds for the flight is not scanned meanwhile
            await svc.run()

    try:
        asyncio.run(main())
    except (asyncio.CancelledError, KeyboardInterrupt):
        run_log.info("stopped (signal): exit 0")
        return EXIT_OK
    except InputError:
        raise
    except BaseExceptionGroup as eg:  # a task failed: the TaskGroup cancelled the others
        for e in eg.exceptions:
            run_log.error("avoidd stopped: %s: %s", type(e).__name__, e)
        return EXIT_FAILED
    except (ServiceError, OSError) as e:
        run_log.error("avoidd stopped: %s", e)
        return EXIT_FAILED
    return EXIT_OK


# ---------------------------------------------------------------------- avoidd --sim


@dataclass
class SimOutcome:
    result: SimulationResult
    out_dir: Path
    tlog_path: Path


# sim-bridge's default origin (PX4 SITL's home, Zurich), given to both sides explicitly.
SIM_ORIGIN = (47.397742, 8.545594, 488.0)
TERMINATE_GRACE_S = 10.0  # wall seconds the emulator gets to write its trajectory after SIGTERM
STARTUP_SLACK_S = 10.0  # scenario seconds past max_time_s before giving up on an emulator that never spoke


def _sim_config(  # type: ignore[no-untyped-def]
    sc: Scenario, scenario_path: str, origin: tuple[float, float, float], autopilot: str, vtype: str,
    realism: str = "ideal",
):  # fmt: skip
    lim = sc.limits
    doc: dict[str, object] = {
        "connection": "udpin:127.0.0.1:0",
        "autopilot": {"flavour": autopilot, "type": vtype, "sysid": 1, "compid": 1},
        "world": {"scenario": str(Path(scenario_path).resolve())},
        # The file's own eps, as a number: the one its world was checked with (theorem 3) and `avoidd simulate`
        # flies. `vehicle: from_scenario` would apply `tolerance_m: auto` at the daemon's tick (docs/timing.md):
        # 48 m for the thesis' 27 at 50 Hz, where figure 7.1's point-and-go no longer arrives.
        "vehicle": {
            "speed_m_s": lim.speed_m_s,
            "max_turn_rate_rad_s": lim.max_turn_rate_rad_s,
            "delay_s": lim.delay_s,
            "tolerance_m": lim.tolerance_m,
        },
        "mission": sc.mission,  # the scenario's own: route by default, point_and_go where the file says (#11)
        # `avoidd --sim SCENARIO` is the request to fly it: armed from the start (docs/arming.md). A vehicle's
        # configuration keeps the default rule, armed by the ground station's command.
        "arming": {"rule": "auto"},
        "origin": {"lat_deg": origin[0], "lon_deg": origin[1], "alt_m": origin[2]},
        "failsafe": {"telemetry_timeout_s": max(0.5, 5.0 * sc.limits.step_s)},
        "recording": {"enabled": False},  # fly() records the session itself, into the output's session.tlog
    }
    if vtype == "plane" and realism == "ideal":
        # the ideal plane turns at g tan(roll) / U (a coordinated unicycle), not at ArduPlane's 0.70 of it
        doc["setpoint"] = {"turn_efficiency": 1.0}
    if sc.sensing is not None and sc.sensing.model == "ranges":  # the emulator's lidar; nothing known from the file
        doc.update(lidar_world(sc))
    if sc.wind is not None:  # the emulator's estimate, read as from an autopilot; the scenario's wind the fallback
        w = sc.wind
        doc["wind"] = {
            "source": "autopilot",
            **{"speed_m_s": w.speed_m_s, "from_deg": w.from_deg, "uncertainty_m_s": w.uncertainty_m_s},
            **{"gust_m_s": w.gust_m_s, "gust_rise_s": w.gust_rise_s, "estimate_uncertainty_m_s": w.uncertainty_m_s},
        }
    return parse_config(doc, f"--sim {scenario_path}")


def lidar_world(sc: Scenario, tick_s: float = 0.02) -> dict[str, object]:
    """The daemon's side of a `sensing: {model: ranges}` scenario: world: {sensing: mavlink} fed by sim-bridge
    --lidar (component 158, OBSTACLE_DISTANCE stamped on the vehicle's boot clock), the vehicle and the target
    given, so that nothing of the scenario's obstacles is known to the daemon. L of (R1) is the lidar's latency,
    the mapping task's period (one tick) and 10 ms for the update itself (docs/range_sensing.md, section 9)."""
    s, lim = sc.sensing, sc.limits
    assert s is not None
    if s.range_m > MAVLINK_MAX_RANGE_M:
        raise InputError(
            f"{sc.source}: sensing.range_m",
            f"{s.range_m:g} m is beyond what OBSTACLE_DISTANCE carries (centimetres in 16 bits: at most "
            f"{MAVLINK_MAX_RANGE_M:g} m); `avoidd simulate` flies it headless",
        )
    lidar = {"component": 158, "beam": "sector", "range_error_m": s.noise_m + 0.005, "latency_s": s.latency_s}
    return {
        "world": {
            "sensing": "mavlink", "range_m": s.range_m, "rate_hz": s.rate_hz,
            "max_latency_s": s.latency_s + tick_s + 0.01, "allow_short_range": s.allow_short_range,
            "sources": {"lidar": {**lidar, "telemetry_clock": True}},
        },
        "vehicle": {"speed_m_s": lim.speed_m_s, "max_turn_rate_rad_s": lim.max_turn_rate_rad_s, "delay_s": lim.delay_s,
                    "tolerance_m": lim.tolerance_m},
        "target": list(sc.target),
    }  # fmt: skip


def emulator_command(
    scenario_path: str, port: int, *, speedup: float, autopilot: str, vehicle_type: str, trajectory: Path,
    realism: str = "ideal", lidar: bool = False,
) -> list[str]:  # fmt: skip
    """The emulator's command line: the one a second terminal would run, on loopback."""
    # A copter or rover waits at the start in HOLD until the daemon takes it into GUIDED, so that the
    # supervisor has it from the first metre, as headless; a plane cannot wait: it starts in GUIDED.
    start_mode = "guided" if vehicle_type == "plane" else "hold"
    return [
        sys.executable, "-m", "sim_bridge", str(Path(scenario_path).resolve()),
        "--autopilot", autopilot, "--type", vehicle_type, "--mode", start_mode,
        "--origin", ",".join(repr(v) for v in SIM_ORIGIN),
        "--connect", f"udpout:127.0.0.1:{port}", "--speedup", repr(speedup),
        "--trajectory-out", str(trajectory), "--realism", realism, *(["--lidar"] if lidar else []),
    ]  # fmt: skip


async def fly(
    scenario_path: str,
    out_dir: Path,
    *,
    speedup: float = 1.0,
    autopilot: str = "ardupilot",
    vehicle_type: str = "copter",
    plot: bool = True,
    realism: str = "ideal",
) -> SimOutcome:
    """Fly the scenario over MAVLink against the emulator (a child process); write the outputs; return the result."""
    clock = ScaledClock(speedup)  # InputError for a speedup that is not a positive number
    sc = load_scenario(scenario_path)
    cfg = _sim_config(sc, scenario_path, SIM_ORIGIN, autopilot, vehicle_type, realism)
    prepare_output_dir(out_dir)
    tlog_path, log_path = out_dir / "session.tlog", out_dir / "session.log"
    traj_path = out_dir / "emulator_trajectory.csv"
    traj_path.unlink(missing_ok=True)
    epoch = time.time()  # the tlog convention is unix time: one reading at the start, the scaled clock after
    t_start = clock.now_s()
    modes: list[tuple[float, Mode]] = []
    transport = await open_transport(cfg.endpoint)
    port = transport.local_address[1]
    log_path.write_bytes(b"")
    handler = logging.FileHandler(log_path, mode="a")  # O_APPEND, as the emulator's stderr: lines interleave whole
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    logging.getLogger("avoidd").addHandler(handler)

    with tlog_path.open("wb") as f, log_path.open("ab") as child_log:
        writer = TlogWriter(f, clock=lambda: epoch + (clock.now_s() - t_start))

        def tap(frame: bytes, outgoing: bool) -> None:
            writer.write(frame)

        svc: Service

        def on_tick(r: TickReport) -> None:
            if r.decision is not None and (not modes or modes[-1][1] is not r.decision.mode):
                modes.append((_vehicle_time_s(svc, clock), r.decision.mode))

        svc = Service(cfg, clock=clock, transport=transport, tap=tap, on_tick=on_tick)
        wall0 = time.perf_counter()
        cmd = emulator_command(
            scenario_path, port, speedup=speedup, autopilot=autopilot, vehicle_type=vehicle_type, trajectory=traj_path,
            realism=realism, lidar=sc.sensing is not None and sc.sensing.model == "ranges",
        )  # fmt: skip
        proc = await asyncio.create_subprocess_exec(*cmd, stdin=asyncio.subprocess.DEVNULL, stderr=child_log)
        try:
            with frozen_for_flight():
                async with asyncio.TaskGroup() as tg:
                    daemon = tg.create_task(svc.run(), name="daemon")
                    tg.create_task(_until_done(svc, proc, sc, clock, daemon), name="watch")
        finally:
            await _terminate(proc)
            logging.getLogger("avoidd").removeHandler(handler)
            handler.close()
        wall = time.perf_counter() - wall0
    if not traj_path.exists():
        raise ServiceError(f"the emulator wrote no trajectory (exit code {proc.returncode}; see {log_path})")
    result = sim_result(sc, read_emulator_trajectory(traj_path), modes, wall)
    feed = getattr(svc.sensing, "feed", None)
    if feed is not None:  # the daemon's range knowledge: known_obstacles.geojson, as `avoidd simulate` writes it
        result = replace(result, knowledge=feed)
        log.info("range scans over MAVLink: %s", feed.summary())
    route = getattr(svc, "route", None)  # mission: route: the daemon's plans, as `avoidd simulate` reports them
    if route is not None:
        result = replace(result, mission="route", plans=route.pilot.log, routes=tuple(route.pilot.routes))
    traj_path.unlink()
    write_outputs(result, out_dir, plot=plot, title=f"{sc.name} over MAVLink ({autopilot} {vehicle_type} x{speedup:g})")
    return SimOutcome(result, out_dir, tlog_path)


def _vehicle_time_s(svc: Service, clock: ScaledClock) -> float:
    """Now on the emulator's clock: the latest position's time_boot_ms, plus the time since it arrived."""
    pos = svc.telemetry.position
    if pos is None:
        return 0.0
    return pos.value.time_boot_ms / 1000.0 + (clock.now_s() - pos.rx_s)  # type: ignore[union-attr]


async def _terminate(proc: asyncio.subprocess.Process) -> None:
    """SIGTERM (the emulator writes its trajectory and exits), SIGKILL if it does not within the grace."""
    if proc.returncode is not None:
        return
    proc.terminate()
    try:
        async with asyncio.timeout(TERMINATE_GRACE_S):
            await proc.wait()
    except TimeoutError:
        log.error("the emulator did not stop within %g s of SIGTERM: killed", TERMINATE_GRACE_S)
        proc.kill()
        await proc.wait()


async def _until_done(  # type: ignore[no-untyped-def]
    svc: Service, proc: asyncio.subprocess.Process, sc: Scenario, clock, daemon: asyncio.Task[None]
) -> None:
    """Wait until the vehicle arrives, the scenario's time is up or the emulator exits; then stop the daemon."""
    tx, ty = sc.target
    t0 = clock.now_s()
    try:
        while not daemon.done() and proc.returncode is None:
            pos = svc.telemetry.position
            if pos is None:
                if clock.now_s() - t0 > sc.max_time_s + STARTUP_SLACK_S:
                    raise ServiceError("the emulator never sent a position")
            else:
                p = pos.value
                if p.time_boot_ms / 1000.0 > sc.max_time_s:  # type: ignore[union-attr]
                    break
                if math.hypot(tx - p.x_m, ty - p.y_m) <= sc.arrival_radius_m:  # type: ignore[union-attr]
                    # Telemetry comes from the emulator's physics substeps, its trajectory keeps one
                    # row per scenario step: let it record the step that holds the arrival too.
                    await clock.sleep(2.0 * sc.limits.step_s)
                    break
            await clock.sleep(sc.limits.step_s)
        if proc.returncode is not None:
            raise ServiceError(f"the emulator exited early with code {proc.returncode}")
    finally:
        daemon.cancel()


def default_realism(autopilot: str, vehicle_type: str) -> str:
    """sim-bridge's default: ArduPlane as fitted to its SITL for an ArduPilot plane, the ideal unicycle otherwise."""
    return "ardupilot" if (autopilot, vehicle_type) == ("ardupilot", "plane") else "ideal"


def run_sim(
    scenario: str, out: str, speedup: float, autopilot: str, vehicle_type: str, plot: bool = True,
    realism: str | None = None,
) -> int:  # fmt: skip
    """``avoidd --sim``: 0 reached with no collision, 1 not, 2 bad input."""
    setup_logging("warning")
    realism = realism or default_realism(autopilot, vehicle_type)
    if realism == "ardupilot" and (autopilot != "ardupilot" or vehicle_type not in ("copter", "plane")):
        raise InputError(
            "--realism ardupilot", f"is fitted for ardupilot copter or plane, not {autopilot} {vehicle_type}"
        )
    try:
        outcome = asyncio.run(
            fly(scenario, Path(out), speedup=speedup, autopilot=autopilot, vehicle_type=vehicle_type, plot=plot,
                realism=realism)
        )  # fmt: skip
    except BaseExceptionGroup as eg:
        for e in eg.exceptions:
            if isinstance(e, InputError):
                raise e from None
            print(f"avoidd: error: {type(e).__name__}: {e}", file=sys.stderr)
        return EXIT_FAILED
    r = outcome.result
    s = r.summary()
    real = ", realism ardupilot" if realism == "ardupilot" else ""
    print(
        f"{r.scenario.name} over MAVLink ({autopilot} {vehicle_type}{real}, x{speedup:g}): {r.status} "
        f"in {s['time_s']:.2f} s, min clearance {s['min_clearance_m']:.1f} m "
        f"-> {outcome.out_dir} (+ {outcome.tlog_path.name})"
    )
    return EXIT_OK if r.ok else EXIT_FAILED


# ---------------------------------------------------------------------- the command line's part


def add_service_arguments(p: argparse.ArgumentParser, sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """``avoidd run --config FILE`` and ``avoidd --sim SCENARIO ...`` on the command line's parser."""
    run = sub.add_parser("run", help="the MAVLink daemon: supervise a vehicle over a connection (see --config)")
    run.add_argument("--config", required=True, help="the daemon's YAML configuration")
    run.add_argument("--log-level", choices=("debug", "info", "warning", "error"), help="overrides logging.level")
    run.set_defaults(func=lambda a: run_daemon(a.config, a.log_level, a.max_text_bytes))
    g = p.add_argument_group("one-command demo: the emulator and the daemon over loopback MAVLink")
    g.add_argument("--sim", metavar="SCENARIO", help="fly SCENARIO.yaml over MAVLink against sim_bridge's emulator")
    g.add_argument("--out", default="out/sim", help="output directory for --sim (default out/sim)")
    g.add_argument("--speedup", type=float, default=1.0, help="run emulator and daemon K times faster (default 1)")
    g.add_argument("--autopilot", choices=("ardupilot", "px4"), default="ardupilot", help="emulated autopilot")
    g.add_argument("--type", dest="vehicle_type", choices=("copter", "plane", "rover"), default="copter")
    g.add_argument(
        "--realism",
        choices=("ideal", "ardupilot"),
        default=None,
        help="the emulated vehicle: the ideal unicycle or ArduCopter / ArduPlane as fitted to their SITL "
        "(default: ardupilot for --autopilot ardupilot --type plane, as sim-bridge's, ideal otherwise)",
    )
    g.add_argument("--no-plot", action="store_true", help=argparse.SUPPRESS)
    p.set_defaults(func=_sim_or_usage)


def _sim_or_usage(a: argparse.Namespace) -> int:
    if a.sim is None:
        raise InputError("", "a command (simulate, replay, run) or --sim SCENARIO is required; see avoidd --help")
    return run_sim(a.sim, a.out, a.speedup, a.autopilot, a.vehicle_type, plot=not a.no_plot, realism=a.realism)
