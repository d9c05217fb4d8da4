"""Replay in wind: the logged WIND (ArduPilot) or WIND_COV (PX4) flown as the daemon would fly it (docs/wind.md).

When the log holds the autopilot's wind estimate, the replay's supervisor is the one the daemon
with ``wind: {source: autopilot}`` would run: the estimate's messages go through the daemon's own
`avoidd.daemon.wind_source.WindSource` (staleness, refused messages, hysteresis), each wind flown
is derived with `avoidd.wind.derive` (R_w, eps_w, lemma 2's margins), and the state given to the
supervisor is the ground track, its angle the course of the logged ground velocity. The gusts,
their rise time and the configured fallback are the world scenario's ``wind:`` block when it has
one; otherwise gusts 0 and no fallback (a stale estimate then stops the ticks, as the daemon would
refuse to engage). A log with no wind message is replayed in calm air, and summary.json says so.
"""

from __future__ import annotations

from typing import Any

from avoidd.daemon.config import WindConfig
from avoidd.daemon.protocol import Stats, WindEstimate, decode
from avoidd.daemon.wind_source import WindSource
from avoidd.errors import InputError
from avoidd.vehicle import VehicleLimits
from avoidd.wind.margins import TrackMargins, WindLimits, default_tolerance_m, derive
from avoidd.wind.model import Wind

MAX_FLOWN_LISTED = 100  # summary.json lists at most this many winds flown (and counts them all)


def replay_wind_config(scenario_wind: Wind | None) -> WindConfig:
    """The daemon's wind section the replay acts as: the scenario's gusts and wind (fallback), or none."""
    if scenario_wind is None:
        return WindConfig(source="autopilot")
    w = scenario_wind
    return WindConfig("autopilot", w, w.gust_m_s, w.gust_rise_s, max(1.0, w.uncertainty_m_s))


class ReplayWind:
    """The logged wind, the limits flown in it, and what summary.json says of it."""

    def __init__(self, airframe: VehicleLimits, scenario_wind: Wind | None) -> None:
        self.airframe = airframe
        self.source = WindSource(replay_wind_config(scenario_wind))
        self.limits: WindLimits | None = None
        self.messages = 0
        self.message_kind = ""
        self.flown: list[dict[str, Any]] = []
        self.changes = 0
        self.infeasible_ticks = 0
        self.refused_ticks = 0
        self.max_estimate_m_s = 0.0
        self._latest: WindEstimate | None = None
        self._latest_t = 0.0
        self._stats = Stats()

    @property
    def active(self) -> bool:
        """The log has a wind message (from the replayed autopilot): the flight is replayed in wind."""
        return self.messages > 0

    def message(self, kind: str, msg: Any, t_s: float) -> None:
        """A WIND or WIND_COV message of the replayed autopilot, at log time `t_s`."""
        ev = decode(kind, msg, None, self._stats)
        if not isinstance(ev, WindEstimate):  # pragma: no cover - decode answers these two with an estimate
            return
        self.messages += 1
        self.message_kind = kind
        self._latest, self._latest_t = ev, t_s
        if not ev.problem:
            self.max_estimate_m_s = max(self.max_estimate_m_s, (ev.east_m_s**2 + ev.north_m_s**2) ** 0.5)

    def at(self, now_s: float, t0_s: float) -> tuple[VehicleLimits, TrackMargins] | None | bool:
        """This tick's limits: new ones (rebuild), True (unchanged), or None (no tick: no wind, or infeasible)."""
        changed = self.source.update(now_s, self._latest, self._latest_t)
        w = self.source.flown
        if self.source.refusal or w is None:
            self.refused_ticks += 1
            return None
        if changed or self.limits is None:
            tol = max(self.airframe.tolerance_m, default_tolerance_m(self.airframe, w))  # eps at least eps_w
            try:
                wl = derive(self.airframe, w, tol)
            except InputError as e:
                self.infeasible_ticks += 1
                self._note(now_s - t0_s, w, None, f"infeasible: {e.message}")
                return None
            self.limits = wl
            self._note(now_s - t0_s, w, wl, self.source.reason)
            return wl.track, wl.margins
        return True

    def _note(self, t_s: float, w: Wind, wl: WindLimits | None, why: str) -> None:
        self.changes += 1
        if len(self.flown) >= MAX_FLOWN_LISTED:
            return
        entry: dict[str, Any] = {"t_s": round(t_s, 3), "wind": w.describe(), "max_wind_m_s": round(w.max_speed_m_s, 3)}
        if wl is not None:
            entry |= {"turn_radius_m": round(wl.turn_radius_m, 3), "tolerance_m": round(wl.tolerance_m, 3),
                      "margin_max_m": round(wl.margins.margin_max_m, 3)}  # fmt: skip
        self.flown.append(entry | {"why": why})

    def summary(self) -> dict[str, Any]:
        if not self.active:
            return {"source": "none: the log has no WIND or WIND_COV; replayed in calm air"}
        return {
            "source": f"{self.message_kind} (the autopilot's estimate)",
            "messages": self.messages,
            "refused_messages": self.source.refused_messages,
            "max_estimate_m_s": round(self.max_estimate_m_s, 3),
            "winds_flown": self.changes,
            "flown": self.flown,
            "ticks_without_a_usable_wind": self.refused_ticks,
            "ticks_with_no_feasible_maneuver": self.infeasible_ticks,
        }
