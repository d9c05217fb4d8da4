"""The simulated airframe in wind (docs/wind.md): what `simulate` flies when the scenario has a ``wind:`` block.

    dp/dt = U e(theta) + W(t),  dtheta/dt = omega,  |omega| <= omega_max,
    W(t) = W_s + g(t),  g linear between samples (Dryden-like, avoidd.wind.gusts).

The supervisor's command is a ground-track curvature written as a turn rate at the nominal
speed (kappa = omega_cmd / U); it takes effect T_d after it is issued, as in calm air. The
plant holds it as a track controller would (assumption A3): the heading rate is (W1) from
what it measures (heading, ground velocity, the wind's rate of change), saturated at
omega_max, so if the derivation were wrong the saturation would show as a track that does
not curve as commanded. Integrated by classical Runge-Kutta, SUBSTEPS per step, split where a
delayed command takes effect. The supervisor is given (x, y, course), the trajectory records
the heading.
"""

from __future__ import annotations

import math

from avoidd.vehicle import DelayLine, VehicleLimits, VehicleState
from avoidd.wind.gusts import GustModel, gust_samples
from avoidd.wind.gusts import true_steady_wind as _true_steady
from avoidd.wind.margins import WindLimits
from avoidd.wind.triangle import course_of, heading_for_course, heading_rate_for_curvature

SUBSTEPS = 2  # Runge-Kutta steps per tick: at omega tau <= 0.01 its error is far below a millimetre a flight


def true_steady_wind(wl: WindLimits, seed: int) -> tuple[float, float]:
    """W_s: the estimate, off by the whole uncertainty delta in a direction drawn from `seed` (A1)."""
    return _true_steady(wl.wind, seed)


class WindPlant:
    """The airframe in wind, stepped by `advance`; `measured` is what the supervisor is given."""

    def __init__(self, course_start: VehicleState, wl: WindLimits, seed: int, n_steps: int) -> None:
        air: VehicleLimits = wl.airframe
        self.airspeed = air.speed_m_s
        self.max_rate = air.max_turn_rate_rad_s
        self.delay = air.delay_s
        self.step = air.step_s
        self.nominal = wl.track.speed_m_s  # V_n: the supervisor's rate / V_n is the curvature
        self.steady = true_steady_wind(wl, seed)
        model = GustModel(wl.wind.gust_m_s, wl.wind.max_rate_m_s2, air.speed_m_s, seed=seed)
        self.gusts = gust_samples(model, air.step_s, n_steps + 1).tolist()
        self.k = 0
        self.t = 0.0
        wx, wy = self.wind_at(0.0)
        theta = heading_for_course(course_start.heading_rad, self.airspeed, wx, wy)
        self.x, self.y, self.theta = course_start.x_m, course_start.y_m, theta
        self.line = DelayLine()  # curvatures (1/m), not rates
        self.need = 0.0  # the largest |heading rate| (W1) the last step needed, before saturation

    def wind_at(self, t_s: float) -> tuple[float, float]:
        """W(t) = W_s + g(t), g linear within step k."""
        k = min(self.k, len(self.gusts) - 2)
        f = (t_s - k * self.step) / self.step
        g0, g1 = self.gusts[k], self.gusts[k + 1]
        return (
            self.steady[0] + g0[0] + f * (g1[0] - g0[0]),
            self.steady[1] + g0[1] + f * (g1[1] - g0[1]),
        )

    def wind_rate(self) -> tuple[float, float]:
        """dW/dt within the current step (piecewise constant, |dW/dt| <= A)."""
        k = min(self.k, len(self.gusts) - 2)
        g0, g1 = self.gusts[k], self.gusts[k + 1]
        return ((g1[0] - g0[0]) / self.step, (g1[1] - g0[1]) / self.step)

    def measured(self) -> VehicleState:
        """(x, y, course): the ground track as GPS gives it (assumption A4)."""
        wx, wy = self.wind_at(self.t)
        chi, _ = course_of(self.theta, self.airspeed, wx, wy)
        return VehicleState(self.x, self.y, chi)

    def advance(self, t_s: float, omega_cmd_rad_s: float) -> None:
        """Issue the command at t and fly to t + tau."""
        self.line = self.line.issue(t_s, omega_cmd_rad_s / self.nominal, self.delay)
        t1 = t_s + self.step
        t = t_s
        self.need = 0.0
        for t_eff, kappa in self.line.pending:
            if t_eff >= t1:
                break
            if t_eff > t:
                self._fly(t, t_eff, self.line.active_rad_s)
                t = t_eff
            self.line = DelayLine(kappa, self.line.pending[1:])
        self._fly(t, t1, self.line.active_rad_s)
        self.line = self.line.at(t1)
        self.k += 1
        self.t = self.k * self.step

    def _omega(self, theta: float, t: float, kappa: float, dw: tuple[float, float]) -> float:
        wx, wy = self.wind_at(t)
        w = heading_rate_for_curvature(kappa, theta, self.airspeed, wx, wy, dw[0], dw[1])
        if abs(w) > self.need:
            self.need = abs(w)
        m = self.max_rate
        return m if w > m else -m if w < -m else w

    def _fly(self, t0: float, t1: float, kappa: float) -> None:
        """RK4 over [t0, t1] with the curvature kappa held."""
        if t1 <= t0:
            return
        n = max(1, round(SUBSTEPS * (t1 - t0) / self.step))
        h = (t1 - t0) / n
        u = self.airspeed
        dw = self.wind_rate()
        x, y, th = self.x, self.y, self.theta
        t = t0
        for _ in range(n):
            k1 = self._omega(th, t, kappa, dw)
            k2 = self._omega(th + 0.5 * h * k1, t + 0.5 * h, kappa, dw)
            k3 = self._omega(th + 0.5 * h * k2, t + 0.5 * h, kappa, dw)
            k4 = self._omega(th + h * k3, t + h, kappa, dw)
            w0, wm, w1 = self.wind_at(t), self.wind_at(t + 0.5 * h), self.wind_at(t + h)
            th1, th2, th3 = th + 0.5 * h * k1, th + 0.5 * h * k2, th + h * k3
            vx = (
                (u * math.cos(th) + w0[0])
                + 2.0 * (u * math.cos(th1) + wm[0])
                + 2.0 * (u * math.cos(th2) + wm[0])
                + (u * math.cos(th3) + w1[0])
            )
            vy = (
                (u * math.sin(th) + w0[1])
                + 2.0 * (u * math.sin(th1) + wm[1])
                + 2.0 * (u * math.sin(th2) + wm[1])
                + (u * math.sin(th3) + w1[1])
            )
            x += h * vx / 6.0
            y += h * vy / 6.0
            th += h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
            t += h
        self.x, self.y, self.theta = x, y, (th + math.pi) % (2.0 * math.pi) - math.pi
