"""argv -> configuration -> the right entry point. The only module that reads argv.

Exit codes: 0 the flight reached its target with no collision, 1 the run
completed but failed, 2 bad input (a one-line message, never a traceback).
Anything unexpected is one line too, with exit code 1 and a hint: ``--debug``
(before or after the command) shows the traceback, and the RuntimeWarnings
NumPy and shapely print, which are otherwise kept off the terminal.
``--max-input-mb N`` raises (or lowers) the size limit of every file read
(avoidd.files.reader: 128 MB for YAML and JSON, 2048 MB for tlogs by default).
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from avoidd.errors import AvoiddError, InputError, one_line
from avoidd.files import command_line
from avoidd.files.command_line import value_options
from avoidd.files.reader import MAX_TEXT_BYTES, MAX_TLOG_BYTES, prepare_output_dir

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _cmd_simulate(args: argparse.Namespace) -> int:
    from avoidd.files.scenario import load_scenario
    from avoidd.offline.outputs import write_outputs
    from avoidd.offline.simulate import simulate

    worst = EXIT_OK
    prepare_output_dir(args.out)  # before flying: a flight is not lost to an --out that is a file
    for path in args.scenario:
        sc = load_scenario(path, max_bytes=args.max_text_bytes)
        out = Path(args.out) if len(args.scenario) == 1 else Path(args.out) / Path(path).stem
        result = simulate(sc)  # through shadow mapping when the scenario has `sensing`
        write_outputs(result, out, plot=not args.no_plot)
        s = result.summary()
        last = s.get("last_plan")  # the route mission (#11): why it stopped, when it could not plan
        why = ""
        if isinstance(last, dict) and last["outcome"] == "no_route":
            why = f"; the planner found no certified route ({last['message']}): flew point_and_go"
        elif isinstance(last, dict) and last["outcome"] == "closed":
            why = f"; no feasible route ({last['message']}): loitered"
        detour, speedup = s["detour_ratio"], s["speedup_x_real_time"]
        print(
            f"{sc.name}: {result.status} in {s['time_s']:.2f} s, min clearance {s['min_clearance_m']:.1f} m, "
            f"detour {'-' if detour is None else f'{detour:.3f}'} (flight time / straight line), "
            f"{'-' if speedup is None else f'{speedup:.0f}'}x real time{why} -> {out}"
        )
        if not result.ok:
            worst = EXIT_FAILED
    return worst


def _cmd_replay(args: argparse.Namespace) -> int:
    from avoidd.offline.replay import run

    names = ("speed_m_s", "max_turn_rate_rad_s", "delay_s", "step_s", "tolerance_m")
    limits = {k: getattr(args, k) for k in names if getattr(args, k) is not None}
    return run(
        args.tlog,
        args.world,
        origin=args.origin,
        sysid=args.sysid,
        out=args.out,
        limits=limits,
        quiet=args.quiet,
        plot=not args.no_plot,
        disarmed=args.disarmed,
        max_text_bytes=args.max_text_bytes,
        max_tlog_bytes=args.max_tlog_bytes,
    )


def _cmd_campaign(args: argparse.Namespace) -> int:
    from avoidd.offline.campaign_report import run

    prepare_output_dir(args.out)  # an --out that is a file is said before hours of flights, not after
    s = run(
        args.n,
        args.seed,
        args.kind,
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        time_scale=args.time_scale,
        plot=not args.no_plot,
        quiet=args.quiet,
        wind_max_m_s=args.wind,
    )
    return EXIT_FAILED if s["collisions"] or s["errors"] else EXIT_OK


def _cmd_check_config(args: argparse.Namespace) -> int:
    """`avoidd check-config FILE`: 0 and a summary if the daemon would start on it, 2 and one line if not."""
    from avoidd.daemon.config import load_config
    from avoidd.daemon.endpoints import check_endpoint

    cfg = load_config(args.file, args.max_text_bytes)
    note = check_endpoint(cfg.endpoint, f"{args.file}: connection")  # what run would refuse, opening nothing
    link = cfg.connection if cfg.connection == cfg.endpoint.label else f"{cfg.connection} ({cfg.endpoint.label})"
    world = cfg.world
    sources = [f"scenario {cfg.scenario.name!r}" if cfg.scenario is not None else ""]
    sources += [f"{len(world.files)} world file(s), {len(world.obstacles)} zone(s)" if world.files else ""]
    sources += ["the autopilot's fence" if world.fence else ""]
    r = world.ranges
    sources += [f"range sensors over MAVLink (range {r.range_m:g} m, {len(r.sources)} source(s))" if r else ""]
    line = (
        f"{args.file}: ok: {link}, autopilot {cfg.autopilot.flavour.value}/{cfg.autopilot.type.value} "
        f"sysid {cfg.autopilot.sysid}, mission {cfg.mission}, world: {', '.join(s for s in sources if s) or 'none'}"
        + (f"; {note}" if note else "")
    )
    print(one_line(line, 10_000))  # what the file says goes to the terminal escaped
    return EXIT_OK


def _cmd_arm(args: argparse.Namespace) -> int:
    """`avoidd arm --connect LINK [--disarm]`: 0 when avoidd accepted, 1 refused or silent (docs/arming.md)."""
    import asyncio

    from avoidd.daemon.arm_client import arm_avoidd

    for name, lo in (("sysid", 1), ("gcs_sysid", 1)):
        if not lo <= getattr(args, name) <= 255:
            raise InputError(f"--{name.replace('_', '-')}", f"must be a system id in 1..255, got {getattr(args, name)}")
    if not args.timeout_s > 0:
        raise InputError("--timeout-s", f"must be a positive number of seconds, got {args.timeout_s:g}")
    return asyncio.run(
        arm_avoidd(
            args.connect, arm=not args.disarm, sysid=args.sysid, gcs_sysid=args.gcs_sysid, timeout_s=args.timeout_s
        )
    )


def _one_line_warning(message: Warning | str, category: type[Warning], *_: object, **__: object) -> None:
    """warnings.showwarning for the command line: `avoidd: warning: MESSAGE` on one line, no source line."""
    print(f"avoidd: warning: {message}", file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="avoidd", description="Collision-avoidance supervisor for fixed-speed vehicles (unicycle model).")
    sub = p.add_subparsers(dest="command", required=False, parser_class=_Parser)
    from avoidd.offline.sim_run import add_service_arguments

    p.add_argument("--version", action="version", version=f"%(prog)s {package_version()}")
    add_service_arguments(p, sub)  # `avoidd run --config FILE` and `avoidd --sim SCENARIO` (the MAVLink service)
    sim = sub.add_parser("simulate", help="fly scenario files headless; write trajectory.csv, summary.json, plot.png")
    sim.add_argument("scenario", nargs="+", help="scenario YAML file(s)")
    sim.add_argument("--out", default="out", help="output directory (one subdirectory per scenario when several)")
    sim.add_argument("--no-plot", action="store_true", help="skip plot.png")
    sim.set_defaults(func=_cmd_simulate)
    rep = sub.add_parser("replay", help="run the supervisor over a recorded flight (.tlog); timeline, summary, plot")
    rep.add_argument("tlog", help="telemetry log (.tlog)")
    rep.add_argument("--world", required=True, help="scenario YAML, GeoJSON (.geojson/.json) or QGroundControl .plan")
    rep.add_argument(
        "--origin",
        metavar="LAT,LON",
        help="the local frame's origin in degrees, south and west negative: --origin=-35.3629904,149.1649392 "
        "(or with a space; default: the world's, HOME_POSITION, the first fix)",
    )
    rep.add_argument("--sysid", type=int, help="the autopilot's system id (default: the first autopilot HEARTBEAT)")
    rep.add_argument("--out", default="out/replay", help="output directory (summary.json, decisions.csv, plot.png)")
    for name, unit in (
        ("speed-m-s", "m/s"),
        ("max-turn-rate-rad-s", "rad/s"),
        ("delay-s", "s"),
        ("step-s", "s"),
        ("tolerance-m", "m"),
    ):
        rep.add_argument(f"--{name}", type=float, help=f"vehicle limit in {unit} for GeoJSON/.plan worlds")
    rep.add_argument("--quiet", action="store_true", help="no progress bar")
    rep.add_argument("--disarmed", action="store_true", help="tick while disarmed too (default: armed only)")
    rep.add_argument("--no-plot", action="store_true", help="skip plot.png")
    rep.set_defaults(func=_cmd_replay)
    chk = sub.add_parser("check-config", help="validate the daemon configuration: exit 0 ok, 2 and one line")
    chk.add_argument("file", help="the daemon's YAML configuration (as for avoidd run --config)")
    chk.set_defaults(func=_cmd_check_config)
    arm = sub.add_parser("arm", help="a minimal ground station: arm (or --disarm) avoidd over a link that reaches it")
    arm.add_argument(
        "--connect",
        required=True,
        help="the autopilot's or router's ground-station port: udpout:HOST:PORT, tcp:HOST:PORT or a serial device",
    )
    arm.add_argument("--disarm", action="store_true", help="disarm avoidd instead (it stops commanding at once)")
    arm.add_argument("--sysid", type=int, default=1, help="avoidd's system id (default 1; it is component 196)")
    arm.add_argument("--gcs-sysid", type=int, default=255, help="speak as this system (arming.gcs_sysid; default 255)")
    arm.add_argument("--timeout-s", type=float, default=10.0, help="give up after this many seconds (default 10)")
    arm.set_defaults(func=_cmd_arm)
    cam = sub.add_parser("campaign", help="Monte Carlo: fly N random valid worlds, check each independently, report")
    cam.add_argument("--n", type=int, default=1000, help="number of worlds (default 1000)")
    cam.add_argument("--seed", type=int, default=0, help="first world's seed (default 0)")
    cam.add_argument(
        "--kind",
        choices=("known", "sensing", "mixed", "ranges"),
        default="mixed",
        help="known worlds, partially known (sensing, shadow mapping), half of each (default), or partially known "
        "through a simulated lidar (ranges, docs/range_sensing.md)",
    )
    cam.add_argument("--workers", type=int, help="local processes (default: one per CPU)")
    cam.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask distributed scheduler (tcp://host:port)")
    cam.add_argument("--out", default="out/campaign", help="output directory (default out/campaign)")
    cam.add_argument(
        "--time-scale",
        type=float,
        default=1.0,
        help="scale each world's max_time_s (below 1 makes arrivals fail, to test the failure path)",
    )
    cam.add_argument(
        "--wind",
        type=float,
        metavar="MAX_M_S",
        help="fly every world in its own wind: steady up to min(MAX_M_S, 0.4 U) from any direction, gusts within "
        "their bound (docs/wind.md)",
    )
    cam.add_argument("--no-plot", action="store_true", help="skip histograms.png and the worst-case plots")
    cam.add_argument("--quiet", action="store_true", help="no progress bar")
    cam.set_defaults(func=_cmd_campaign)
    sim_or_usage = p.get_default("func")  # add_service_arguments': `avoidd --sim SCENARIO`
    p.set_defaults(func=lambda a: sim_or_usage(a) if a.sim is not None else _no_command(sub))
    _add_common(p, None)
    for sp in dict.fromkeys(sub.choices.values()):
        _add_common(sp, argparse.SUPPRESS)  # also after the command; the top level's value stands otherwise
    return p


def _no_command(sub: argparse._SubParsersAction) -> int:  # type: ignore[type-arg]
    """Bare `avoidd`: every command, named from the parser itself so that the list cannot go stale."""
    names = ", ".join(sub.choices)
    raise InputError("", f"a command ({names}) or --sim SCENARIO is required; see avoidd --help")


def package_version() -> str:
    """The installed distribution's version (pyproject.toml), or 'unknown' when run from an uninstalled tree."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("avoidd")
    except PackageNotFoundError:
        return "unknown"


def _add_common(p: argparse.ArgumentParser, default: object) -> None:
    p.add_argument(
        "--debug",
        action="store_true",
        default=default if default is not None else False,
        help="show the traceback of an unexpected error, and NumPy's and shapely's RuntimeWarnings",
    )
    p.add_argument(
        "--max-input-mb",
        type=float,
        metavar="MB",
        default=default,
        help="size limit of every file read (default: 128 for YAML and JSON, 2048 for tlogs)",
    )


def _limits(args: argparse.Namespace) -> None:
    """--max-input-mb as byte limits on `args` (max_text_bytes, max_tlog_bytes)."""
    mb = getattr(args, "max_input_mb", None)
    if mb is not None and not (math.isfinite(mb) and 0 < mb <= 1e7):
        raise InputError("--max-input-mb", f"must be a positive number of megabytes, got {mb!r}")
    args.max_text_bytes = MAX_TEXT_BYTES if mb is None else int(mb * 1e6)
    args.max_tlog_bytes = MAX_TLOG_BYTES if mb is None else int(mb * 1e6)


COORDINATE_OPTIONS = ("--origin",)  # options whose value may start with a minus sign: LAT,LON south or west


def join_negative_values(argv: Sequence[str], options: Sequence[str] = COORDINATE_OPTIONS) -> list[str]:
    """``--origin -35.36,149.16`` as ``--origin=-35.36,149.16`` (`avoidd.files.command_line`).

    argparse takes a value that starts with ``-`` for an option unless it is a plain number, so a southern
    or western ``LAT,LON`` was refused ("expected one argument"). `main` joins the values of every option
    that takes one (`value_options`: also ``--seed -1e3``, ``--timeout-s -.5``), as the ``=`` spelling does.
    """
    return command_line.join_negative_values(argv, options)


def main(argv: Sequence[str] | None = None) -> int:
    warnings.showwarning = _one_line_warning
    parser = build_parser()
    args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else argv, value_options(parser)))
    debug = bool(getattr(args, "debug", False))
    with warnings.catch_warnings():
        if not debug:
            warnings.simplefilter("ignore", RuntimeWarning)  # NumPy's and shapely's: no stray lines
        try:
            _limits(args)
            return int(args.func(args))
        except AvoiddError as e:
            print(f"avoidd: error: {one_line(str(e))}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except KeyboardInterrupt:
            return 130
        except Exception as e:  # the one top-level handler (#16): never a traceback unless asked for
            if debug:
                raise
            print(
                f"avoidd: error: unexpected {type(e).__name__}: {one_line(str(e), 300)} "
                "(a bug: run with --debug for the traceback)",
                file=sys.stderr,
            )
            return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
