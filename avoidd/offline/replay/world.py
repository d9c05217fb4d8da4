"""The world a flight is replayed against: a scenario, or a GeoJSON / .plan file with vehicle limits."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from avoidd.errors import InputError
from avoidd.files.reader import MAX_TEXT_BYTES, bulk_loading
from avoidd.files.worldfiles import GeoWorld, is_world_file, read_world_file
from avoidd.frames import GeoOrigin
from avoidd.geometry.obstacles import Obstacle
from avoidd.guarantees import check_limits, check_world
from avoidd.offline.replay.limits import DEFAULT_LIMITS, replay_limits
from avoidd.vehicle import VehicleLimits
from avoidd.wind.model import Wind

__all__ = ["DEFAULT_LIMITS", "ReplayWorld", "load_world", "parse_origin"]


@dataclass(frozen=True)
class ReplayWorld:
    """What the flight is replayed against: obstacles (local, or geodetic to place), limits, a target."""

    source: str
    limits: VehicleLimits
    local: tuple[Obstacle, ...] = ()
    geo: GeoWorld | None = None
    target: tuple[float, float] | None = None
    origin: GeoOrigin | None = None  # the world's own geodetic origin, if it has one
    limit_sources: Mapping[str, str] | None = None  # a world file's: where each limit came from (replay.limits)
    flags: Mapping[str, float] = field(default_factory=dict)  # the limits given on the command line
    wind: Wind | None = None  # a windy scenario's wind: its gusts and the fallback of a replay in wind
    sensed_only: bool = False  # a `sensing: {model: ranges}` scenario: its obstacles are sensed, not known

    def with_log_params(self, params: Mapping[str, float]) -> ReplayWorld:
        """A world file's limits again, with the autopilot's parameters read from the log (replay.limits)."""
        if self.geo is None or not params:
            return self
        lim, src = replay_limits(self.flags, params)
        check_limits(lim, "vehicle")
        return replace(self, limits=lim, limit_sources=src)

    def obstacles(self, origin: GeoOrigin | None) -> tuple[Obstacle, ...]:
        if self.geo is None:
            return self.local
        assert origin is not None
        with bulk_loading():
            labelled = self.geo.labelled(origin)
            obs = tuple(o for _, o in labelled)
            # The scenario loader's checks (avoidd.guarantees): within bounds, theorem 3's separation.
            check_world(obs, self.limits, name=lambda i: labelled[i][0])
        return obs


def load_world(path: str, limits: dict[str, float] | None = None, max_bytes: int = MAX_TEXT_BYTES) -> ReplayWorld:
    """A scenario YAML (its obstacles, limits and target), or a GeoJSON / .plan file with `limits`."""
    if is_world_file(path):
        flags = dict(limits or {})
        lim, src = replay_limits(flags, {})  # the flags, else assumed; `with_log_params` reads the log's
        check_limits(lim, "vehicle")  # the bounds a scenario's vehicle has (the flags are named --speed-m-s, ...)
        geo = read_world_file(path, max_bytes)
        return ReplayWorld(path, lim, geo=geo, origin=geo.suggested_origin, limit_sources=src, flags=flags)
    from avoidd.files.scenario import load_scenario

    sc = load_scenario(path, max_bytes=max_bytes)
    sensed = sc.sensing is not None and sc.sensing.model == "ranges"
    return ReplayWorld(
        path, sc.limits, local=sc.obstacles, target=sc.target, origin=sc.origin, wind=sc.wind, sensed_only=sensed
    )


def parse_origin(text: str) -> GeoOrigin:
    """`LAT,LON` (degrees) as a GeoOrigin; InputError naming --origin otherwise."""
    try:
        lat, lon = (float(v) for v in text.split(","))
        return GeoOrigin(lat, lon)
    except ValueError:
        raise InputError(
            "--origin", f"must be LAT,LON in degrees (latitude -90..90, longitude -180..180), got {text!r}"
        ) from None
