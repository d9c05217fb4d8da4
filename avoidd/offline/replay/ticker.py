"""Fixed-rate ticks on latest-value slots, as the daemon runs them, over a recorded flight.

In wind (`avoidd.offline.replay.wind`) each tick takes the wind flown (the supervisor rebuilt when it
changes), the state is the ground track (its angle the course of the logged ground velocity), and a
tick without a usable wind, or in a wind no maneuver can hold, is not run (the daemon would not engage).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

from avoidd.frames import heading_from_yaw, yaw_rate_from_turn_rate
from avoidd.offline.replay.result import ReplayResult
from avoidd.supervisor.modes import Mode
from avoidd.supervisor.supervisor import Supervisor
from avoidd.vehicle import VehicleState

STALE_S = 1.0
HEADING_TARGET_M = 10_000.0


class Ticker:
    """Fixed-rate ticks every tau on the latest-value slots, as the daemon runs them."""

    def __init__(self, res: ReplayResult, target: tuple[float, float] | None) -> None:
        self.res = res
        self.target = target
        self.tau = res.world.limits.step_s
        self.sup: Supervisor | None = None
        self.mem: Any = None
        self.pos: tuple[float, float] | None = None
        self.pos_t = -math.inf
        self.yaw: float | None = None
        self.hdg_yaw: float | None = None
        self.next_tick: float | None = None
        self.fresh = False
        self.last_mode = Mode.STANDBY
        self.armed = False
        self.always = False
        self.wind: Any = None  # ReplayWind: the logged wind (active when the log has one)
        self.velocity: tuple[float, float] | None = None  # the latest ground velocity (east, north), m/s

    def arm(self, armed: bool) -> None:
        """Ticks run while the vehicle is armed (the daemon commands no disarmed vehicle)."""
        if armed != self.armed:
            self.armed = armed
            self.fresh = False
            self.next_tick = None

    def fix(self, xy: tuple[float, float], t: float) -> None:
        """A new position in the slot; the first, or the first after a gap, restarts the tick clock."""
        self.pos, self.pos_t = xy, t
        self.res.positions_used += 1
        if self.next_tick is None or t - self.next_tick > STALE_S:
            self.next_tick = t

    def until(self, t: float) -> None:
        """Every tick due before t, each on the slots as they were then."""
        res, sup, tau = self.res, self.sup, self.tau
        if sup is None or self.next_tick is None or self.pos is None or not (self.armed or self.always):
            return
        while self.next_tick < t:
            now = self.next_tick
            self.next_tick = now + tau
            if now - self.pos_t > STALE_S:
                self.fresh = False  # the fix went stale: wait for the next one
                self.next_tick = None
                return
            y = self.yaw if self.yaw is not None else self.hdg_yaw
            if y is None:
                continue
            if not self.fresh:
                res.restarts += 1 if res.ticks else 0
                self.mem = sup.initial_state()
                self.fresh = True
            heading = heading_from_yaw(y)
            if self.wind is not None and self.wind.active:  # wind: its limits, and the course, not the heading
                got = self.wind.at(now, res.stats.first_t_s or 0.0)
                if got is None:
                    continue
                if got is not True:
                    self.sup = sup = replace(sup, limits=got[0], wind=got[1])
                    self.mem = Supervisor.forget_neighbourhood(self.mem)
                v = self.velocity
                if v is not None and math.hypot(*v) > 0.05 * sup.limits.speed_m_s:
                    heading = math.atan2(v[1], v[0])
            x_m, y_m = self.pos
            s = sup
            if self.target is None:
                aim = (x_m + HEADING_TARGET_M * math.cos(heading), y_m + HEADING_TARGET_M * math.sin(heading))
                s = replace(sup, target=aim)
            self.mem, d = s.step(self.mem, VehicleState(x_m, y_m, heading), now)
            res.ticks += 1
            res.mode_time_s[d.mode.value] = res.mode_time_s.get(d.mode.value, 0.0) + tau
            yaw_rate = yaw_rate_from_turn_rate(d.omega_cmd_rad_s)
            res.track.append((now, x_m, y_m, d.mode.value))
            if d.mode.avoiding:
                res.commands.append((now, x_m, y_m, yaw_rate, d.mode.value, d.clearance_m))
            if d.mode is not self.last_mode:
                res.transitions.append(
                    {
                        "t_s": now,
                        "from": self.last_mode.value,
                        "to": d.mode.value,
                        "event": d.event.value,
                        "x_m": round(x_m, 2),
                        "y_m": round(y_m, 2),
                        "yaw_rate_cmd_cw_rad_s": round(yaw_rate, 4),  # MAVLink's sign, as decisions.csv
                    }
                )
                self.last_mode = d.mode
