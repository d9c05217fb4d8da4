"""``sim-bridge SCENARIO.yaml [options]``: argv -> an Emulator on a connection; the only place that reads argv.

Bad input (a scenario, an option) gets one line on stderr naming it and exit code 2, never a traceback;
anything unexpected one line and exit code 1, with the traceback only under ``--debug``.
"""

from __future__ import annotations

import argparse
import asyncio
import math
import signal
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from avoidd.errors import AvoiddError, InputError, one_line
from avoidd.files.command_line import join_negative_values, value_options
from avoidd.files.reader import frozen_for_flight
from avoidd.files.scenario import load_scenario
from avoidd.files.trajectory_csv import AUTOPILOT_MODE, WIND_COLUMNS, write_trajectory_csv
from avoidd.frames import GeoOrigin
from sim_bridge.clock import ScaledClock
from sim_bridge.emulator import DEFAULT_ORIGIN, Emulator
from sim_bridge.lidar import LidarPublisher, lidar_of
from sim_bridge.modes import Autopilot, Flavour, VehicleType, parse_mode
from sim_bridge.realism import Realism
from sim_bridge.transport import parse_address
from sim_bridge.vehicle_model import Effects

PROG = "sim-bridge"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        print(f"{PROG}: {message} (see {PROG} --help)", file=sys.stderr)
        raise SystemExit(2)


def parse_origin(text: str) -> GeoOrigin:
    """``LAT,LON[,ALT]`` in degrees and metres."""
    parts = text.split(",")
    try:
        if len(parts) not in (2, 3):
            raise ValueError
        values = [float(p) for p in parts]
        return GeoOrigin(*values)
    except ValueError:
        raise InputError("--origin", f"{text!r} is not LAT,LON[,ALT] in range (degrees, metres)") from None


def package_version() -> str:
    """The installed avoidd distribution's version (sim-bridge ships in it), or 'unknown' from an uninstalled tree."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("avoidd")
    except PackageNotFoundError:
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="A unicycle vehicle emulator speaking MAVLink as PX4 or ArduPilot.")
    p.add_argument(
        "scenario", metavar="SCENARIO.yaml", nargs="?", help="the scenario file: start pose and vehicle limits"
    )
    p.add_argument("--replay", metavar="FLIGHT.tlog", help="re-stream a recorded flight instead (no scenario)")
    p.add_argument("--replay-sysid", type=int, help="with --replay: the recorded autopilot (default: the first)")
    p.add_argument("--start-s", type=float, default=0.0, help="with --replay: skip this many recorded seconds")
    p.add_argument("--duration-s", type=float, help="with --replay: stream this many recorded seconds")
    p.add_argument("--version", action="version", version=f"%(prog)s (avoidd {package_version()})")
    p.add_argument(
        "--autopilot",
        choices=[a.value for a in Autopilot],
        default="px4",
        help="which autopilot to behave as: its custom modes, parameters, setpoint rules (default %(default)s)",
    )
    p.add_argument(
        "--type",
        dest="vehicle_type",
        choices=[t.value for t in VehicleType],
        default="copter",
        help="the airframe: copter and rover take velocity + yaw-rate setpoints, plane bank or heading; "
        "sets the heartbeat's MAV_TYPE and the parameters it reports (default %(default)s)",
    )
    d = DEFAULT_ORIGIN
    p.add_argument(
        "--origin",
        default=f"{d.lat_deg},{d.lon_deg},{d.alt_m}",
        metavar="LAT,LON[,ALT]",
        help="the (0, 0) point in degrees and metres, south and west negative: --origin=-35.3632621,149.1652374 "
        "(or with a space; default %(default)s)",
    )
    p.add_argument(
        "--connect",
        action="append",
        help="udpout:HOST:PORT, udpin:HOST:PORT, tcpin:HOST:PORT or tcp:HOST:PORT (default udpout:127.0.0.1:14550); "
        "give it twice to serve two links, e.g. a companion's and MAVSDK's",
    )
    p.add_argument("--rate-hz", type=float, default=50.0, help="position and attitude rate (default %(default)s)")
    p.add_argument("--speedup", type=float, default=1.0, help="run K times faster than real time")
    p.add_argument("--armed", action=argparse.BooleanOptionalAction, default=True, help="start armed (default)")
    p.add_argument(
        "--mode",
        default="guided",
        help="initial mode: guided (OFFBOARD on PX4), hold, loiter, auto, rtl, manual, or the autopilot's own name",
    )
    p.add_argument(
        "--realism",
        choices=[r.value for r in Realism],
        default=None,
        help="ideal: the scenario's unicycle; ardupilot: ArduCopter or ArduPlane as fitted to their SITL "
        "(docs/emulator_fit.md), its parameters as logged; a plane then streams at ArduPlane's default 1 Hz until "
        "asked for a rate it grants. Default: ardupilot for --autopilot ardupilot --type plane (unless "
        "--roll-lag, --delay-s ...), ideal otherwise",
    )
    p.add_argument("--altitude", type=float, metavar="M", help="flight altitude above home (default 20 m, plane 50 m)")
    p.add_argument("--tilt-coupling", action="store_true", help="copter: heading turns at omega / cos(tilt)")
    p.add_argument("--accel-limit", type=float, metavar="M_S2", help="shed speed when U omega exceeds this")
    p.add_argument("--roll-lag", type=float, metavar="S", help="plane: first-order bank lag time constant")
    p.add_argument("--delay-s", type=float, help="command delay T_d (default: the scenario's)")
    p.add_argument(
        "--lidar",
        action="store_true",
        help="publish the scenario's obstacles as a lidar sees them (its sensing block: sectors, rate, range, noise, "
        "dropout, latency) from component 158: OBSTACLE_DISTANCE, MAV_FRAME_BODY_FRD (docs/range_sensing.md)",
    )
    p.add_argument(
        "--lidar-format",
        choices=("obstacle_distance", "distance_sensor"),
        default="obstacle_distance",
        help="with --lidar: OBSTACLE_DISTANCE (default) or ArduPilot's 8-sector proximity as DISTANCE_SENSOR",
    )
    p.add_argument("--quiet", action="store_true", help="no status line on stderr")
    p.add_argument("--debug", action="store_true", help="the traceback of an unexpected error, and RuntimeWarnings")
    p.add_argument("--signing-key", metavar="FILE", help="MAVLink 2 signing key (32 bytes: raw, hex or base64)")
    p.add_argument("--allow-unsigned", action="store_true", help="with --signing-key: accept unsigned frames too")
    p.add_argument(
        "--trajectory-out",
        metavar="FILE",
        help="on exit (also SIGTERM, Ctrl-C) write the integrated trajectory here as CSV, one row per scenario "
        "step: t_s,x_east_m,y_north_m,theta_ccw_rad,autopilot_mode,omega_cmd_ccw_rad_s, and in wind "
        "course_ccw_rad,wind_east_m_s,wind_north_m_s,heading_rate_abs_rad_s (docs/outputs.md)",
    )
    return p


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    """The options of `argv`; a value after an option that starts with a minus sign is its value, as after ``=``.

    ``--origin -35.36,149.16`` (a southern origin: argparse took it for an option), ``--start-s -1e-3``
    (`avoidd.files.command_line`, as ``avoidd replay --origin`` reads it).
    """
    parser = build_parser()
    return parser.parse_args(join_negative_values(argv, value_options(parser)))


def write_trajectory(emu: Emulator, path: str | Path) -> None:
    """The pose each step_s and the last turn-rate command received (empty before one), as a trajectory CSV
    (avoidd.files.trajectory_csv: t_s,x_east_m,y_north_m,theta_ccw_rad,autopilot_mode,omega_cmd_ccw_rad_s); in
    wind x, y are the ground track, theta the heading, and WIND_COLUMNS follow (the course, the wind, and the
    |heading rate| flown over the last physics step)."""
    traj = emu.trajectory
    rows = ((r.time_s, r.x_m, r.y_m, r.heading_rad, r.mode, r.command_rad_s) for r in traj)
    with Path(path).open("w", newline="", encoding="utf-8") as f:
        if emu.vehicle.windy:
            extra = ((r.course_rad, r.wind_east_m_s, r.wind_north_m_s, abs(r.turn_rate_rad_s)) for r in traj)
            write_trajectory_csv(f, AUTOPILOT_MODE, rows, WIND_COLUMNS, extra)
        else:
            write_trajectory_csv(f, AUTOPILOT_MODE, rows)


def make_emulator(args: argparse.Namespace) -> tuple[Emulator, str]:
    """The Emulator and connection string the arguments describe (InputError if any is wrong)."""
    scenario = load_scenario(args.scenario)
    flavour = Flavour(Autopilot(args.autopilot), VehicleType(args.vehicle_type))
    addresses = [parse_address(a) for a in args.connect or ["udpout:127.0.0.1:14550"]]
    if args.delay_s is not None and not (args.delay_s >= 0.0 and args.delay_s < float("inf")):
        raise InputError("--delay-s", f"must be a non-negative number, got {args.delay_s!r}")
    if args.altitude is not None and not (math.isfinite(args.altitude) and args.altitude >= 0.0):
        raise InputError("--altitude", f"must be a non-negative number of metres, got {args.altitude!r}")
    emu = Emulator(
        scenario,
        autopilot=flavour.autopilot,
        vehicle_type=flavour.vehicle_type,
        origin=parse_origin(args.origin),
        clock=ScaledClock(args.speedup),
        rate_hz=args.rate_hz,
        mode=parse_mode(flavour, args.mode),
        armed=args.armed,
        effects=Effects(args.tilt_coupling, args.accel_limit, args.roll_lag),
        delay_s=args.delay_s,
        realism=args.realism,
        altitude_m=args.altitude,
        lidar=LidarPublisher(scenario, lidar_of(scenario, args.lidar_format), args.lidar_format)
        if args.lidar
        else None,
    )
    if args.signing_key:
        import time

        from avoidd.files.signing import read_key_file, signing_timestamp

        key = read_key_file(args.signing_key, "--signing-key")
        emu.link.enable_signing(key, signing_timestamp(time.time()), allow_unsigned=args.allow_unsigned)
    return emu, " ".join(str(a) for a in addresses)


async def _serve(emu: Emulator, address: str, quiet: bool, trajectory_out: str | None = None) -> None:
    try:
        await _fly(emu, address, quiet)
    finally:
        if trajectory_out is not None:
            write_trajectory(emu, trajectory_out)


async def _fly(emu: Emulator, address: str, quiet: bool) -> None:
    task = await emu.start(*address.split())
    # SIGTERM (what a parent such as `avoidd --sim` sends) stops the emulator as Ctrl-C does, through finally.
    asyncio.get_running_loop().add_signal_handler(signal.SIGTERM, task.cancel)
    host, port = await emu.wait_ready()
    if not quiet:
        print(
            f"{PROG}: {emu.flavour.autopilot.value} {emu.flavour.vehicle_type.value} (realism {emu.realism.value}) "
            f"on {address} "
            f"(local {host}:{port}), mode {emu.vehicle.mode_name}, {'armed' if emu.armed else 'disarmed'}",
            file=sys.stderr,
        )
    try:
        await task
    except asyncio.CancelledError:
        current = asyncio.current_task()
        if current is not None and current.cancelling():
            raise  # we are being cancelled ourselves (Ctrl-C): pass it on
        # else SIGTERM cancelled the emulator: a clean stop


def _replay(args: argparse.Namespace) -> int:
    """``--replay FLIGHT.tlog``: the recorded autopilot's frames at the recorded pace (x --speedup) on --connect."""
    from sim_bridge.replay import load_tlog, stream_tlog
    from sim_bridge.transport import open_endpoint

    data = load_tlog(args.replay)
    connect = args.connect if isinstance(args.connect, list) else [args.connect]
    address = parse_address((connect or ["udpout:127.0.0.1:14550"])[0])
    clock = ScaledClock(args.speedup)

    async def run() -> None:
        endpoint = await open_endpoint(address, lambda data, source: None)  # a recording: it hears nothing
        try:
            st = await stream_tlog(data, endpoint, clock, sysid=args.replay_sysid, start_s=args.start_s,
                                   duration_s=args.duration_s, where=f"--replay {args.replay}")  # fmt: skip
        finally:
            endpoint.close()
        if not args.quiet and st.autopilot is not None:  # stream_tlog raises when the log has no autopilot
            print(f"{PROG}: re-streamed {st.sent} frames ({st.recorded_s:.1f} recorded s) of autopilot "
                  f"{st.autopilot[0]},{st.autopilot[1]} to {address}", file=sys.stderr)  # fmt: skip

    asyncio.run(run())
    return 0


def _one_line_warning(message: Warning | str, category: type[Warning], *_: object, **__: object) -> None:
    """warnings.showwarning for the command line: `sim-bridge: warning: MESSAGE` on one line."""
    print(f"{PROG}: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    warnings.showwarning = _one_line_warning
    args = parse_args(sys.argv[1:] if argv is None else argv)
    with warnings.catch_warnings():
        if not args.debug:
            warnings.simplefilter("ignore", RuntimeWarning)  # NumPy's and shapely's: no stray lines
        try:
            if args.replay is not None:
                return _replay(args)
            if args.scenario is None:
                raise InputError("SCENARIO.yaml", "is required (or --replay FLIGHT.tlog)")
            emu, address = make_emulator(args)
            with frozen_for_flight():  # the emulator's flight, as the daemon's, not paused by a pass over its setup
                asyncio.run(_serve(emu, address, args.quiet, args.trajectory_out))
        except AvoiddError as e:
            print(f"{PROG}: {one_line(str(e))}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            return 130
        except Exception as e:  # one line, never a traceback unless asked for (#16)
            if args.debug:
                raise
            hint = "run with --debug for the traceback"
            print(f"{PROG}: unexpected {type(e).__name__}: {one_line(str(e), 300)} ({hint})", file=sys.stderr)
            return 1
    return 0
