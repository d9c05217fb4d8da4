"""The daemon's configuration file (`avoidd run --config FILE`): load, validate, one-line errors.

Every section is parsed by one small function registered in `SECTIONS`, so a
later issue adds a section (recording, signing, world files) by adding an
entry; a key no section knows is an error that names it. Paths are relative
to the configuration file. The package, by idea: `settings` (the frozen values a
file becomes), `reader` (the checks that name a key), `world` (the world section),
`sections` (the other sections and the table), `loader` (the file, the document,
the rules across sections). Import from the package. Example (see systemd/avoidd.example.yaml)::

    connection: udpin:0.0.0.0:14550
    autopilot: {flavour: ardupilot, type: copter, sysid: 1, compid: 1}
    world: {scenario: examples/fig7_01_wall.yaml}
    vehicle: from_scenario          # or speed_m_s, max_turn_rate_rad_s (a number or from_autopilot), ...
    mission: point_and_go           # or autopilot
    origin: {lat_deg: 47.397742, lon_deg: 8.545594}   # or home

>>> cfg = parse_config({"connection": "udpin:127.0.0.1:0", "vehicle": {"speed_m_s": 10, "max_turn_rate_rad_s": 0.25},
...                     "target": [500, 0]})
>>> cfg.rates.tick_hz, cfg.setpoint.profile, cfg.limits().step_s
(50.0, 'velocity_yaw_rate', 0.02)
>>> parse_config({"connection": "udpin:127.0.0.1:0", "colour": "red"})  # doctest: +ELLIPSIS
Traceback (most recent call last):
avoidd.errors.InputError: <config>: colour: unknown key (expected one of: ...)
"""

from avoidd.daemon.config.loader import load_config, parse_config
from avoidd.daemon.config.reader import Reader
from avoidd.daemon.config.sections import SECTIONS
from avoidd.daemon.config.settings import (
    FROM_AUTOPILOT,
    AutopilotConfig,
    Config,
    Conformance,
    Failsafe,
    LoggingConfig,
    Rates,
    SetpointConfig,
    VehicleConfig,
    WindConfig,
    WorldConfig,
)
from avoidd.daemon.config.world import WORLD_SOURCES

__all__ = [
    "FROM_AUTOPILOT",
    "SECTIONS",
    "WORLD_SOURCES",
    "AutopilotConfig",
    "Config",
    "Conformance",
    "Failsafe",
    "LoggingConfig",
    "Rates",
    "Reader",
    "SetpointConfig",
    "VehicleConfig",
    "WindConfig",
    "WorldConfig",
    "load_config",
    "parse_config",
]
