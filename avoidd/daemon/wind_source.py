"""Where the daemon's wind comes from: the autopilot's estimate, its staleness, the configured fallback, hysteresis.

The supervisor flies a `Wind` (docs/wind.md, A1): an estimate W_0 with an error bound delta_b and
gusts G. This module chooses it, tick by tick, from the configuration's ``wind:`` section
(`avoidd.daemon.config.WindConfig`) and the latest WIND (ArduPilot) or WIND_COV (PX4) message
(`avoidd.daemon.protocol.WindEstimate`), and says when it changed, so that the supervisor is rebuilt.

* ``source: configured``: the configured wind, always.
* ``source: autopilot``: around a fresh estimate E (at most `stale_s` old) the wind flown is
  W_0 = E with delta_b = d + h, where d is the estimate's own error bound
  (`estimate_uncertainty_m_s`, raised to 3 sqrt(var_horiz) when WIND_COV reports a larger one) and h
  the hysteresis. While a later estimate E' with bound d' keeps |E' - W_0| + d' <= delta_b, the
  true steady wind stays within the bound flown and nothing changes; past it (or when d' falls
  below d - h, so the bound may shrink) the wind flown is rebuilt around E'. So the estimate
  may wander by h without a rebuild, and every rebuild has a reason that is logged.
* A message that is not finite or out of range (`WindEstimate.problem`) is refused aloud and does
  not refresh the estimate. With no usable estimate for `stale_s` (or none yet) the daemon flies
  the configured wind if there is one (FALLBACK), and otherwise refuses to engage (REFUSING),
  keeping the last wind it flew for a vehicle it already commands. Never calm air by default.

The states and their one table (`transitions`; the stale row's target is FALLBACK with a configured
wind, REFUSING without one):

==============  ==========  =========
state           fresh       stale
==============  ==========  =========
CONFIGURED      CONFIGURED  CONFIGURED
ESTIMATE        ESTIMATE    (stale target)
FALLBACK        ESTIMATE    FALLBACK
REFUSING        ESTIMATE    REFUSING
==============  ==========  =========

>>> from avoidd.daemon.config import WindConfig
>>> src = WindSource(WindConfig(source="autopilot"))
>>> src.state.value, src.flown, src.refusal
('refusing', None, 'no wind estimate from the autopilot yet')
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from enum import StrEnum
from types import MappingProxyType

from avoidd.daemon.config import WindConfig
from avoidd.daemon.protocol import WindEstimate
from avoidd.wind.model import Wind

log = logging.getLogger("avoidd.wind")

MSG_WIND, MSG_WIND_COV = 168, 231  # ArduPilot's (ardupilotmega) and PX4's (common)
WIND_HZ = 5.0  # asked of the autopilot: ArduPlane grants it (5 Hz in the SITL plane log)
SIGMAS = 3.0  # WIND_COV's variance as an error bound: 3 standard deviations
BAD_REPORT_S = 10.0  # refused messages in a row are logged once, then summed up at most this often


class WindState(StrEnum):
    CONFIGURED = "configured"  # source: configured
    ESTIMATE = "estimate"  # around the autopilot's fresh estimate
    FALLBACK = "fallback"  # the configured wind while the estimate is stale, bad or absent
    REFUSING = "refusing"  # no usable estimate, nothing configured: engagement refused


def wind_streams(cfg: WindConfig | None, flavour: str) -> tuple[tuple[int, float], ...]:
    """The stream to ask for: WIND from ArduPilot, WIND_COV from PX4, at WIND_HZ (none without an autopilot source)."""
    if cfg is None or cfg.source != "autopilot":
        return ()
    return ((MSG_WIND_COV if flavour == "px4" else MSG_WIND, WIND_HZ),)


def transitions(stale_target: WindState) -> MappingProxyType[WindState, MappingProxyType[str, WindState]]:
    """The table, with ESTIMATE's stale row going to `stale_target` (FALLBACK or REFUSING)."""
    c, e, f, r = WindState.CONFIGURED, WindState.ESTIMATE, WindState.FALLBACK, WindState.REFUSING
    rows = {c: {"fresh": c, "stale": c}, e: {"fresh": e, "stale": stale_target}, f: {"fresh": e, "stale": f}}
    rows[r] = {"fresh": e, "stale": r}
    return MappingProxyType({k: MappingProxyType(v) for k, v in rows.items()})


@dataclass(frozen=True, slots=True)
class Estimate:
    """A usable estimate: E (east, north), its error bound d, which message, when received (service clock)."""

    east_m_s: float
    north_m_s: float
    bound_m_s: float
    message: str
    rx_s: float


class WindSource:
    """The wind flown (`flown`), its state, why engagement is refused (`refusal`, "" if it is not)."""

    def __init__(self, cfg: WindConfig) -> None:
        self.cfg = cfg
        self.stale_target = WindState.FALLBACK if cfg.configured is not None else WindState.REFUSING
        self.table = transitions(self.stale_target)
        self.flown: Wind | None = None
        self.reason = ""  # why the wind flown is what it is (for the rebuild's log line)
        self.estimate: Estimate | None = None  # the last usable one
        self.flown_bound_m_s = 0.0  # d at the last rebuild around an estimate
        self._seen: object = None
        self._bad_logged_s = -math.inf
        self._bad_unlogged = 0
        self.refused_messages = 0
        self.rebuilds = 0
        if cfg.source == "configured":
            self.state = WindState.CONFIGURED
            self._fly(cfg.configured, "the configured wind")
        else:
            self.state = self.stale_target
            if self.state is WindState.FALLBACK:
                self._fly(cfg.configured, "the configured wind, until the autopilot's estimate arrives")
        self._changed = self.flown is not None

    @property
    def refusal(self) -> str:
        if self.state is not WindState.REFUSING:
            return ""
        if self.estimate is None:
            return "no wind estimate from the autopilot yet"
        return f"the autopilot's wind estimate is stale (none usable for more than {self.cfg.stale_s:g} s)"

    def update(self, now_s: float, value: WindEstimate | None, rx_s: float | None) -> bool:
        """Take the latest message (`value` received at `rx_s`; the same one again is ignored); True if the wind
        flown changed since the last call (the supervisor must be rebuilt)."""
        if value is not None and value is not self._seen:
            self._seen = value
            self._take(value, now_s if rx_s is None else rx_s)
        e = self.estimate
        fresh = e is not None and now_s - e.rx_s <= self.cfg.stale_s
        old = self.state
        self.state = new = self.table[old]["fresh" if fresh else "stale"]
        if new is WindState.ESTIMATE and e is not None:
            self._follow(e, came_back=old is not WindState.ESTIMATE)
        elif new is not old:
            age = "none received yet" if e is None else f"the last usable one {now_s - e.rx_s:.1f} s old"
            if new is WindState.FALLBACK:
                self._fly(self.cfg.configured, f"the configured wind: no usable estimate from the autopilot ({age})")
                log.warning("wind: no usable estimate from the autopilot (%s): flying the configured wind", age)
            else:
                log.warning(
                    "wind: no usable estimate from the autopilot (%s) and no configured wind: refusing to engage; "
                    "a vehicle already commanded flies on with the last wind (%s)",
                    age,
                    self.flown.describe() if self.flown is not None else "none",
                )
        changed, self._changed = self._changed, False
        return changed

    def _take(self, value: WindEstimate, rx_s: float) -> None:
        if value.problem:
            self.refused_messages += 1
            if rx_s - self._bad_logged_s >= BAD_REPORT_S:
                more = f" ({self._bad_unlogged} more since the last report)" if self._bad_unlogged else ""
                log.warning("wind: %s refused: %s%s; the estimate is not refreshed", value.message, value.problem, more)
                self._bad_logged_s, self._bad_unlogged = rx_s, 0
            else:
                self._bad_unlogged += 1
            return
        bound = self.cfg.estimate_uncertainty_m_s
        if math.isfinite(value.variance_m2_s2) and value.variance_m2_s2 > 0.0:
            bound = max(bound, SIGMAS * math.sqrt(value.variance_m2_s2))
        self.estimate = Estimate(value.east_m_s, value.north_m_s, bound, value.message, rx_s)

    def _follow(self, e: Estimate, came_back: bool) -> None:
        """Rebuild around `e` when it left the bound flown, when its own bound shrank by more than h, or on return."""
        w, h = self.flown, self.cfg.hysteresis_m_s
        if w is not None and not came_back:
            moved = math.hypot(e.east_m_s - w.east_m_s, e.north_m_s - w.north_m_s)
            if moved + e.bound_m_s <= w.uncertainty_m_s and e.bound_m_s >= self.flown_bound_m_s - h:
                return
            why = f"the estimate moved {moved:.2f} m/s from the one flown (bound {e.bound_m_s:.2f}, hysteresis {h:g})"
        else:
            why = "the autopilot's estimate" + (" is fresh again" if came_back and w is not None else "")
        cfg = self.cfg
        self.flown_bound_m_s = e.bound_m_s
        self._fly(Wind(e.east_m_s, e.north_m_s, cfg.gust_m_s, cfg.gust_rise_s, e.bound_m_s + h), f"{why} ({e.message})")

    def _fly(self, wind: Wind | None, reason: str) -> None:
        self.flown, self.reason, self._changed = wind, reason, True
        self.rebuilds += 1
