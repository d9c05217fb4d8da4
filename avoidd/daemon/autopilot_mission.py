"""The daemon's ``mission: autopilot``: the vehicle's own mission, seen by the supervisor as a point-and-go target.

The mission command is the vehicle's own measured turn rate omega: a synthetic target far ahead on the course the
vehicle is turning onto, at the bearing theta_e + 2 tau omega from the effect state, makes the point-and-go law
(section 4.2) return exactly that rate, so `avoidd.supervisor` is used as it is. While the daemon has the vehicle
(commanding, blind, handing back) the target is frozen on the course the mission was flying when the maneuver
started: that course is what the release rule rolls out.

>>> from avoidd.vehicle import DelayLine, VehicleLimits, VehicleState
>>> lim = VehicleLimits(300.0, 0.3, 0.02, 0.01, 27.0)
>>> x, y = synthetic_target(VehicleState(0.0, 0.0, 0.0), DelayLine(), lim, 0.0)
>>> round(x), round(y)   # 200 r_c straight ahead of the effect state (6 m ahead of the vehicle)
(200006, 0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from avoidd.supervisor import Decision
from avoidd.vehicle import DelayLine, VehicleLimits, VehicleState

__all__ = ["AutopilotTarget", "synthetic_target"]

SYNTHETIC_TARGET_RADII = 200.0  # how far ahead (in turn radii) the autopilot mission's synthetic target lies


def synthetic_target(
    state: VehicleState, line: DelayLine, lim: VehicleLimits, turn_rate_rad_s: float
) -> tuple[float, float]:
    """A target for which point_and_go(effect state) = the vehicle's own turn rate: theta_e + 2 tau omega, with the
    effect state x_e = x(t + T_d) flown from `state` by the commands of `line` (eq. 3.22)."""
    eff, _ = line.advance(state, 0.0, lim.delay_s, lim.speed_m_s)
    rate = max(-lim.max_turn_rate_rad_s, min(lim.max_turn_rate_rad_s, turn_rate_rad_s))
    bearing = eff.heading_rad + 2.0 * lim.step_s * rate
    d = SYNTHETIC_TARGET_RADII * lim.turn_radius_m
    return (eff.x_m + d * math.cos(bearing), eff.y_m + d * math.sin(bearing))


@dataclass(frozen=True)
class AutopilotTarget:
    """The autopilot mission's target: synthetic each tick, frozen from a maneuver's start while the daemon holds
    the vehicle. Immutable: each step returns the next."""

    frozen: tuple[float, float] | None = None

    def target(
        self, holding: bool, state: VehicleState, line: DelayLine, lim: VehicleLimits, turn_rate_rad_s: float
    ) -> tuple[AutopilotTarget, tuple[float, float]]:
        """This tick's target (the frozen one while `holding` the vehicle, else the synthetic one, unfrozen)."""
        if holding and self.frozen is not None:
            return self, self.frozen
        return AutopilotTarget(None), synthetic_target(state, line, lim, turn_rate_rad_s)

    def decided(self, d: Decision, line: DelayLine, lim: VehicleLimits) -> AutopilotTarget:
        """Frozen, when a maneuver starts, on the course the mission was on (`line`: the memory after the tick)."""
        if d.mode.avoiding and self.frozen is None:
            return AutopilotTarget(synthetic_target(d.effect_state, line, lim, 0.0))
        return self
