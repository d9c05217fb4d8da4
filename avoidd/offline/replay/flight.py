"""Replay: a recorded flight (tlog) in, the decisions the supervisor would have taken out.

The replay drives the supervisor the way the daemon does: fixed-rate ticks
every tau (the limits' step_s), each on the latest position and heading
received by then (latest-value slots). A tick runs only on a fresh fix (at
most `STALE_S` old); after a gap the supervisor starts afresh, since its
delay line describes commands a vehicle no longer flies.

What it reads, from the one autopilot it follows (``--sysid``, or the first
system whose HEARTBEAT names a real autopilot; every other system is
counted and ignored):

* position: GLOBAL_POSITION_INT with a fix (lat/lon 0 means none) through
  `avoidd.frames.GeoOrigin`, or LOCAL_POSITION_NED when that is all there is
  and its frame is known (a scenario world, whose frame the replay assumes is
  the EKF's, or a GPS_GLOBAL_ORIGIN). The first usable kind is kept for the
  whole flight so positions never jump between frames;
* heading: ATTITUDE yaw, or GLOBAL_POSITION_INT hdg when there is no ATTITUDE;
* range scans: OBSTACLE_DISTANCE and DISTANCE_SENSOR of its system, any component: the knowledge rebuilt as
  the daemon builds it and flown by the supervisor (`avoidd.offline.replay.ranges`);
* wind: WIND (ArduPilot) or WIND_COV (PX4), when the log has them: the flight is then replayed
  in wind, on the ground track (`avoidd.offline.replay.wind`).

The mission the supervisor guards is the scenario's target for a scenario
world, and otherwise "keep flying the current heading" (a target 10 km
ahead, re-aimed each tick): a recorded flight has no target avoidd knows.
The unicycle flies at the constant speed U, so a hovering multicopter is
treated as if it flew on at U along its yaw: interventions are what a
vehicle at U with that heading would need.
"""

from __future__ import annotations

import math
from typing import Any

from avoidd.files.tlog import TlogStats, read_tlog
from avoidd.frames import GeoOrigin, local_from_ned
from avoidd.offline.replay.ranges import ReplayRanges
from avoidd.offline.replay.result import ReplayResult
from avoidd.offline.replay.ticker import Ticker
from avoidd.offline.replay.wind import ReplayWind
from avoidd.offline.replay.world import ReplayWorld
from avoidd.supervisor.supervisor import Supervisor
from avoidd.vehicle import MAX_POSITION_M
from avoidd.world import KnownWorld

MAV_AUTOPILOT_INVALID, MAV_TYPE_GCS, MAV_MODE_FLAG_SAFETY_ARMED = 8, 6, 128


def _absurd(kind: str, msg: Any) -> str:
    """Why a sample cannot be a vehicle's (a NaN, a latitude past 90 degrees, ...), or "" when it can."""
    if kind == "ATTITUDE":
        return "" if abs(msg.yaw) <= 7.0 else "yaw not finite or out of range"  # NaN fails every comparison
    if kind in ("HOME_POSITION", "GPS_GLOBAL_ORIGIN"):
        return "" if _latlon_ok(msg.latitude, msg.longitude) else "latitude or longitude out of range"
    if kind == "GLOBAL_POSITION_INT":
        if not (msg.hdg == 65535 or 0 <= msg.hdg < 36000):
            return "heading out of range"
        return "" if _latlon_ok(msg.lat, msg.lon) else "latitude or longitude out of range"
    if kind == "LOCAL_POSITION_NED":
        ok = abs(msg.x) <= MAX_POSITION_M and abs(msg.y) <= MAX_POSITION_M
        return "" if ok else "position not finite or out of range"
    return ""


def _latlon_ok(lat_e7: int, lon_e7: int) -> bool:
    return abs(lat_e7) <= 900_000_000 and abs(lon_e7) <= 1_800_000_000


def _is_autopilot(msg: Any) -> bool:
    return bool(msg.autopilot != MAV_AUTOPILOT_INVALID and msg.type != MAV_TYPE_GCS)


def replay(
    data: bytes,
    world: ReplayWorld,
    *,
    sysid: int | None = None,
    origin: GeoOrigin | None = None,
    disarmed: bool = False,
    progress: Any = None,
) -> ReplayResult:
    """Run the supervisor over the flight in `data` (a tlog), while armed unless `disarmed`; `progress(n_bytes)`."""
    st = TlogStats()
    res = ReplayResult(st, world)
    lim = world.limits
    tk = Ticker(res, world.target)
    tk.wind = res.wind = ReplayWind(lim, world.wind)
    tk.always = disarmed
    home: GeoOrigin | None = None
    ekf_origin: GeoOrigin | None = None
    ap: tuple[int, int] | None = None
    geodetic_world = world.geo is not None
    done = 0
    ranges: ReplayRanges | None = None  # OBSTACLE_DISTANCE / DISTANCE_SENSOR in the log (avoidd.offline.replay.ranges)
    for rec in read_tlog(data, st):
        if progress is not None and rec.end > done + 65536:
            progress(rec.end - done)
            done = rec.end
        msg = rec.msg
        kind = msg.get_type()
        if kind == "BAD_DATA":
            continue
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        if kind == "HEARTBEAT":
            key = f"{src[0]},{src[1]}"
            if key not in res.systems:
                res.systems[key] = [msg.type, msg.autopilot]
            if ap is None and _is_autopilot(msg) and (sysid is None or src[0] == sysid):
                ap = src
                res.autopilot, res.autopilot_kind = src, (msg.type, msg.autopilot)
            if src == ap:
                res.flight_modes[msg.custom_mode] += 1
                tk.until(rec.t_s)
                armed = bool(msg.base_mode & MAV_MODE_FLAG_SAFETY_ARMED)
                res.armed_heartbeats += armed
                tk.arm(armed)
            continue
        if ReplayRanges.is_range(kind) and ap is not None and src[0] == ap[0]:  # any component of its system
            if ranges is None:
                res.ranges = ranges = ReplayRanges(ap[0], lim)
            ranges.message(kind, msg, rec.t_s)
            continue
        if src != ap:
            continue
        t = rec.t_s
        tk.until(t)
        bad = _absurd(kind, msg)
        if bad:  # never to the supervisor (it would refuse it): skipped, and counted in summary.json
            res.skipped_samples[f"{kind}: {bad}"] += 1
            continue
        xy: tuple[float, float] | None = None
        if kind == "ATTITUDE":
            tk.yaw = msg.yaw
            if ranges is not None:
                ranges.attitude(msg, t)
        elif kind in ("WIND", "WIND_COV"):
            tk.wind.message(kind, msg, t)
        elif kind == "HOME_POSITION" and home is None:
            home = GeoOrigin(msg.latitude / 1e7, msg.longitude / 1e7)
        elif kind == "GPS_GLOBAL_ORIGIN" and ekf_origin is None:
            ekf_origin = GeoOrigin(msg.latitude / 1e7, msg.longitude / 1e7)
        elif kind == "GLOBAL_POSITION_INT":
            if msg.hdg != 65535:
                tk.hdg_yaw = math.radians(msg.hdg / 100.0)
            if res.position_source in ("", "GLOBAL_POSITION_INT"):
                tk.velocity = local_from_ned(msg.vx * 0.01, msg.vy * 0.01)  # wind: the course is its direction
            if msg.lat == 0 and msg.lon == 0:
                res.positions_without_fix += 1
            elif res.position_source in ("", "GLOBAL_POSITION_INT"):
                lat, lon = msg.lat / 1e7, msg.lon / 1e7
                if res.origin is None:
                    res.origin, res.origin_source = _choose_origin(origin, world, home, (lat, lon))
                xy = res.origin.to_local(lat, lon)
                res.position_source = "GLOBAL_POSITION_INT"
        elif kind == "LOCAL_POSITION_NED" and res.position_source in ("", "LOCAL_POSITION_NED"):
            known = ekf_origin or origin
            if known is not None or not geodetic_world:
                if res.origin is None and known is not None:
                    res.origin, res.origin_source = known, "GPS_GLOBAL_ORIGIN" if ekf_origin else "--origin"
                xy = local_from_ned(msg.x, msg.y)
                tk.velocity = local_from_ned(msg.vx, msg.vy)
                res.position_source = "LOCAL_POSITION_NED"
        if xy is not None and not (abs(xy[0]) <= MAX_POSITION_M and abs(xy[1]) <= MAX_POSITION_M):
            res.skipped_samples[f"{kind}: more than {MAX_POSITION_M:g} m from the origin"] += 1
            xy = None
        if xy is not None:
            cell = max(2.0 * lim.turn_radius_m, 1.0)
            if tk.sup is None:
                res.obstacles = world.obstacles(res.origin)
                known_obs = () if world.sensed_only else res.obstacles  # a ranges scenario: only what was sensed
                tk.sup = Supervisor(KnownWorld(known_obs, cell_m=cell), lim, world.target or (0.0, 0.0))
            if ranges is not None:  # the scans' knowledge, handed to the supervisor before the next tick
                ranges.position(xy, msg, t)
                new = ranges.world(() if world.sensed_only else res.obstacles, cell)
                if new is not None:
                    tk.sup = tk.sup.with_world(new)
                    tk.mem = Supervisor.forget_neighbourhood(tk.mem) if tk.mem is not None else None
            tk.fix(xy, t)
    if progress is not None:
        progress(len(data) - done)
    return res


def _choose_origin(
    given: GeoOrigin | None, world: ReplayWorld, home: GeoOrigin | None, fix: tuple[float, float]
) -> tuple[GeoOrigin, str]:
    """--origin, else the world's own origin, else HOME_POSITION, else the first fix."""
    if given is not None:
        return given, "--origin"
    if world.origin is not None:
        return world.origin, "world"
    if home is not None:
        return home, "HOME_POSITION"
    return GeoOrigin(*fix), "first position fix"
