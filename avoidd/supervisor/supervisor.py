"""The safe supervisor (theorem 1, figure 5.4): mission control until a maneuver must start.

Each tick, given the measured state at time t:

1. The delay. Commands already issued fly the vehicle until t + T_d, so the
   supervisor predicts that *effect state* x_e exactly with the unicycle and
   its own record of what it issued. A command issued now acts from x_e for
   one step tau and leads to x+(u) = arc(x_e, u, tau).
2. The invariant. At every tick at least one maneuver (a full turn at
   omega_max, definition 24) is viable from the effect state: the command
   issued now is one for which a maneuver stays viable from x+(u). The full
   turn of that maneuver keeps it viable (x+ stays on the same circle), so
   such a command always exists, and theorem 1 holds in discrete time with
   the delay: the vehicle's position at every effect state lies on a free
   circle, more than eps from every obstacle, and between two of them it
   flies U tau < 2 eps.
3. The automaton. Under the mission command the guards give the event of
   `avoidd.supervisor.modes`: no risk, risk, L or R failing, or both failing,
   which starts the maneuver still viable from x_e (the one with more
   clearance when both are).
4. The maneuver. In avoid_left the command is the mission's own turn rate
   when the left maneuver stays viable under it, and otherwise the turn rate
   closest to it (bisected towards omega_max) that keeps the left maneuver
   viable. So the vehicle turns only as far as it must and then skirts the
   obstacle at the margin instead of flying a full circle beside it.
   When the mission command keeps the *other* maneuver viable and not
   this one, the maneuver hands over to the other side and the mission flies
   on: holding a full circle beside an obstacle while a way out exists is the
   orbit that a fixed side would fly for ever.
5. The release rule (when a maneuver ends, which the thesis leaves open).
   The maneuver ends when (a) the mission command alone keeps the maneuver
   viable with `release_margin_m` to spare, and (b) a rollout of the mission
   from there, for the time it needs to turn to the target plus 2 r_c of
   straight flight, keeps the maneuver viable throughout. (b) means the
   mission is not about to turn back into the obstacle, which is what makes
   a naive exit chatter or orbit; (a) gives hysteresis. Until then the
   vehicle keeps skirting the obstacle, which carries it around, so it
   progresses instead of circling.
6. Hysteresis on L and R: a maneuver that failed counts as failed until its
   clearance exceeds `hysteresis_m`, so fail modes do not flicker.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from avoidd.supervisor.guards import NO_OBSTACLE_M, center, clearance, collision_risk
from avoidd.supervisor.mission import bearing_rad, point_and_go
from avoidd.supervisor.modes import Event, Mode, next_mode
from avoidd.vehicle import DelayLine, VehicleLimits, VehicleState, arc, predict, wrap_angle
from avoidd.world import KnownWorld, bbox_distance

SKIRT_STEPS = 6  # at most this many trial rates per tick when skirting an obstacle
# A maneuver counts as viable when its clearance exceeds this (not merely 0), so that a
# full turn, which keeps the same circle up to rounding, stays viable after rounding too.
VIABLE_M = 1e-6


@dataclass(frozen=True, slots=True)
class SupervisorState:
    """What the supervisor remembers between ticks."""

    mode: Mode = Mode.STANDBY
    line: DelayLine = field(default_factory=DelayLine)
    hood_center: tuple[float, float] | None = None
    hood: tuple[int, ...] = ()
    next_release_check_s: float = -math.inf
    degraded_ticks: int = 0
    # Last exact left and right clearances and the maneuver centres they were measured at.
    memo: tuple[float, float, float, float, float, float] | None = None
    # An obstacle within reach, seen from where: (its distance, x, y).
    near_memo: tuple[float, float, float] | None = None


@dataclass(frozen=True, slots=True)
class Decision:
    """One tick's output: the turn-rate command, the mode it leaves the automaton in, and why."""

    omega_cmd_rad_s: float
    mode: Mode
    event: Event
    mission_omega_rad_s: float
    effect_state: VehicleState
    clearance_m: float
    degraded: bool = False


@dataclass(frozen=True)
class Supervisor:
    """The supervisor over a world, for a vehicle, flying point-and-go to `target`.

    >>> from avoidd.geometry.obstacles import Circle
    >>> from avoidd.vehicle import VehicleLimits, VehicleState
    >>> lim = VehicleLimits(300.0, 0.3, 0.02, 0.01, 27.0)
    >>> sup = Supervisor(KnownWorld((Circle((5000.0, 0.0), 500.0),)), lim, target=(9000.0, 0.0))
    >>> state, decision = sup.step(sup.initial_state(), VehicleState(0.0, 0.0, 0.0), t_s=0.0)
    >>> decision.mode.value, decision.omega_cmd_rad_s
    ('standby', 0.0)
    """

    world: KnownWorld
    limits: VehicleLimits
    target: tuple[float, float]
    release_margin_m: float | None = None
    hysteresis_m: float | None = None
    release_check_period_s: float = 0.5
    arrival_radius_m: float = 0.0
    _k: _Constants = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lim = self.limits
        rc = lim.turn_radius_m
        release = lim.tolerance_m if self.release_margin_m is None else self.release_margin_m
        object.__setattr__(
            self,
            "_k",
            _Constants(
                rc=rc,
                radius=rc + lim.tolerance_m,
                reach=2.0 * rc + lim.tolerance_m + lim.speed_m_s * (lim.delay_s + 2.0 * lim.step_s),
                release=release,
                hysteresis=lim.speed_m_s * lim.step_s if self.hysteresis_m is None else self.hysteresis_m,
                horizon=release + 4.0 * lim.speed_m_s * lim.step_s,
                look=4.0 * rc + 4.0 * lim.speed_m_s * (lim.delay_s + lim.step_s),
                hood_radius=5.0 * rc + 2.0 * rc + lim.tolerance_m + lim.speed_m_s * (lim.delay_s + 2.0 * lim.step_s),
            ),
        )

    @property
    def radius_m(self) -> float:
        """r_c + eps: a maneuver is viable when its centre is farther than this from every obstacle."""
        return self._k.radius

    @property
    def reach_m(self) -> float:
        """How far a maneuver from the next effect state can reach from the vehicle now."""
        return self._k.reach

    def initial_state(self) -> SupervisorState:
        return SupervisorState()

    def with_world(self, world: KnownWorld) -> Supervisor:
        """The same supervisor over another world (a knowledge update); pair it with `forget_neighbourhood`."""
        return replace(self, world=world)

    @staticmethod
    def forget_neighbourhood(s: SupervisorState) -> SupervisorState:
        """Memory without the cached neighbourhood (its indices refer to the old world)."""
        return replace(s, hood_center=None, hood=(), memo=None, near_memo=None)

    def side_clearance(self, state: VehicleState, side: int, hood: tuple[int, ...], horizon_m: float) -> float:
        """Clearance of the left (+1) or right (-1) maneuver from `state` (> 0: viable)."""
        cx, cy = center(state, self._k.rc, side)
        return clearance(self.world, hood, cx, cy, self._k.radius, horizon_m)

    def step(self, s: SupervisorState, measured: VehicleState, t_s: float) -> tuple[SupervisorState, Decision]:
        """One tick: (memory, state measured at t) -> (memory, decision with omega_cmd and mode)."""
        lim = self.limits
        k = self._k
        tau, speed = lim.step_s, lim.speed_m_s
        line = s.line.at(t_s)
        eff = predict(measured, line.active_rad_s, line.pending, t_s, t_s + lim.delay_s, speed)
        hood_center, hood = s.hood_center, s.hood
        if hood_center is None or math.hypot(eff.x_m - hood_center[0], eff.y_m - hood_center[1]) > k.rc:
            hood_center, hood = (eff.x_m, eff.y_m), self.world.near(eff.x_m, eff.y_m, k.hood_radius)
        # This tick's obstacles: those within 4 r_c (condition C's range, which covers every
        # maneuver circle from here); the cached neighbourhood is kept for the rollout.
        bounds_of = self.world.bounds_of
        local = tuple(i for i in hood if bbox_distance(bounds_of(i), eff.x_m, eff.y_m) <= k.look)
        u_m = point_and_go(eff, self.target, lim, self.arrival_radius_m)
        horizon = k.horizon
        next_check = s.next_release_check_s
        degraded = False
        mode = s.mode
        memo = None if mode.avoiding else s.memo
        near: tuple[float, float, float] | None = s.near_memo

        released = False
        if mode.avoiding:
            side = 1 if mode is Mode.AVOID_LEFT else -1
            plus = arc(eff, u_m, tau, speed)
            c_m = self.side_clearance(plus, side, local, horizon)
            event = Event.HOLD
            if c_m > VIABLE_M:
                cmd, clr = u_m, c_m
                if c_m > k.release and t_s >= next_check:
                    if self._rollout_clear(plus, side, hood):
                        released = True  # the maneuver ends: the guards below say where to
                        memo = None
                    else:
                        next_check = t_s + self.release_check_period_s
            else:
                c_o = self.side_clearance(plus, -side, local, horizon)
                if c_o > VIABLE_M + k.hysteresis:
                    # The mission keeps the other maneuver viable, not this one: hand over to it
                    # rather than hold a circle beside the obstacle (which can orbit for ever).
                    event = Event.AVOID_RIGHT if side > 0 else Event.AVOID_LEFT
                    cmd, clr = u_m, c_o
                else:
                    cmd, clr = self._skirt(eff, u_m, c_m, side, local, horizon)
                    degraded = clr <= 0.0
        if released or not mode.avoiding:
            # A distance d measured from (x0, y0) is at most d + |P - (x0, y0)| from P now.
            near = s.near_memo
            if near is not None and near[0] + math.hypot(eff.x_m - near[1], eff.y_m - near[2]) <= k.reach:
                risk = True
            else:
                near = None
                d_near = collision_risk(self.world, local, eff, k.rc, k.reach) if local else math.inf
                risk = d_near < math.inf
                if d_near <= k.reach:
                    near = (d_near, eff.x_m, eff.y_m)
            if not risk:
                event, cmd, clr = Event.NO_RISK, u_m, NO_OBSTACLE_M
            else:
                plus = arc(eff, u_m, tau, speed)
                # A clearance is 1-Lipschitz in the maneuver centre: measured c at centre C0, it is
                # at least c - |C - C0| at C. While that bound keeps both maneuvers clear of any
                # threshold, nothing needs measuring (and nothing is assumed about how the
                # measured state moved between ticks).
                lxy = center(plus, k.rc, 1)
                rxy = center(plus, k.rc, -1)
                low_l = low_r = -math.inf
                if memo is not None and not released:
                    low_l = memo[0] - math.hypot(lxy[0] - memo[2], lxy[1] - memo[3])
                    low_r = memo[1] - math.hypot(rxy[0] - memo[4], rxy[1] - memo[5])
                if low_l > k.hysteresis:
                    cl, ml = low_l, (memo[0], memo[2], memo[3]) if memo else (0.0, 0.0, 0.0)
                else:
                    cl = clearance(self.world, local, lxy[0], lxy[1], k.radius, horizon)
                    ml = (min(cl, horizon), lxy[0], lxy[1])
                if low_r > k.hysteresis:
                    cr, mr = low_r, (memo[1], memo[4], memo[5]) if memo else (0.0, 0.0, 0.0)
                else:
                    cr = clearance(self.world, local, rxy[0], rxy[1], k.radius, horizon)
                    mr = (min(cr, horizon), rxy[0], rxy[1])
                memo = (ml[0], mr[0], ml[1], ml[2], mr[1], mr[2])
                if cl > VIABLE_M or cr > VIABLE_M:
                    lfail = cl <= VIABLE_M or (mode is Mode.FAIL_LEFT and cl <= k.hysteresis)
                    rfail = cr <= VIABLE_M or (mode is Mode.FAIL_RIGHT and cr <= k.hysteresis)
                    if lfail and rfail:
                        event = Event.LEFT_FAILS if cl <= VIABLE_M else Event.RIGHT_FAILS
                    elif lfail:
                        event = Event.LEFT_FAILS
                    elif rfail:
                        event = Event.RIGHT_FAILS
                    else:
                        event = Event.RISK
                    cmd, clr = u_m, max(cl, cr)
                else:  # both fail under the mission (never after a release: its side stays viable)
                    el = self.side_clearance(eff, 1, local, horizon)
                    er = self.side_clearance(eff, -1, local, horizon)
                    side = 1 if el >= er else -1
                    degraded = max(el, er) <= 0.0
                    event = Event.AVOID_LEFT if side > 0 else Event.AVOID_RIGHT
                    cmd, clr = self._skirt(eff, u_m, cl if side > 0 else cr, side, local, horizon)

        new_mode = next_mode(mode, event)
        s = SupervisorState(
            new_mode,
            DelayLine(line.active_rad_s, line.pending + ((t_s + lim.delay_s, cmd),)),
            hood_center,
            hood,
            next_check,
            s.degraded_ticks + 1 if degraded else s.degraded_ticks,
            memo if not new_mode.avoiding else None,
            near,
        )
        return s, Decision(cmd, new_mode, event, u_m, eff, clr, degraded)

    def _skirt(
        self, eff: VehicleState, u_m: float, u_m_c: float, side: int, hood: tuple[int, ...], horizon_m: float
    ) -> tuple[float, float]:
        """The turn rate closest to the mission's that keeps the `side` maneuver viable, and its clearance.

        `u_m_c` is the clearance the mission's own rate leaves (not viable). The
        full turn omega = side * omega_max keeps x+ on the maneuver circle of
        x_e, so it is viable whenever that maneuver is. Between the two, the
        boundary is found by regula falsi (Illinois variant, the clearance is
        smooth in omega) to within 1/64 of the rate range; only a rate that
        was tested viable is ever returned.
        """
        lim = self.limits
        tau, speed = lim.step_s, lim.speed_m_s
        # Every candidate's centre lies within U tau + r_c omega_max tau <= 2 U tau of the full
        # turn's, so the obstacles that can matter are found once for all of them.
        cx, cy = center(eff, self._k.rc, side)
        reach = self._k.radius + horizon_m + 2.0 * speed * tau
        bounds_of = self.world.bounds_of
        hood = tuple(i for i in hood if bbox_distance(bounds_of(i), cx, cy) <= reach)
        good = side * lim.max_turn_rate_rad_s
        good_c = self.side_clearance(arc(eff, good, tau, speed), side, hood, horizon_m)
        bad, bad_c = u_m, u_m_c
        tol = lim.max_turn_rate_rad_s / 32.0
        fg, fb = good_c - VIABLE_M, bad_c - VIABLE_M
        last = 0
        for _ in range(SKIRT_STEPS):
            if abs(good - bad) <= tol:
                break
            if fg > 0.0 >= fb and fg - fb > 0.0:
                w = bad + (good - bad) * (-fb) / (fg - fb)
                # keep the trial inside the bracket, away from its ends
                lo, hi = (bad, good) if bad < good else (good, bad)
                margin = 0.05 * (hi - lo)
                w = min(max(w, lo + margin), hi - margin)
            else:
                w = 0.5 * (good + bad)
            c = self.side_clearance(arc(eff, w, tau, speed), side, hood, horizon_m)
            if c > VIABLE_M:
                good, good_c, fg = w, c, c - VIABLE_M
                if last == 1:
                    fb *= 0.5  # Illinois: the bad end has stuck twice, halve its weight
                last = 1
            else:
                bad, fb = w, c - VIABLE_M
                if last == -1:
                    fg *= 0.5
                last = -1
        return good, good_c

    def _rollout_clear(self, start: VehicleState, side: int, hood: tuple[int, ...]) -> bool:
        """Does the mission, flown on from `start`, keep the `side` maneuver viable? (release rule (b)).

        The maneuver's centre moves at most 2U (U along the path, r_c omega
        <= U as it turns), so a clearance c cannot be used up in less than
        c / 2U: the clearance is evaluated only when that budget runs out,
        which keeps the rollout exact between samples and cheap.
        """
        lim = self.limits
        speed = lim.speed_m_s
        # Long enough for the mission to turn to the target and fly 2 r_c beyond (out of reach).
        err = abs(wrap_angle(bearing_rad(start, self.target) - start.heading_rad))
        horizon_s = err / lim.max_turn_rate_rad_s + 2.0 * lim.turn_radius_m / speed
        dt = max(lim.step_s, min(0.4, 40.0 * lim.step_s))
        reach2 = (speed * dt) ** 2
        tx, ty = self.target
        state = start
        t = 0.0
        budget_s = 0.0
        while t < horizon_s:
            if budget_s <= 0.0:
                c = self.side_clearance(state, side, hood, 2.0 * speed * (horizon_s - t))
                if c <= VIABLE_M:
                    return False
                budget_s = c / (2.0 * speed) - dt
                if budget_s >= horizon_s - t:
                    return True
            else:
                budget_s -= dt
            if (tx - state.x_m) ** 2 + (ty - state.y_m) ** 2 <= reach2:
                return True
            state = arc(state, point_and_go(state, self.target, lim, self.arrival_radius_m), dt, speed)
            t += dt
        return True


@dataclass(frozen=True, slots=True)
class _Constants:
    """Derived once per supervisor: r_c, r_c + eps, the reach, the release and hysteresis margins."""

    rc: float
    radius: float
    reach: float
    release: float
    hysteresis: float
    horizon: float
    look: float
    hood_radius: float
