"""The scenario file: load, validate, and say clearly what is wrong.

The format is a contract other tools read and write (see README, "Scenario
file"). Every error names the file, the field (as a path such as
``obstacles[2].points``) and the problem, on one line.

An optional ``wind:`` block flies the scenario in a moving air mass (docs/wind.md)::

    wind: {speed_m_s: 8.0, from_deg: 270.0, gust_m_s: 2.0}   # optional: gust_rise_s, uncertainty_m_s, seed

``from_deg`` is the direction the wind blows FROM, in degrees clockwise from north (the
meteorological convention: 270 is a west wind). In a windy scenario ``start``'s angle is the
course over the ground (the heading follows from the wind triangle), and the maneuvers, the
tolerance and theorem 3's separation are the wind's (`avoidd.wind.derive`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from avoidd.errors import InputError, ScenarioError, one_line, short_repr
from avoidd.files.reader import MAX_TEXT_BYTES, bulk_loading, parse_yaml, read_text
from avoidd.files.scenario_reader import OBSTACLE_KEYS, ScenarioReader, parse_obstacle, parse_obstacles
from avoidd.files.scenario_sections import (
    RANGES_KEYS,
    SENSING_KEYS,
    SENSING_MODELS,
    WIND_KEYS,
    Sensing,
    check_spline_gaps,
    parse_ranges,
    parse_sensing,
    parse_wind,
)
from avoidd.files.worldfiles import scenario_world_files
from avoidd.frames import GeoOrigin
from avoidd.geometry.obstacles import Obstacle
from avoidd.guarantees import check_duration, check_limits, check_world
from avoidd.vehicle import VehicleLimits, VehicleState
from avoidd.wind.margins import WindLimits, default_tolerance_m, derive
from avoidd.wind.model import Wind
from avoidd.world import KnownWorld

__all__ = [
    "DEFAULT_MISSION",
    "MISSIONS",
    "OBSTACLE_KEYS",
    "RANGES_KEYS",
    "SENSING_KEYS",
    "SENSING_MODELS",
    "TOP_KEYS",
    "VEHICLE_KEYS",
    "WIND_KEYS",
    "Scenario",
    "ScenarioReader",
    "Sensing",
    "check_spline_gaps",
    "load_scenario",
    "parse_obstacle",
    "parse_ranges",
    "parse_scenario",
    "parse_sensing",
    "parse_wind",
    "validate_world",
]

TOP_KEYS = {
    "vehicle",
    "start",
    "target",
    "arrival_radius_m",
    "max_time_s",
    "obstacles",
    "sensing",
    "name",
    "world_files",
    "wind",
    "mission",
}

# The mission controller (#11): `route` (the planner's route, followed; the default) or `point_and_go`
# (the thesis' controller, section 4.2). The names are an interface other tools use.
MISSIONS = ("point_and_go", "route")
DEFAULT_MISSION = "route"


VEHICLE_KEYS = {"speed_m_s", "max_turn_rate_rad_s", "delay_s", "step_s", "tolerance_m"}


@dataclass(frozen=True)
class Scenario:
    """A flight: the vehicle, where it starts, where it goes, and what is in the way."""

    limits: VehicleLimits
    start: VehicleState
    target: tuple[float, float]
    obstacles: tuple[Obstacle, ...]
    arrival_radius_m: float = 100.0
    max_time_s: float = 600.0
    sensing: Sensing | None = None
    name: str = ""
    source: str = ""
    origin: GeoOrigin | None = None  # the geodetic point at (0, 0), when world_files name one
    wind: Wind | None = None  # the wind the supervisor is given (docs/wind.md); None in calm air
    wind_seed: int = 0  # the simulator's gusts (and estimate error) are drawn from it
    mission: str = DEFAULT_MISSION  # one of MISSIONS
    # tolerance_m: auto (the default): eps is the thesis' rule at this file's step_s; the daemon, which
    # flies its own tick, applies the rule at its own (`Config.vehicle_config`, docs/timing.md)
    tolerance_auto: bool = False

    @property
    def wind_limits(self) -> WindLimits | None:
        """R_w, epsilon_w, the supervisor's limits and margins in this wind; None in calm air."""
        return None if self.wind is None else derive(self.limits, self.wind, self.limits.tolerance_m)

    @property
    def track_limits(self) -> VehicleLimits:
        """What the supervisor is given: the vehicle's limits in calm air, the ground track's in wind."""
        wl = self.wind_limits
        return self.limits if wl is None else wl.track

    def world(self) -> KnownWorld:
        """The obstacles with their spatial index (built once: a world file can hold 200,000 zones)."""
        return self._world

    @cached_property
    def _world(self) -> KnownWorld:
        return KnownWorld(self.obstacles, cell_m=max(2.0 * self.track_limits.turn_radius_m, 1.0))


def parse_scenario(doc: Any, source: str = "<scenario>", *, max_bytes: int = MAX_TEXT_BYTES) -> Scenario:
    """A validated Scenario from a parsed YAML document."""
    r = ScenarioReader(source)
    top = r.mapping(doc, "", TOP_KEYS)
    for key in ("vehicle", "start", "target"):
        if key not in top:
            raise r.fail(key, "is required")
    veh = r.mapping(top["vehicle"], "vehicle", VEHICLE_KEYS)
    for key in ("speed_m_s", "max_turn_rate_rad_s", "step_s"):
        if key not in veh:
            raise r.fail(f"vehicle.{key}", "is required")
    speed = r.number(veh["speed_m_s"], "vehicle.speed_m_s", positive=True)
    turn = r.number(veh["max_turn_rate_rad_s"], "vehicle.max_turn_rate_rad_s", positive=True)
    delay = r.number(veh.get("delay_s", 0.0), "vehicle.delay_s", non_negative=True)
    step = r.number(veh["step_s"], "vehicle.step_s", positive=True)  # each bounded by check_limits below
    wind, wind_seed = (None, 0) if top.get("wind") is None else parse_wind(r, top["wind"])
    tol_raw = veh.get("tolerance_m", "auto")
    if tol_raw != "auto":
        tol = r.number(tol_raw, "vehicle.tolerance_m", positive=True)
    elif wind is None:
        tol = VehicleLimits.default_tolerance_m(speed, delay, step)
    else:  # (T_d + 7 tau)(U + W_max): the thesis' rule with the largest ground speed
        tol = default_tolerance_m(VehicleLimits(speed, turn, delay, step, speed * step), wind)
    try:
        limits = VehicleLimits(speed, turn, delay, step, tol)
        check_limits(limits)
        track = limits if wind is None else derive(limits, wind, tol).track
    except InputError as e:
        if e.where == "wind.speed_m_s":  # the one wind error that is about the airspeed too
            raise r.fail(e.where, f"{e.message} (vehicle.speed_m_s)") from None
        raise r.fail(e.where, e.message) from None
    sx, sy, sth = r.numbers(top["start"], "start", 3)
    tx, ty = r.numbers(top["target"], "target", 2)
    arrival = r.number(top.get("arrival_radius_m", 100.0), "arrival_radius_m", positive=True)
    max_time = r.number(top.get("max_time_s", 600.0), "max_time_s", positive=True, bound=math.inf)
    try:
        check_duration(max_time, step)
    except InputError as e:
        raise r.fail(e.where, e.message) from None
    raw_obs = top.get("obstacles", [])
    if raw_obs is None:
        raw_obs = []
    if not isinstance(raw_obs, Sequence) or isinstance(raw_obs, (str, bytes)):
        raise r.fail("obstacles", f"must be a list, got {type(raw_obs).__name__}")
    obstacles = parse_obstacles(r, raw_obs)
    check_spline_gaps(r, obstacles, limits)
    file_obstacles, origin = scenario_world_files(top.get("world_files"), source, max_bytes)  # GeoJSON / .plan
    obstacles += file_obstacles
    sensing = None
    if "sensing" in top and top["sensing"] is not None:
        sensing = parse_sensing(r, top["sensing"], track)
    name = top.get("name", one_line(Path(source).stem, 200))  # a file name may hold what a name may not
    if not isinstance(name, str) or not name.isprintable() or len(name) > 200:
        # It goes into one-line messages and file names: no line breaks, no escape codes.
        raise r.fail("name", f"must be one line of at most 200 printable characters, got {short_repr(name)}")
    mission = top.get("mission", DEFAULT_MISSION)
    if mission not in MISSIONS:
        raise r.fail("mission", f"must be one of {', '.join(MISSIONS)}, got {short_repr(mission)}")
    sc = Scenario(
        limits,
        VehicleState(sx, sy, sth),
        (tx, ty),
        obstacles,
        arrival,
        max_time,
        sensing,
        name,
        source,
        origin,
        wind,
        wind_seed,
        mission,
        tol_raw == "auto",
    )
    validate_world(sc, r)
    return sc


def validate_world(sc: Scenario, r: ScenarioReader) -> None:
    """Theorem 3's separation, and theorem 1's assumptions: start and target clear, maneuvers viable (guarantees).

    In wind (docs/wind.md, section 7): the maneuvers are the ground circles of radius R_w from the
    start's course, and the separation and the start's clearance add the largest margin M_max.
    """
    wl = sc.wind_limits
    margin = (0.0, "") if wl is None else (wl.margins.margin_max_m, wl.wind.describe())
    try:
        check_world(sc.obstacles, sc.track_limits, start=sc.start, target=sc.target, world=sc.world(), margin=margin)
    except InputError as e:
        raise r.fail(e.where, e.message) from None


def load_scenario(path: str | Path, *, max_bytes: int = MAX_TEXT_BYTES) -> Scenario:
    """Read and validate a scenario file; ScenarioError (one line, file and field named) if it is bad.

    The file, and the world files it names, are read through `avoidd.files.reader` (regular files of at most
    `max_bytes`, strict YAML and JSON).
    """
    source = str(path)
    with bulk_loading():
        doc = parse_yaml(read_text(path, ScenarioError, max_bytes), source, ScenarioError)
        if doc is None:
            raise ScenarioError(source, "is empty")
        return parse_scenario(doc, source, max_bytes=max_bytes)
