"""The daemon configuration's world, vehicle and target through `avoidd.guarantees` (#16).

A scenario file refused a sensing range under 2 r_c and a target inside an
obstacle; the same world named by a daemon configuration went through
check-config and flew. This applies the scenario loader's checks to what the
configuration assembles: the scenario's obstacles and the world files' zones
together (theorem 3's separation between all of them), the target, the
vehicle's bounds and the sensing range.

When omega_max comes from the autopilot (`max_turn_rate_rad_s:
from_autopilot`), r_c is not known before the daemon has read the autopilot's
parameters, so only the target is checked here; the separation and the range
are then the service's to check once it knows omega_max.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from avoidd.errors import InputError
from avoidd.files.zones import ZoneList
from avoidd.guarantees import check_free, check_limits, check_sensing, check_world, coordinate
from avoidd.world import KnownWorld


def _names(cfg: Any) -> list[str]:
    """What each obstacle of the assembled world is called in a message: its file and place."""
    sc = cfg.scenario
    names = [f"world.scenario {sc.source}: obstacles[{i}]" for i in range(len(sc.obstacles))] if sc else []
    for _key, geo, _origin in cfg.world.files:
        zones = geo.zones  # a ZoneList names its zones without making them (200,000 of them in a GeoJSON)
        names.extend(zones.wheres() if isinstance(zones, ZoneList) else (z.where for z in zones))
    return names


obstacle_names = _names  # for the wind section's separation check (avoidd.daemon.config.wind)


def check_config_guarantees(cfg: Any, fail: Callable[[str, str], InputError]) -> None:
    """Raise `fail(field, message)` when the configuration's world, vehicle or target voids the guarantee.

    `cfg` is an `avoidd.daemon.config.Config` (not imported: the configuration imports this).
    """
    sc = cfg.scenario
    obstacles = (tuple(sc.obstacles) if sc is not None else ()) + tuple(cfg.world.obstacles)
    names = _names(cfg)

    def name(i: int) -> str:
        return names[i] if i < len(names) else f"obstacles[{i}]"

    try:
        if cfg.target is not None:
            coordinate(cfg.target[0], "target[0]")
            coordinate(cfg.target[1], "target[1]")
        if cfg.vehicle_config().max_turn_rate_rad_s is None:
            if cfg.target is not None:
                check_free(KnownWorld(obstacles), cfg.target, "target", name)
            return
        lim = cfg.limits()
        check_limits(lim)
        check_world(obstacles, lim, target=cfg.target, name=name)
        if sc is not None and sc.sensing is not None:
            check_sensing(sc.sensing.range_m, lim, "world.sensing.range_m", sc.sensing.allow_short_range)
    except InputError as e:
        raise fail(e.where, e.message) from None
