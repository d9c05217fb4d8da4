"""The emulator in wind: the airframe flies in a moving air mass, and the autopilot reports its wind estimate.

    dp/dt = v_air + W(t),  W(t) = W_s + g(t)   (docs/wind.md, section 1)

`AirMass` is the scenario's ``wind:`` block made a wind history, exactly as the headless plant
(`avoidd.offline.wind_plant`) draws it: the true steady wind W_s off the estimate by the whole
uncertainty in a direction drawn from the scenario's seed (`avoidd.wind.true_steady_wind`), plus the
seeded Dryden-like gusts of `avoidd.wind.gust_samples` at the scenario's step, linear in between
(so |g| <= G and |dg/dt| <= A), drawn for max_time_s as headless (after it the last gust holds). The
same scenario gives the same wind here and headless.

`WindyAirframe` wraps any airframe (`sim_bridge.airframes`): the airframe flies in the air mass,
unaware of the wind, and the wrapper adds the drift D(t) = integral of W (exact for the piecewise
linear W) to its position and W to its ground velocity. It fits the ideal unicycle (the thesis'
vehicle: heading-rate commands, its nose flown at U through the air) and ArduPlane as fitted
(`--realism ardupilot`), whose motion is through the air too. An airframe at rest (airspeed 0: on
the ground, disarmed, or a copter holding position) does not drift. ArduCopter as fitted flies
ground velocity setpoints, its velocity loop holding them against the wind, which is not modelled:
a windy scenario is refused for it (`check_wind_fits`).

What the autopilot reports (`reported_wind`): the scenario's estimate W_est, the wind the
supervisor is told of, which is what an autopilot's converged estimator would give; WIND
(ArduPilot: the direction it blows FROM, degrees in (-180, 180], as ArduPilot computes it) or
WIND_COV (PX4: north, east, the variance of an estimate whose error is within the uncertainty at
3 sigma), encoded by `sim_bridge.telemetry`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from avoidd.errors import InputError
from avoidd.files.scenario import Scenario
from avoidd.vehicle import VehicleState
from avoidd.wind.gusts import GustModel, gust_samples, true_steady_wind
from avoidd.wind.triangle import heading_for_course
from sim_bridge import autopilot as ap
from sim_bridge.airframes import Airframe, Context, Kinematics
from sim_bridge.modes import Flavour, VehicleType
from sim_bridge.params import Parameters
from sim_bridge.vehicle_model import ModelState


class AirMass(NamedTuple):
    """W(t) = W_s + g(t), t from the flight's start; g sampled every `step_s`, linear in between."""

    steady: tuple[float, float]
    gusts: tuple[tuple[float, float], ...]
    step_s: float

    def at(self, t_s: float) -> tuple[float, float]:
        """W(t): the air mass's velocity over the ground (east, north) at t after the start."""
        g = self._gust(t_s)
        return (self.steady[0] + g[0], self.steady[1] + g[1])

    def _gust(self, t_s: float) -> tuple[float, float]:
        n = len(self.gusts) - 1
        f = max(0.0, t_s) / self.step_s
        k = min(int(f), n - 1) if n > 0 else 0
        if n <= 0 or f >= n:
            return self.gusts[-1]
        a, b = self.gusts[k], self.gusts[k + 1]
        u = f - k
        return (a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]))

    def drift(self, t0_s: float, t1_s: float) -> tuple[float, float]:
        """The integral of W over [t0, t1]: the trapezoid on each piece of g between samples (exact: W is linear)."""
        dx = self.steady[0] * (t1_s - t0_s)
        dy = self.steady[1] * (t1_s - t0_s)
        a = t0_s
        while a < t1_s - 1e-12:
            b = min(t1_s, (math.floor(a / self.step_s + 1e-9) + 1) * self.step_s)
            ga, gb = self._gust(a), self._gust(b)
            dx += 0.5 * (ga[0] + gb[0]) * (b - a)
            dy += 0.5 * (ga[1] + gb[1]) * (b - a)
            a = b
        return dx, dy


def air_mass(scenario: Scenario) -> AirMass | None:
    """The scenario's wind history (None in calm air), as the headless plant flies it."""
    w = scenario.wind
    if w is None:
        return None
    lim = scenario.limits
    n_max = int(math.floor(scenario.max_time_s / lim.step_s + 1e-9))  # as `avoidd simulate` draws them
    model = GustModel(w.gust_m_s, w.max_rate_m_s2, lim.speed_m_s, seed=scenario.wind_seed)
    g = gust_samples(model, lim.step_s, n_max + 1)
    return AirMass(true_steady_wind(w, scenario.wind_seed), tuple(map(tuple, g.tolist())), lim.step_s)  # type: ignore[arg-type]


def check_wind_fits(scenario: Scenario, flavour: Flavour, realistic: bool) -> None:
    """InputError for a windy scenario on an airframe whose response to wind is not modelled (ArduCopter as fitted)."""
    if scenario.wind is not None and realistic and flavour.vehicle_type is VehicleType.COPTER:
        raise InputError(
            f"{scenario.source}: wind",
            "is not modelled for --realism ardupilot copters (ArduCopter's velocity loop holds its ground velocity "
            "against the wind); fly it with --realism ideal or a plane",
        )


def start_pose(scenario: Scenario) -> VehicleState:
    """Where the airframe starts: the scenario's start, its angle the course in wind, so the nose is turned into
    the wind by the crab angle (heading_for_course)."""
    s = scenario.start
    if scenario.wind is None:
        return s
    air = air_mass(scenario)
    assert air is not None
    wx, wy = air.at(0.0)
    return VehicleState(s.x_m, s.y_m, heading_for_course(s.heading_rad, scenario.limits.speed_m_s, wx, wy))


class WindyAirframe(NamedTuple):
    """`inner` flown in the air mass; its position plus the drift, its ground velocity plus W (an Airframe)."""

    inner: Airframe
    air: AirMass
    drift_m: tuple[float, float] = (0.0, 0.0)
    t_s: float = 0.0  # the end of the last step (vehicle clock)
    start_s: float = 0.0  # the flight's start (vehicle clock): the wind's t = 0

    @property
    def wind_m_s(self) -> tuple[float, float]:
        """W now; (0, 0) for an airframe at rest, which does not drift."""
        if self.inner.kinematics.airspeed_m_s <= 0.0:
            return (0.0, 0.0)
        return self.air.at(self.t_s - self.start_s)

    @property
    def kinematics(self) -> Kinematics:
        k = self.inner.kinematics
        wx, wy = self.wind_m_s
        p = k.pose
        return k._replace(
            pose=VehicleState(p.x_m + self.drift_m[0], p.y_m + self.drift_m[1], p.heading_rad),
            v_east_m_s=k.v_east_m_s + wx,
            v_north_m_s=k.v_north_m_s + wy,
        )

    @property
    def model(self) -> ModelState:
        m = self.inner.model
        p = m.pose
        return ModelState(
            VehicleState(p.x_m + self.drift_m[0], p.y_m + self.drift_m[1], p.heading_rad),
            m.speed_m_s,
            m.turn_rate_rad_s,
            m.roll_rad,
            m.delay,
            m.time_s,
        )

    def step(self, dt_s: float, ctx: Context) -> WindyAirframe:
        inner = self.inner.step(dt_s, ctx)
        drift = self.drift_m
        if inner.kinematics.airspeed_m_s > 0.0:
            d = self.air.drift(ctx.now_s - self.start_s, ctx.end_s - self.start_s)
            drift = (drift[0] + d[0], drift[1] + d[1])
        return WindyAirframe(inner, self.air, drift, ctx.end_s, self.start_s)

    def take(self, setpoint: ap.Setpoint, now_s: float) -> WindyAirframe:
        return self._replace(inner=self.inner.take(setpoint, now_s))

    def with_parameters(self, params: Parameters) -> WindyAirframe:
        return self._replace(inner=self.inner.with_parameters(params))

    def restarted(self, now_s: float) -> WindyAirframe:
        """The flight begins now (a vehicle that waited at its start): the wind's clock starts here."""
        return self._replace(t_s=now_s, start_s=now_s)


def reported_wind(scenario: Scenario) -> tuple[float, float]:
    """What the autopilot's estimator reports (east, north): the scenario's estimate W_est, calm without wind."""
    return (0.0, 0.0) if scenario.wind is None else scenario.wind.steady_m_s


def wind_from_deg(east_m_s: float, north_m_s: float) -> float:
    """ArduPilot's WIND.direction: degrees(atan2(-east, -north)), where it blows FROM, in (-180, 180]."""
    return math.degrees(math.atan2(-east_m_s, -north_m_s))
