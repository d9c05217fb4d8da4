"""Reading a configuration: the YAML file, its sections by `SECTIONS`, then the rules across sections.

`load_config` reads the file (after `check_config_permissions`: a world-writable file could choose the
key, the link and the world) and `parse_config` a parsed document; both fail with one `InputError`
naming the file and the key.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from avoidd.daemon.config.ranges import check_ranges
from avoidd.daemon.config.reader import Reader
from avoidd.daemon.config.route import check_route
from avoidd.daemon.config.sections import SECTIONS
from avoidd.daemon.config.settings import ARDUPLANE_TICK_HZ, Config
from avoidd.daemon.config.wind import check_wind
from avoidd.daemon.config.world import world_obstacles
from avoidd.daemon.guarantee_checks import check_config_guarantees
from avoidd.daemon.protocol import Autopilot, VehicleType
from avoidd.errors import InputError, key_name
from avoidd.files.reader import MAX_TEXT_BYTES, parse_yaml, read_text
from avoidd.files.signing import check_config_permissions


def parse_config(
    doc: Any, source: str = "<config>", base: Path | None = None, max_bytes: int = MAX_TEXT_BYTES
) -> Config:
    """A validated Config from a parsed YAML document."""
    r = Reader(source, base or Path("."), max_bytes)
    if not isinstance(doc, Mapping):
        raise InputError(source, f"must be a mapping of settings, got {type(doc).__name__}")
    values: dict[str, Any] = {}
    for key, raw in doc.items():
        if key not in SECTIONS:
            raise r.fail(key_name(key), f"unknown key (expected one of: {', '.join(sorted(SECTIONS))})")
        name, parse = SECTIONS[key]
        values[name] = parse(r, raw)
    if "endpoint" not in values:
        raise r.fail("connection", "is required (for example udpin:0.0.0.0:14550)")
    cfg = Config(connection=str(doc["connection"]), source=source, **values)
    rates = doc.get("rates")
    return _check(r, cfg, tick_given=isinstance(rates, Mapping) and "tick_hz" in rates, mission_given="mission" in doc)


def _check(r: Reader, cfg: Config, tick_given: bool = True, mission_given: bool = True) -> Config:
    """Cross-field rules."""
    cfg = world_obstacles(r, cfg)
    if not mission_given:  # #11: the scenario's mission (its own default: route), or route
        cfg = _replace(cfg, mission=cfg.scenario.mission if cfg.scenario is not None else "route")
    arduplane = cfg.autopilot.flavour is Autopilot.ARDUPILOT and cfg.autopilot.type is VehicleType.PLANE
    if arduplane and not tick_given:  # tick at the rate ArduPlane streams at its default SCHED_LOOP_RATE
        cfg = _replace(cfg, rates=_replace(cfg.rates, tick_hz=ARDUPLANE_TICK_HZ))
    if (cfg.world.files or cfg.world.fence) and cfg.scenario is not None and cfg.scenario.sensing is not None:
        # Shadow mapping swaps in its own world of sensed scenario obstacles; known zones beside it are not
        # wired in yet, and silently dropping them (or sensing them) would be wrong.
        key = "world.fence" if cfg.world.fence else "world.files"
        raise r.fail(key, "cannot be combined with a shadow-mapped scenario yet; write world.sensing: known")
    if cfg.vehicle is None and cfg.scenario is None:
        raise r.fail("vehicle", "is required (or give world.scenario and write vehicle: from_scenario)")
    if cfg.mission in ("point_and_go", "route") and cfg.target is None:
        if cfg.scenario is None:
            raise r.fail("target", f"is required for mission: {cfg.mission} (or give world.scenario)")
        cfg = _replace(cfg, target=cfg.scenario.target)
    if cfg.setpoint.backend == "mavsdk" and cfg.autopilot.flavour is not Autopilot.PX4:
        raise r.fail("setpoint.backend", "mavsdk drives PX4 offboard; use autopilot.flavour: px4 or backend: pymavlink")
    if cfg.setpoint.backend == "mavsdk" and cfg.autopilot.type is VehicleType.PLANE:
        raise r.fail("setpoint.backend", "mavsdk sends VelocityBodyYawspeed, which is not for planes; use pymavlink")
    plane = cfg.autopilot.type is VehicleType.PLANE
    if plane and cfg.setpoint.profile == "velocity_yaw_rate":
        # ArduPlane ignores velocity setpoints in GUIDED: a plane flies a bank angle (or a heading target).
        cfg = _replace(cfg, setpoint=_replace(cfg.setpoint, profile="bank_angle"))
    if not plane and cfg.setpoint.profile != "velocity_yaw_rate":
        raise r.fail(
            "setpoint.profile", f"{cfg.setpoint.profile} is for planes; a {cfg.autopilot.type} takes velocity_yaw_rate"
        )
    if cfg.setpoint.profile == "heading" and cfg.autopilot.flavour is Autopilot.PX4:
        raise r.fail("setpoint.profile", "heading is ArduPlane's MAV_CMD_GUIDED_CHANGE_HEADING; PX4 takes bank_angle")
    v = cfg.vehicle_config()
    if v.max_turn_rate_rad_s is not None:
        try:
            cfg.limits()
        except InputError as e:
            raise r.fail(e.where.split(": ", 1)[-1], e.message) from None
    # #16: the guarantee's preconditions, checked as for a scenario (avoidd.guarantees, in guarantee_checks.py).
    check_config_guarantees(cfg, r.fail)
    check_wind(cfg, r.fail)  # a windy world needs a wind section; the configured wind's limits and separation
    if cfg.world.ranges is not None and v.max_turn_rate_rad_s is not None:  # (R1); from_autopilot: the service's
        warning = check_ranges(cfg.world.ranges, cfg.limits(), r.fail)
        if warning is not None:
            logging.getLogger("avoidd.config").warning("%s: world.range_m: %s", cfg.source, warning)
    check_route(cfg, r.fail)  # mission: route: a target no route can reach, proven before flight
    return cfg


def _replace(obj: Any, **changes: Any) -> Any:
    return replace(obj, **changes)


def load_config(path: str | Path, max_bytes: int = MAX_TEXT_BYTES) -> Config:
    """Read and validate a configuration file; InputError (one line, key named) if it is bad.

    Read through avoidd.files.reader (a regular file of at most `max_bytes`, strict YAML), as are the files it names.
    """
    p = Path(path)
    text = read_text(p, InputError, max_bytes)
    check_config_permissions(p)  # world-writable: anyone could choose the key, the link and the world
    doc = parse_yaml(text, str(path))
    if doc is None:
        raise InputError(str(path), "is empty")
    return parse_config(doc, str(path), p.parent, max_bytes)
