"""The control tick in wind: the wind flown, the supervisor's limits and margins for it, the ground track in and out.

`WindControl` is what `avoidd.daemon.control.Controller` holds when the configuration has a
``wind:`` section (None in calm air, where nothing changes). Each tick it

1. takes the latest WIND / WIND_COV (`avoidd.daemon.wind_source.WindSource`: staleness, refused
   messages, the configured fallback, hysteresis) and, when the wind flown changed, derives its
   limits with `avoidd.wind.derive` (R_w, eps_w, TrackMargins) and says so at INFO with the numbers;
   the controller then rebuilds the supervisor around them (`supervisor_limits`);
2. gives the supervisor the ground track (x, y, course) and the track's rate
   (`avoidd.daemon.wind_track`), and the conformance watch the airspeed |v - W_est| (the ground speed
   is not the model's U in wind);
3. turns the supervisor's command (a curvature written as a turn rate at U) into the heading rate the
   autopilot is sent, (W1) at the effect state in the measured wind.

Where the wind makes no maneuver feasible (W_max at or above U, gusts faster than the airframe
can follow, eps below half a ground step), `derive` refuses it: the controller refuses to engage,
with `refusal` saying why, and a vehicle already commanded flies on with the last feasible limits,
logged as an error: the guarantee does not hold in a wind outside them (docs/wind.md, section 12).
"""

from __future__ import annotations

import logging
import math

from avoidd.daemon.config import Config
from avoidd.daemon.protocol import Attitude, Position, WindEstimate
from avoidd.daemon.wind_source import WindSource
from avoidd.daemon.wind_track import WindMeter, course_rate, ground_track, heading_rate_to_send
from avoidd.errors import InputError
from avoidd.vehicle import VehicleLimits, VehicleState, wrap_angle
from avoidd.wind.margins import TrackMargins, WindLimits, default_tolerance_m, derive

log = logging.getLogger("avoidd.wind")


class WindControl:
    """The wind's part of the controller; `airframe` is the vehicle as it flies (U, omega_max, T_d, tau, eps)."""

    def __init__(self, cfg: Config, airframe: VehicleLimits) -> None:
        assert cfg.wind is not None
        self.source = WindSource(cfg.wind)
        self.meter = WindMeter()
        # eps: `auto` follows the wind ((T_d + 7 tau)(U + W_max)) plus whatever the conformance watch adds to the
        # airframe's; a configured eps (or the scenario's own number) stays as given.
        self.auto_tolerance = cfg.vehicle_config().tolerance_m is None
        self.base_tolerance_m = airframe.tolerance_m
        self.limits: WindLimits | None = None
        self.infeasible = ""
        self.nose = (0.0, 0.0, 0.0)  # (heading at the attitude sample, its rate, the sample's time)
        self.track_rate_rad_s = 0.0  # the measured course rate as a turn rate at U (curvature times U)
        self._seen_position: object = None
        self._last_course = (0.0, 0.0)  # (tick time, the effect state's course) of the last decision
        self.derive(airframe)
        if self.refusal:
            log.warning("wind (source %s): %s: refusing to engage until a wind is known", cfg.wind.source, self.refusal)

    # ---------------------------------------------------------------- the wind flown and its limits

    @property
    def refusal(self) -> str:
        """Why the controller may not engage in this wind ("" if it may)."""
        if self.infeasible:
            return self.infeasible
        if self.source.refusal:
            return self.source.refusal
        return "" if self.limits is not None else "no wind known"

    def update(self, now_s: float, wind: WindEstimate | None, rx_s: float | None, airframe: VehicleLimits) -> bool:
        """The latest wind message in; True when the supervisor must be rebuilt around new limits."""
        return self.source.update(now_s, wind, rx_s) and self.derive(airframe)

    def derive(self, airframe: VehicleLimits) -> bool:
        """The limits of the wind flown for `airframe`; True if they changed (False: unchanged or infeasible)."""
        w = self.source.flown
        if w is None:
            return False
        widened = airframe.tolerance_m - self.base_tolerance_m
        tol = default_tolerance_m(airframe, w) + widened if self.auto_tolerance else airframe.tolerance_m
        try:
            wl = derive(airframe, w, tol)
        except InputError as e:
            if not self.infeasible:
                last = self.limits
                keep = "" if last is None else f"; flying on with the last feasible limits ({_numbers(last)})"
                log.error("wind: %s: no avoidance maneuver is feasible (%s): refusing to engage%s", w.describe(),
                          e.message, keep)  # fmt: skip
            self.infeasible = f"no avoidance maneuver is feasible in {w.describe()}: {e.message}"
            return False
        if self.infeasible:
            log.info("wind: a maneuver is feasible again")
        self.infeasible = ""
        old, self.limits = self.limits, wl
        if old is not None and (old.wind, old.track, old.margins) == (wl.wind, wl.track, wl.margins):
            return False
        was = "" if old is None else f" (were {_numbers(old)})"
        log.info("wind: %s, W_max %.2f m/s (%s): supervisor built for %s%s", w.describe(), w.max_speed_m_s,
                 self.source.reason, _numbers(wl), was)  # fmt: skip
        return True

    def supervisor_limits(self, airframe: VehicleLimits) -> tuple[VehicleLimits, TrackMargins | None]:
        """What the supervisor is given: the ground track's limits and lemma 2's margins (the airframe's until a
        wind is known, with engagement refused meanwhile)."""
        if self.limits is None:
            return airframe, None
        if self.limits.airframe != airframe:
            self.derive(airframe)
        assert self.limits is not None
        return self.limits.track, self.limits.margins

    def ground_speed_max_m_s(self, airframe: VehicleLimits) -> float:
        """U + W_max: the fastest the vehicle crosses the ground (jump bounds)."""
        w = self.source.flown
        return airframe.speed_m_s + (w.max_speed_m_s if w is not None else 0.0)

    # ---------------------------------------------------------------- the boundary

    def measured(
        self, pos: Position, att: Attitude, t_pos: float, t_att: float, now_s: float, airspeed_m_s: float
    ) -> VehicleState:
        """The ground track at `now_s` from a position sample (at t_pos) and an attitude sample (at t_att)."""
        heading = wrap_angle(att.heading_rad + att.turn_rate_rad_s * (t_pos - t_att))
        self.nose = (att.heading_rad, att.turn_rate_rad_s, t_att)
        if pos is not self._seen_position and self.source.flown is not None:
            self._seen_position = pos
            self.meter.observe(t_pos, pos.vx_m_s, pos.vy_m_s, heading, airspeed_m_s, self.source.flown)
        v = max(pos.speed_m_s, 1e-6)
        self.track_rate_rad_s = course_rate(heading, att.turn_rate_rad_s, airspeed_m_s, pos.vx_m_s, pos.vy_m_s)
        self.track_rate_rad_s *= airspeed_m_s / v
        age = max(0.0, now_s - t_pos)
        return ground_track(pos.x_m, pos.y_m, pos.vx_m_s, pos.vy_m_s, heading, att.turn_rate_rad_s, airspeed_m_s, age)

    def airspeed_m_s(self, pos: Position) -> float:
        """|v - W_est|: the speed through the air as far as the wind flown knows it (what conformance checks)."""
        w = self.source.flown
        if w is None:
            return pos.speed_m_s
        return math.hypot(pos.vx_m_s - w.east_m_s, pos.vy_m_s - w.north_m_s)

    def nose_heading_rad(self, now_s: float) -> float:
        """The heading (where the nose points) at `now_s`, for the setpoint's frame."""
        h, rate, t = self.nose
        return wrap_angle(h + rate * (now_s - t))

    def heading_rate(self, omega_cmd_rad_s: float, effect_state: VehicleState, now_s: float, airspeed: float) -> float:
        """The heading rate that holds the supervisor's curvature omega_cmd / U from its effect state (W1)."""
        self._last_course = (now_s, effect_state.heading_rad)
        m = self.meter
        return heading_rate_to_send(omega_cmd_rad_s / airspeed, effect_state.heading_rad, airspeed, m.wind_m_s,
                                    m.rate_m_s2)  # fmt: skip

    def blind_heading_rate(self, side: float, now_s: float, airspeed: float) -> float | None:
        """BLIND (telemetry stale): the full track turn of `side`, on the course predicted from the last decision
        at the nominal speed, in the last wind measured: open loop, not covered by the guarantee (None: no wind
        known, so the calm full turn)."""
        if self.limits is None:
            return None
        t, chi = self._last_course
        w = self.limits.track.max_turn_rate_rad_s
        m = self.meter
        return heading_rate_to_send(side / self.limits.turn_radius_m, chi + side * w * (now_s - t), airspeed,
                                    m.wind_m_s, m.rate_m_s2)  # fmt: skip

    def summary(self) -> dict[str, object]:
        """The wind as flown, for status lines and tests."""
        wl = self.limits
        return {
            "state": self.source.state.value,
            "wind": None if self.source.flown is None else self.source.flown.describe(),
            "turn_radius_m": None if wl is None else round(wl.turn_radius_m, 3),
            "refused_messages": self.source.refused_messages,
            "refusal": self.refusal,
        }


def _numbers(wl: WindLimits) -> str:
    return (
        f"R_w {wl.turn_radius_m:.1f} m, eps {wl.tolerance_m:.2f} m, M_max {wl.margins.margin_max_m:.2f} m, "
        f"ground speed {wl.ground_speed_min_m_s:.1f}-{wl.ground_speed_max_m_s:.1f} m/s"
    )
