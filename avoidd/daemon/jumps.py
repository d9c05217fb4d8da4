"""Jumps: a sample the vehicle cannot have flown to from the one before (docs/link.md, "A jump is a departure").

Between two samples taken at t1 and t2 the vehicle moves at most U_max |t2 - t1| and turns at most
omega_bound |t2 - t1|, and each reading may wander by the stated noise, so

    |p2 - p1| > U_max |t2 - t1| + position_noise_m                       is a position jump,
    |wrap(theta2 - theta1)| > omega_bound |t2 - t1| + heading_noise_rad  is a heading jump.

A jump moves the centres of the maneuver circles, c = p + r_c (-sin theta, cos theta) (definition 24):
a position jump of d by up to d + U_max |t2 - t1|, a heading jump of delta by the chord
2 r_c sin(|delta| / 2). `Jump.centre_shift_m` is that distance; the conformance watch widens epsilon by it
(at most r_c), or refuses to engage.

>>> w = JumpWatch(JumpBounds(speed_m_s=10.0, turn_rate_rad_s=0.5, position_noise_m=5.0, heading_noise_rad=0.1,
...                          turn_radius_m=20.0))
>>> w.position(0.00, 0.0, 0.0) is None, w.position(0.05, 0.5, 0.0) is None   # the first; then 0.5 m in 50 ms
(True, True)
>>> print(w.position(0.10, 0.5, 20.0).describe())                            # then 20 m in 50 ms
position jumped 20.0 m in 0.050 s (the vehicle flies at most 0.5 m in that time, 5.0 m of noise allowed)
>>> w.heading(0.0, 3.1) is None, w.heading(0.05, -3.1) is None               # across +-pi: 0.08 rad, no jump
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from avoidd.vehicle import wrap_angle


@dataclass(frozen=True, slots=True)
class JumpBounds:
    """U_max (m/s), omega_bound (rad/s), the noise allowed between two samples, and r_c (m)."""

    speed_m_s: float
    turn_rate_rad_s: float
    position_noise_m: float
    heading_noise_rad: float
    turn_radius_m: float


@dataclass(frozen=True, slots=True)
class Jump:
    """A pair of samples the vehicle cannot have flown between (sizes in m, or rad for the heading)."""

    quantity: str  # "position" or "heading"
    size: float
    dt_s: float
    flyable: float  # what the vehicle can fly (m) or turn (rad) in dt_s
    noise: float
    centre_shift_m: float

    def describe(self) -> str:
        if self.quantity == "position":
            return (
                f"position jumped {self.size:.1f} m in {self.dt_s:.3f} s (the vehicle flies at most "
                f"{self.flyable:.1f} m in that time, {self.noise:.1f} m of noise allowed)"
            )
        return (
            f"heading jumped {math.degrees(self.size):.1f} deg in {self.dt_s:.3f} s (the vehicle turns at most "
            f"{math.degrees(self.flyable):.1f} deg in that time, {math.degrees(self.noise):.1f} deg of noise allowed)"
        )


@dataclass
class JumpWatch:
    """The last position and heading sample (service-clock time), and the test of each new one against it."""

    bounds: JumpBounds
    _position: tuple[float, float, float] | None = None  # (t, x, y)
    _heading: tuple[float, float] | None = None  # (t, theta)
    _seen: tuple[Any, Any] = (None, None)  # the (position, attitude) telemetry samples already tested

    def new_samples(self, pos: Any, att: Any, t_pos_s: float, t_att_s: float, heading: bool) -> list[Jump]:
        """The jumps of the telemetry samples (`.value` a Position / Attitude) not tested yet: each new position
        (and attitude, if `heading`) against the last, at its sample time."""
        found = []
        if pos is not None and pos is not self._seen[0]:
            found.append(self.position(t_pos_s, pos.value.x_m, pos.value.y_m))
        if heading and att is not None and att is not self._seen[1]:
            found.append(self.heading(t_att_s, att.value.heading_rad))
        self._seen = (pos, att)
        return [j for j in found if j is not None]

    def position(self, t_s: float, x_m: float, y_m: float) -> Jump | None:
        """The jump from the last position sample to this one, or None (also for the first)."""
        last, self._position = self._position, (t_s, x_m, y_m)
        if last is None:
            return None
        b = self.bounds
        dt = abs(t_s - last[0])  # samples may arrive out of order
        d = math.hypot(x_m - last[1], y_m - last[2])
        flyable = b.speed_m_s * dt
        if d <= flyable + b.position_noise_m:
            return None
        return Jump("position", d, dt, flyable, b.position_noise_m, d + flyable)

    def heading(self, t_s: float, heading_rad: float) -> Jump | None:
        """The jump from the last heading sample to this one, or None (also for the first)."""
        last, self._heading = self._heading, (t_s, heading_rad)
        if last is None:
            return None
        b = self.bounds
        dt = abs(t_s - last[0])
        delta = abs(wrap_angle(heading_rad - last[1]))
        flyable = b.turn_rate_rad_s * dt
        if delta <= flyable + b.heading_noise_rad:
            return None
        shift = 2.0 * b.turn_radius_m * math.sin(min(math.pi, delta + flyable) / 2.0)
        return Jump("heading", delta, dt, flyable, b.heading_noise_rad, shift)
