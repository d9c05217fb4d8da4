"""The world section: a scenario (its obstacles, and how they are sensed), world files, the autopilot's fence.

`world: {scenario: FILE, sensing: ..., files: [{path, origin: [lat, lon]}], fence: true, fence_refresh_s: 30}`.
`world_obstacles` places the world files' zones in the local frame, each around its own origin or the
configuration's, once the whole file is read (the origin is another section).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from avoidd.daemon.config.ranges import ranges_section
from avoidd.daemon.config.reader import Reader
from avoidd.daemon.config.settings import Config, WorldConfig
from avoidd.files.scenario import Scenario, Sensing, load_scenario
from avoidd.files.worldfiles import is_world_file, read_world_file
from avoidd.frames import GeoOrigin
from avoidd.geometry.obstacles import Obstacle


def scenario_section(r: Reader, v: Any) -> Scenario:
    """The world scenario; ``sensing`` (default: the scenario's own block) makes it a shadow-mapped world.

    ``sensing: known`` flies the obstacles as fully known; ``sensing: {range_m: R}`` senses them within R
    (chapter 6). The sensed obstacles are the scenario's: in the field a real sensor would take their place.
    """
    m = r.mapping(v, "world", {"scenario", "sensing"})
    if "scenario" not in m or not isinstance(m["scenario"], str):
        raise r.fail("world.scenario", "is required: the path of a scenario file whose obstacles are the world")
    p = Path(m["scenario"])
    sc = load_scenario(p if p.is_absolute() else r.base / p, max_bytes=r.max_bytes)
    sen = m.get("sensing", "scenario")
    if sen == "scenario":
        return sc
    if sen == "known":
        return replace(sc, sensing=None)
    if not isinstance(sen, Mapping) or "range_m" not in sen:
        raise r.fail("world.sensing", f"must be scenario, known, mavlink or {{range_m: R}}, got {sen!r}")
    s = r.mapping(sen, "world.sensing", {"range_m"})
    return replace(sc, sensing=Sensing(r.number(s["range_m"], "world.sensing.range_m", positive=True)))


WORLD_SOURCES = {"files", "fence", "fence_refresh_s"}  # the keys besides scenario_section's (scenario, ...)


def world_section(r: Reader, v: Any) -> WorldConfig:
    """The world section: `scenario_section`'s keys, and world files and the autopilot's fence; or sensing: mavlink."""
    if isinstance(v, Mapping) and v.get("sensing") == "mavlink":
        if "scenario" in v:
            raise r.fail("world.scenario", "cannot be given with sensing: mavlink (its obstacles would be known); "
                         "give vehicle and target instead")  # fmt: skip
        for k in WORLD_SOURCES & set(v):
            raise r.fail(f"world.{k}", "cannot be combined with sensing: mavlink yet (known zones beside sensed ones)")
        return WorldConfig(ranges=ranges_section(r, v))
    if not isinstance(v, Mapping) or not set(v) & WORLD_SOURCES:
        return WorldConfig(scenario=scenario_section(r, v))
    rest = {k: x for k, x in v.items() if k not in WORLD_SOURCES}
    sc = scenario_section(r, rest) if rest else None
    raw = v.get("files", [])
    if not isinstance(raw, list):
        raise r.fail("world.files", f"must be a list of {{path, origin: [lat, lon]}}, got {raw!r}")
    files = []
    for i, entry in enumerate(raw):
        key = f"world.files[{i}]"
        e = r.mapping(entry, key, {"path", "origin"})
        if "path" not in e:
            raise r.fail(f"{key}.path", "is required (a .geojson, .json or .plan file)")
        path = r.path(e["path"], f"{key}.path")
        if not is_world_file(path):
            raise r.fail(f"{key}.path", f"must be a GeoJSON (.geojson, .json) or QGroundControl .plan file: {path}")
        origin = None
        if "origin" in e:
            o = e["origin"]
            if not isinstance(o, list) or len(o) != 2:
                raise r.fail(f"{key}.origin", f"must be [latitude, longitude], got {o!r}")
            lat, lon = r.number(o[0], f"{key}.origin[0]"), r.number(o[1], f"{key}.origin[1]")
            if not (-90 <= lat <= 90 and -180 <= lon <= 180):
                raise r.fail(f"{key}.origin", f"[{lat:g}, {lon:g}] is out of range")
            origin = GeoOrigin(lat, lon)
        files.append((key, read_world_file(path, r.max_bytes), origin))
    fence = r.boolean(v["fence"], "world.fence") if "fence" in v else False
    refresh = r.number(v.get("fence_refresh_s", 30.0), "world.fence_refresh_s", positive=True)
    if sc is None and not files and not fence:
        raise r.fail("world", "names no obstacles: give scenario, files or fence: true")
    return WorldConfig(sc, tuple(files), (), fence, refresh)


def world_obstacles(r: Reader, cfg: Config) -> Config:
    """The world files' obstacles, each around its origin (default: the configuration's)."""
    w = cfg.world
    obstacles: list[Obstacle] = []
    for key, geo, origin in w.files:
        if origin is None:
            if cfg.origin is None:
                raise r.fail(f"{key}.origin", "is required when origin is home (the zones need a fixed frame)")
            origin = GeoOrigin(*cfg.origin[:2])
        obstacles.extend(geo.obstacles(origin))
    scenario = w.scenario if cfg.scenario is None else cfg.scenario
    return replace(cfg, world=replace(w, obstacles=tuple(obstacles)), scenario=scenario)
