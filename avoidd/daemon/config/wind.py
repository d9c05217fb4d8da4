"""The ``wind:`` section: where the daemon's wind comes from and the bounds it flies with (docs/wind.md, section 12).

    wind:
      source: autopilot          # autopilot: WIND (ArduPilot) / WIND_COV (PX4); configured: the wind below
      speed_m_s: 6.0             # the configured wind, the scenario's keys: flown with source: configured, and
      from_deg: 270.0            #   with source: autopilot while the estimate is stale, NaN or not yet received
      uncertainty_m_s: 4.0       #   (without speed_m_s there, the daemon refuses to engage instead)
      gust_m_s: 2.0              # G, with either source
      gust_rise_s: 2.0           # T_rise: A = G / T_rise
      estimate_uncertainty_m_s: 1.0  # autopilot: how far the true steady wind may be from its estimate
      hysteresis_m_s: 0.5        # autopilot: rebuilt when the estimate moves farther than this from the one flown
      stale_s: 2.0               # autopilot: an estimate older than this is stale

``from_deg`` is where the wind blows FROM, degrees clockwise from north, as in a scenario. A
configuration whose world scenario has a ``wind:`` block must have this section: the daemon never
assumes calm air, nor the scenario's wind, without being told. `check_wind` derives the configured
wind's limits for the vehicle (`avoidd.wind.derive`), so a wind no maneuver can hold, or a world
narrower than theorem 3's separation in it, is refused when the file is loaded.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from avoidd.daemon.config.reader import Reader
from avoidd.daemon.config.settings import Config, WindConfig
from avoidd.daemon.guarantee_checks import obstacle_names
from avoidd.errors import InputError
from avoidd.guarantees import check_separation
from avoidd.wind.margins import derive
from avoidd.wind.model import DEFAULT_GUST_RISE_S, Wind

KEYS = {
    "source",
    "speed_m_s",
    "from_deg",
    "uncertainty_m_s",
    "gust_m_s",
    "gust_rise_s",
    "estimate_uncertainty_m_s",
    "hysteresis_m_s",
    "stale_s",
}


def wind_section(r: Reader, v: Any) -> WindConfig:
    """The ``wind:`` mapping as a WindConfig; each bad key named."""
    m = r.mapping(v, "wind", KEYS)
    source = r.choice(m.get("source", "autopilot"), "wind.source", ("autopilot", "configured"))
    given = [k for k in ("speed_m_s", "from_deg") if k in m]
    if source == "configured" and len(given) < 2:
        raise r.fail(f"wind.{'from_deg' if 'speed_m_s' in m else 'speed_m_s'}", "is required for source: configured")
    if len(given) == 1:
        missing = "from_deg" if given[0] == "speed_m_s" else "speed_m_s"
        raise r.fail(f"wind.{missing}", "is required with wind." + given[0] + " (the configured wind)")

    def num(key: str, default: float, *, positive: bool = False) -> float:
        return r.number(m.get(key, default), f"wind.{key}", positive=positive, minimum=None if positive else 0.0)

    gust, rise = num("gust_m_s", 0.0), num("gust_rise_s", DEFAULT_GUST_RISE_S, positive=True)
    configured = None
    if given:
        speed, from_deg = num("speed_m_s", 0.0), r.number(m["from_deg"], "wind.from_deg")
        try:
            configured = Wind.from_meteorological(speed, from_deg, gust, rise, num("uncertainty_m_s", 0.0))
        except InputError as e:
            raise r.fail(e.where, e.message) from None
    return WindConfig(
        source=source,
        configured=configured,
        gust_m_s=gust,
        gust_rise_s=rise,
        estimate_uncertainty_m_s=num("estimate_uncertainty_m_s", 1.0),
        hysteresis_m_s=num("hysteresis_m_s", 0.5),
        stale_s=num("stale_s", 2.0, positive=True),
    )


def check_wind(cfg: Config, fail: Callable[[str, str], InputError]) -> None:
    """A windy world scenario needs a wind section; the configured wind must leave a maneuver that holds (W3) and
    keep theorem 3's separation in that wind."""
    sc = cfg.scenario
    if cfg.wind is None:
        if sc is not None and sc.wind is not None:
            raise fail(
                "wind",
                f"is required: world.scenario {sc.source} flies in {sc.wind.describe()}; say where the daemon's "
                "wind comes from (wind: {source: autopilot} reads WIND / WIND_COV, or source: configured)",
            )
        return
    w = cfg.wind.configured
    if w is None or cfg.vehicle_config().max_turn_rate_rad_s is None:
        return
    lim = cfg.limits()
    auto = cfg.vehicle_config().tolerance_m is None
    try:
        wl = derive(lim, w, None if auto else lim.tolerance_m)
    except InputError as e:
        raise fail(e.where, f"{e.message} (the configured wind, vehicle.speed_m_s {lim.speed_m_s:g})") from None
    obstacles = (tuple(sc.obstacles) if sc is not None else ()) + tuple(cfg.world.obstacles)
    names = obstacle_names(cfg)
    try:
        check_separation(
            obstacles,
            wl.track,
            lambda i: names[i] if i < len(names) else f"obstacles[{i}]",
            (wl.margins.margin_max_m, w.describe()),
        )
    except InputError as e:
        raise fail(e.where, e.message) from None
