"""The optional sections of a scenario: `sensing:` (the thesis' object-level sensor, or a simulated lidar:
docs/range_sensing.md), `wind:` (docs/wind.md), and the eps half of the spline-gap rule (docs/spline_gaps.md).

``from_deg`` is the direction the wind blows FROM, in degrees clockwise from north (the meteorological
convention: 270 is a west wind).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from avoidd.errors import InputError
from avoidd.files.scenario_reader import ScenarioReader
from avoidd.geometry.obstacles import Obstacle, Spline
from avoidd.guarantees import check_sensing
from avoidd.sensing.guarantee import required_range_m
from avoidd.sensing.lidar import LidarModel
from avoidd.vehicle import VehicleLimits
from avoidd.wind.model import DEFAULT_GUST_RISE_S, Wind

WIND_KEYS = {"speed_m_s", "from_deg", "gust_m_s", "gust_rise_s", "uncertainty_m_s", "seed"}
SENSING_KEYS = {"range_m", "allow_short_range"}  # model: objects (the thesis' sensor, the default)
RANGES_KEYS = {"model", "sectors", "rate_hz", "range_m", "noise_m", "dropout", "latency_s", "seed", "allow_short_range"}
SENSING_MODELS = ("objects", "ranges")


@dataclass(frozen=True)
class Sensing:
    """Sensing of a partially known world (chapter 6).

    model "objects": the thesis' omnidirectional sensor of range_m that sees
    the obstacles' outlines. model "ranges": a simulated lidar of `sectors`
    equal sectors at rate_hz, range_m, noise bounded by noise_m, a share
    `dropout` of sectors without information, latency_s late
    (docs/range_sensing.md).
    """

    range_m: float
    allow_short_range: bool = False
    model: str = "objects"
    sectors: int = 72
    rate_hz: float = 10.0
    noise_m: float = 0.05
    dropout: float = 0.02
    latency_s: float = 0.05
    seed: int = 0

    def lidar(self) -> LidarModel:
        """The simulated lidar of a `model: ranges` block."""
        return LidarModel(
            self.sectors, self.rate_hz, self.range_m, self.noise_m, self.dropout, self.latency_s, seed=self.seed
        )


def check_spline_gaps(r: ScenarioReader, obstacles: Sequence[Obstacle], limits: VehicleLimits) -> None:
    """The eps half of the spline-gap rule (docs/spline_gaps.md): a bridged join must miss by at most eps / 100.

    The obstacle itself refused gaps above 1e-3 of its extent; what it bridged is said in one warning.
    """
    allowed = limits.tolerance_m / 100.0
    bridged = []
    for i, o in enumerate(obstacles):
        if not isinstance(o, Spline) or not o.gaps:
            continue
        for j, gap in o.gaps:
            if gap > allowed:
                raise r.fail(
                    f"obstacles[{i}].segments[{j}]",
                    f"ends {gap:.3g} m from where the next segment starts, more than eps / 100 = {allowed:.3g} m; "
                    "each segment must end where the next starts",
                )
        bridged.append((i, len(o.gaps), max(g for _, g in o.gaps)))
    if bridged:
        worst = max(g for _, _, g in bridged)
        names = ", ".join(f"obstacles[{i}] ({n} join{'s' if n > 1 else ''})" for i, n, _ in bridged)
        warnings.warn(
            f"{r.source}: {names}: spline segments miss each other by up to {worst:.3g} m; joined at the midpoint "
            "of each gap, each obstacle grown by 1.5 x its largest (accepted below 1e-3 of its extent and "
            f"eps / 100 = {allowed:.3g} m)",
            stacklevel=3,
        )


def parse_wind(r: ScenarioReader, raw: Any) -> tuple[Wind, int]:
    """`wind:` as a Wind (from_deg: where it blows FROM, degrees clockwise from north) and the gusts' seed."""
    w = r.mapping(raw, "wind", WIND_KEYS)
    for key in ("speed_m_s", "from_deg"):
        if key not in w:
            raise r.fail(
                f"wind.{key}", "is required (from_deg: the direction the wind blows from, clockwise from north)"
            )
    speed = r.number(w["speed_m_s"], "wind.speed_m_s", non_negative=True)
    from_deg = r.number(w["from_deg"], "wind.from_deg")
    gust = r.number(w.get("gust_m_s", 0.0), "wind.gust_m_s", non_negative=True)
    rise = r.number(w.get("gust_rise_s", DEFAULT_GUST_RISE_S), "wind.gust_rise_s", positive=True)
    error = r.number(w.get("uncertainty_m_s", 0.0), "wind.uncertainty_m_s", non_negative=True)
    seed = w.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise r.fail("wind.seed", f"must be a non-negative integer, got {seed!r}")
    try:
        return Wind.from_meteorological(speed, from_deg, gust, rise, error), seed
    except InputError as e:
        raise r.fail(e.where, e.message) from None


def parse_sensing(r: ScenarioReader, raw: Any, limits: VehicleLimits) -> Sensing:
    """`sensing:` as Sensing; section 6.4 needs range_m >= 2 r_c, which allow_short_range: true only warns about.

    In wind `limits` are the ground track's, so r_c is the wind's R_w.
    """
    if isinstance(raw, Mapping) and raw.get("model", "objects") != "objects":
        return parse_ranges(r, raw, limits)
    sen = r.mapping(raw, "sensing", SENSING_KEYS | {"model"})
    if "range_m" not in sen:
        raise r.fail("sensing.range_m", "is required")
    range_m = r.number(sen["range_m"], "sensing.range_m", positive=True)
    allow = sen.get("allow_short_range", False)
    if not isinstance(allow, bool):
        raise r.fail("sensing.allow_short_range", f"must be true or false, got {allow!r}")
    try:
        warning = check_sensing(range_m, limits, "sensing.range_m", allow)
    except InputError as e:
        raise r.fail(e.where, e.message) from None
    if warning:
        warnings.warn(f"{r.source}: {warning}", stacklevel=2)
    return Sensing(range_m, allow)


def parse_ranges(r: ScenarioReader, raw: Mapping[str, Any], limits: VehicleLimits) -> Sensing:
    """`sensing: {model: ranges, ...}`; (R1) of docs/range_sensing.md is refused unless allow_short_range: true."""
    model = raw.get("model")
    if model not in SENSING_MODELS:
        raise r.fail("sensing.model", f"must be one of {', '.join(SENSING_MODELS)}, got {model!r}")
    sen = r.mapping(raw, "sensing", RANGES_KEYS)
    if "range_m" not in sen:
        raise r.fail("sensing.range_m", "is required")
    range_m = r.number(sen["range_m"], "sensing.range_m", positive=True)
    sectors = sen.get("sectors", 72)
    if isinstance(sectors, bool) or not isinstance(sectors, int):
        raise r.fail("sensing.sectors", f"must be a whole number, got {sectors!r}")
    seed = sen.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise r.fail("sensing.seed", f"must be a whole number, got {seed!r}")
    allow = sen.get("allow_short_range", False)
    if not isinstance(allow, bool):
        raise r.fail("sensing.allow_short_range", f"must be true or false, got {allow!r}")
    sensing = Sensing(
        range_m,
        allow,
        "ranges",
        sectors,
        r.number(sen.get("rate_hz", 10.0), "sensing.rate_hz", positive=True),
        r.number(sen.get("noise_m", 0.05), "sensing.noise_m", non_negative=True),
        r.number(sen.get("dropout", 0.02), "sensing.dropout", non_negative=True),
        r.number(sen.get("latency_s", 0.05), "sensing.latency_s", non_negative=True),
        seed,
    )
    try:
        lidar = sensing.lidar()
    except InputError as e:
        raise r.fail(e.where, e.message) from None
    need = required_range_m(limits, lidar.period_s, lidar.latency_s, lidar.noise_m)
    if range_m < need:
        msg = (
            f"is {range_m:g} m, less than {need:.1f} m = 2 r_c + eps + U (P + L + T_d + 2 tau) + noise + sqrt(2) cell "
            "(docs/range_sensing.md, (R1)); the guarantee needs at least that "
            "(set allow_short_range: true to fly anyway)"
        )
        if not allow:
            raise r.fail("sensing.range_m", msg)
        warnings.warn(f"{r.source}: sensing.range_m {msg.split(';')[0]}: no safety guarantee", stacklevel=2)
    return sensing
