"""The sections of a configuration file: key -> (Config field, parser), one small parser per section.

`SECTIONS` is the table `parse_config` reads a document by: a later issue adds a section (recording,
signing, world files) by adding an entry; a key no section knows is an error that names it. The world
section's parser is `avoidd.daemon.config.world`'s.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, NoReturn

from avoidd.daemon.arming import RULES, ArmingConfig
from avoidd.daemon.config.reader import Reader
from avoidd.daemon.config.settings import (
    FROM_AUTOPILOT,
    MISSIONS,
    AutopilotConfig,
    Conformance,
    Failsafe,
    LoggingConfig,
    Rates,
    SetpointConfig,
    VehicleConfig,
)
from avoidd.daemon.config.wind import wind_section
from avoidd.daemon.config.world import world_section
from avoidd.daemon.protocol import Autopilot, VehicleType
from avoidd.daemon.recording import RecordingConfig
from avoidd.daemon.transport import parse_connection
from avoidd.files.signing import SigningConfig, read_key_file


def _autopilot(r: Reader, v: Any) -> AutopilotConfig:
    return r.section(
        v,
        "autopilot",
        AutopilotConfig,
        {
            "flavour": lambda x, k: Autopilot(r.choice(x, k, ("ardupilot", "px4"))),
            "type": lambda x, k: VehicleType(r.choice(x, k, ("copter", "plane", "rover"))),
            "sysid": lambda x, k: r.integer(x, k, 1, 255),
            "compid": lambda x, k: r.integer(x, k, 0, 255),
        },
    )


def _vehicle(r: Reader, v: Any) -> VehicleConfig | None:
    if v == "from_scenario":
        return None
    m = r.mapping(v, "vehicle", {"speed_m_s", "max_turn_rate_rad_s", "delay_s", "tolerance_m"})
    for k in ("speed_m_s", "max_turn_rate_rad_s"):
        if k not in m:
            raise r.fail(f"vehicle.{k}", "is required (or write vehicle: from_scenario)")
    w = m["max_turn_rate_rad_s"]
    tol = m.get("tolerance_m", "auto")
    return VehicleConfig(
        r.number(m["speed_m_s"], "vehicle.speed_m_s", positive=True),
        None if w == FROM_AUTOPILOT else r.number(w, "vehicle.max_turn_rate_rad_s", positive=True),
        r.number(m.get("delay_s", 0.0), "vehicle.delay_s", minimum=0.0),
        None if tol == "auto" else r.number(tol, "vehicle.tolerance_m", positive=True),
    )


def _origin(r: Reader, v: Any) -> tuple[float, float, float] | None:
    if v == "home":
        return None
    m = r.mapping(v, "origin", {"lat_deg", "lon_deg", "alt_m"})
    for k in ("lat_deg", "lon_deg"):
        if k not in m:
            raise r.fail(f"origin.{k}", "is required (or write origin: home)")
    lat, lon = r.number(m["lat_deg"], "origin.lat_deg"), r.number(m["lon_deg"], "origin.lon_deg")
    if not -90 <= lat <= 90:
        raise r.fail("origin.lat_deg", f"must be in -90..90, got {lat:g}")
    if not -180 <= lon <= 180:
        raise r.fail("origin.lon_deg", f"must be in -180..180, got {lon:g}")
    return (lat, lon, r.number(m.get("alt_m", 0.0), "origin.alt_m"))


def _signing(r: Reader, v: Any) -> SigningConfig:
    """MAVLink 2 signing: the key file (raw, hex or base64; chmod 600), this link's id, unsigned frames or not."""
    m = r.mapping(v, "signing", {"key_file", "link_id", "allow_unsigned"})
    if "key_file" not in m:
        raise r.fail("signing.key_file", "is required (a file holding the 32-byte key)")
    path = r.path(m["key_file"], "signing.key_file")
    key = read_key_file(path, f"{r.source}: signing.key_file")
    link_id = r.integer(m.get("link_id", 0), "signing.link_id", 0, 255)
    allow = r.boolean(m.get("allow_unsigned", False), "signing.allow_unsigned")
    return SigningConfig(path, key, link_id, allow)


def _target(r: Reader, v: Any) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise r.fail("target", f"must be [x_east_m, y_north_m], got {v!r}")
    return (r.number(v[0], "target[0]"), r.number(v[1], "target[1]"))


def _logging(r: Reader, v: Any) -> LoggingConfig:
    return r.section(
        v,
        "logging",
        LoggingConfig,
        {
            "level": lambda x, k: r.choice(x, k, ("debug", "info", "warning", "error")),
            "file": lambda x, k: None if x is None else _log_file(r, x, k),
        },
    )


def _log_file(r: Reader, v: Any, key: str) -> Path:
    """A log file the daemon will be able to open for appending (checked now, so check-config says so)."""
    p = r.path(v, key)
    if p.exists() and not p.is_file():
        raise r.fail(key, f"{p} exists and is not a regular file")
    if not p.parent.is_dir():
        raise r.fail(key, f"the directory {p.parent} does not exist")
    if not os.access(p if p.exists() else p.parent, os.W_OK):
        raise r.fail(key, f"{p if p.exists() else p.parent} is not writable")
    return p


def _mavsdk_url(r: Reader, v: Any, key: str) -> str:
    """MAVSDK's connection URL (MAVSDK parses it, so only its URL form): udpin://HOST:PORT, tcpout://, serial://..."""
    if not isinstance(v, str) or "://" not in v:
        raise r.fail(key, f"must be a MAVSDK URL such as udpin://0.0.0.0:14541, got {v!r}")
    parse_connection(v, f"{r.source}: {key}")  # the same checks as `connection`'s (avoidd.daemon.endpoints)
    return v


def _pos(r: Reader) -> Callable[[Any, str], float]:
    return lambda x, k: r.number(x, k, positive=True)


def _auto(r: Reader, v: Any, key: str, word: str, maximum: float | None = None) -> float | None:
    """A positive number, or `word` (auto, from_autopilot): None."""
    if v == word:
        return None
    x = r.number(v, key, positive=True)
    if maximum is not None and x > maximum:
        raise r.fail(key, f"must be at most {maximum:g} (or {word}), got {x:g}")
    return x


def _fraction(r: Reader, v: Any, key: str) -> float:
    x = r.number(v, key, positive=True)
    if x >= 1.0:
        raise r.fail(key, f"must be below 1 (a fraction of the tolerance), got {x:g}")
    return x


def _gone(r: Reader, key: str, why: str) -> NoReturn:
    raise r.fail(key, f"is no longer used: {why} (see docs/fixed_wing.md)")


# key -> (Config field, parser). Add a section here; unknown keys stay an error.
SECTIONS: dict[str, tuple[str, Callable[[Reader, Any], Any]]] = {
    "connection": ("endpoint", lambda r, v: parse_connection(v, f"{r.source}: connection")),
    "autopilot": ("autopilot", _autopilot),
    "own_sysid": ("own_sysid", lambda r, v: r.integer(v, "own_sysid", 1, 255)),
    "vehicle": ("vehicle", _vehicle),
    "mission": ("mission", lambda r, v: r.choice(v, "mission", MISSIONS)),
    "arming": (
        "arming",
        lambda r, v: r.section(
            v,
            "arming",
            ArmingConfig,
            {"rule": lambda x, k: r.choice(x, k, RULES), "gcs_sysid": lambda x, k: r.integer(x, k, 1, 255)},
        ),
    ),
    "target": ("target", _target),
    "world": ("world", world_section),
    "origin": ("origin", _origin),
    "position_source": ("position_source", lambda r, v: r.choice(v, "position_source", ("global", "local"))),
    "rates": (
        "rates",
        lambda r, v: r.section(v, "rates", Rates, {"tick_hz": _pos(r), "heartbeat_hz": _pos(r)}),
    ),
    "setpoint": (
        "setpoint",
        lambda r, v: r.section(
            v,
            "setpoint",
            SetpointConfig,
            {
                "profile": lambda x, k: r.choice(x, k, ("velocity_yaw_rate", "bank_angle", "heading")),
                "frame": lambda x, k: r.choice(x, k, ("body_ned", "local_ned")),
                "backend": lambda x, k: r.choice(x, k, ("pymavlink", "mavsdk")),
                "mavsdk_address": lambda x, k: _mavsdk_url(r, x, k),
                "turn_efficiency": lambda x, k: _auto(r, x, k, "auto", maximum=1.5),
                "guided_p": lambda x, k: _auto(r, x, k, FROM_AUTOPILOT),
                "heading_lead_s": lambda x, k: _gone(r, k, "the heading target is derived from GUIDED_P"),
            },
        ),
    ),
    "failsafe": (
        "failsafe",
        lambda r, v: r.section(
            v,
            "failsafe",
            Failsafe,
            {
                "telemetry_timeout_s": _pos(r),
                "heartbeat_timeout_s": _pos(r),
                "send_failure_timeout_s": _pos(r),
                "takeover_timeout_s": _pos(r),
                "latency_budget_s": _pos(r),
            },
        ),
    ),
    "conformance": (
        "conformance",
        lambda r, v: r.section(
            v,
            "conformance",
            Conformance,
            {
                "speed_tolerance": _pos(r),
                "turn_rate_tolerance": _pos(r),
                "crab_tolerance_rad": _pos(r),
                "window_s": _pos(r),
                "on_departure": lambda x, k: r.choice(x, k, ("widen", "refuse")),
                "close_rate_loop": r.boolean,
                "recover_below": lambda x, k: _fraction(r, x, k),
                "recover_time_constant_s": _pos(r),
                "accel_m_s2": lambda x, k: _auto(r, x, k, "auto"),
                "position_noise_m": _pos(r),  # jumps (docs/link.md)
                "heading_noise_rad": _pos(r),  # jumps
            },
        ),
    ),
    "logging": ("logging", _logging),
    "wind": ("wind", wind_section),  # docs/wind.md, section 12
    "signing": ("signing", _signing),
    "recording": (
        "recording",
        lambda r, v: r.section(
            v,
            "recording",
            RecordingConfig,
            {"enabled": r.boolean, "dir": lambda x, k: r.path(x, k), "max_file_mb": _pos(r), "max_total_mb": _pos(r)},
        ),
    ),
}
