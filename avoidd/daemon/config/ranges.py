"""`world: {sensing: mavlink, ...}`: the vehicle's range sensors feed the shadow-mapped world (docs/range_sensing.md).

    world:
      sensing: mavlink
      range_m: 40            # R of (R1): the range the sensors are trusted to (their max_distance may be more)
      rate_hz: 10            # the slowest source's scan rate (P = 1 / rate_hz in (R1))
      max_latency_s: 0.1     # the longest time from a scan being taken to its arrival (L in (R1))
      allow_short_range: false
      sources:               # per component of the vehicle's system; any other component gets its message's default
        lidar: {component: 158, beam: sector, yaw_offset_deg: 0, range_error_m: 0.05, latency_s: 0.05,
                time_error_s: 0.0}

Per source: `beam` sector | ray | points (default: sector for OBSTACLE_DISTANCE, a dense lidar's minimum
over the sector; ray with no width for DISTANCE_SENSOR, ArduPilot's proximity; points for
OBSTACLE_DISTANCE_3D, always), `beam_half_width_deg` (ray), `yaw_offset_deg` (mounting, clockwise from the nose
as MAVLink measures yaw), `offset_m` [forward, right], `range_error_m`, `angle_error_deg`,
`position_error_m`, `latency_s` (the least latency: the clock map's offset), `time_error_s` (the clock's
tolerance), `telemetry_clock` (the source stamps the vehicle's boot clock: no map). The (R1) range check
is the loader's (`check_ranges`).

>>> from pathlib import Path
>>> doc = {"sensing": "mavlink", "range_m": 40, "sources": {"l": {"component": 158}}}
>>> c = ranges_section(Reader("a.yaml", Path(".")), doc)
>>> c.model_for(158, "obstacle_distance").beam.value, c.model_for(1, "distance_sensor").beam.value
('sector', 'ray')
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from avoidd.daemon.config.reader import Reader
from avoidd.errors import InputError
from avoidd.sensing.guarantee import required_range_m
from avoidd.sensing.source import Beam, SourceModel
from avoidd.vehicle import VehicleLimits

RANGE_KEYS = {"sensing", "range_m", "rate_hz", "max_latency_s", "allow_short_range", "sources", "cell_m"}
SOURCE_KEYS = {
    "component", "beam", "beam_half_width_deg", "yaw_offset_deg", "offset_m", "range_error_m", "angle_error_deg",
    "position_error_m", "latency_s", "time_error_s", "telemetry_clock",
}  # fmt: skip
DEFAULT_BEAM = {"obstacle_distance": Beam.SECTOR, "distance_sensor": Beam.RAY, "obstacle_distance_3d": Beam.POINTS}


@dataclass(frozen=True)
class RangeSource:
    """One configured sensor: its name (for the log), its component id and its SourceModel (beam None: by message)."""

    name: str
    component: int
    model: SourceModel
    beam_given: bool


@dataclass(frozen=True)
class RangeSensingConfig:
    """The world sensed by the vehicle's range sensors over MAVLink."""

    range_m: float
    rate_hz: float = 10.0
    max_latency_s: float = 0.1
    allow_short_range: bool = False
    cell_m: float | None = None
    sources: Mapping[int, RangeSource] = field(default_factory=dict)

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz

    def model_for(self, component: int, message: str) -> SourceModel:
        """The semantics of `message` from `component`: its configuration's, else the message's safe default."""
        src = self.sources.get(component)
        beam = DEFAULT_BEAM.get(message, Beam.RAY)
        if src is None:
            return SourceModel(beam=beam)
        if src.beam_given and beam is not Beam.POINTS:  # obstacle points never assert free space, whatever the beam
            return src.model
        return SourceModel(**{**src.model.__dict__, "beam": beam})

    def name_of(self, component: int) -> str:
        src = self.sources.get(component)
        return src.name if src is not None else f"component {component}"


def _source(r: Reader, name: str, v: Any) -> RangeSource:
    key = f"world.sources.{name}"
    m = r.mapping(v, key, SOURCE_KEYS)
    if "component" not in m:
        raise r.fail(f"{key}.component", "is required (the sensor's MAVLink component id, 0..255)")
    comp = r.integer(m["component"], f"{key}.component", 0, 255)

    def num(k: str, default: float = 0.0) -> float:
        return r.number(m.get(k, default), f"{key}.{k}", minimum=0.0)

    beam = r.choice(m["beam"], f"{key}.beam", ("sector", "ray", "points")) if "beam" in m else "ray"
    yaw_deg = r.number(m.get("yaw_offset_deg", 0.0), f"{key}.yaw_offset_deg")
    off = m.get("offset_m", [0.0, 0.0])
    if not isinstance(off, list) or len(off) != 2:
        raise r.fail(f"{key}.offset_m", f"must be [forward, right] metres, got {off!r}")
    fwd, right = (r.number(x, f"{key}.offset_m[{i}]") for i, x in enumerate(off))
    clock = r.boolean(m["telemetry_clock"], f"{key}.telemetry_clock") if "telemetry_clock" in m else False
    values = {
        "beam_half_width_rad": math.radians(num("beam_half_width_deg")),
        "range_error_m": num("range_error_m"),
        "angle_error_rad": math.radians(num("angle_error_deg")),
        "position_error_m": num("position_error_m"),
        "time_error_s": num("time_error_s"),
        "min_latency_s": num("latency_s"),
    }
    try:
        model = SourceModel(
            beam=Beam(beam),
            telemetry_clock=clock,
            yaw_offset_rad=-math.radians(yaw_deg),  # MAVLink's clockwise degrees -> the core's CCW radians, once
            offset_m=(fwd, -right),
            **values,
        )
    except InputError as e:  # the model's own bounds (a half-width above 90 deg, an angle error above 45)
        raise r.fail(key, e.message) from None
    return RangeSource(name, comp, model, "beam" in m)


def ranges_section(r: Reader, v: Mapping[str, Any]) -> RangeSensingConfig:
    """`world: {sensing: mavlink, ...}` (the keys above); one-line errors naming the key."""
    m = r.mapping(v, "world", RANGE_KEYS | {"files", "fence", "fence_refresh_s"})
    if "range_m" not in m:
        raise r.fail("world.range_m", "is required with sensing: mavlink (the range the sensors are trusted to)")
    raw = m.get("sources", {})
    if not isinstance(raw, Mapping):
        raise r.fail("world.sources", f"must be a mapping of name -> {{component: N, ...}}, got {raw!r}")
    sources: dict[int, RangeSource] = {}
    for name, sv in raw.items():
        s = _source(r, str(name), sv)
        if s.component in sources:
            raise r.fail(f"world.sources.{name}.component", f"{s.component} is also {sources[s.component].name}'s")
        sources[s.component] = s
    cell = m.get("cell_m")
    return RangeSensingConfig(
        range_m=r.number(m["range_m"], "world.range_m", positive=True),
        rate_hz=r.number(m.get("rate_hz", 10.0), "world.rate_hz", positive=True),
        max_latency_s=r.number(m.get("max_latency_s", 0.1), "world.max_latency_s", minimum=0.0),
        allow_short_range=r.boolean(m.get("allow_short_range", False), "world.allow_short_range"),
        cell_m=None if cell is None else r.number(cell, "world.cell_m", positive=True),
        sources=sources,
    )


def least_range_m(c: RangeSensingConfig, limits: VehicleLimits) -> float:
    """(R1)'s least range for these sources: the worst range, position and timing errors of them all."""
    models = [s.model for s in c.sources.values()] or [SourceModel()]
    e = max(s.range_error_m for s in models)
    p = max(s.position_bound_m(limits.speed_m_s) for s in models)
    late = max(s.time_error_s for s in models)
    return required_range_m(limits, c.period_s, c.max_latency_s + late, e, p, c.cell_m)


def check_ranges(c: RangeSensingConfig, limits: VehicleLimits, fail: Any) -> str | None:
    """Refuse a range under (R1) (raise fail('world.range_m', ...)), or with allow_short_range the warning to log."""
    need = least_range_m(c, limits)
    if c.range_m >= need:
        return None
    text = (
        f"{c.range_m:g} m is under the {need:.1f} m the guarantee needs (R1: 2 r_c + eps + U (P + L + T_d + 2 tau) "
        "+ e + sqrt(2) (c + p), docs/range_sensing.md section 5)"
    )
    if not c.allow_short_range:
        raise fail("world.range_m", text + "; set allow_short_range: true to fly without it")
    return text + ": flying without the guarantee (allow_short_range)"
