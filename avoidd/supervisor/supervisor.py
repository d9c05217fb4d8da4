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
   closest to it (regula falsi towards omega_max, from last tick's bracket)
   that keeps the left maneuver viable, moving towards the mission's rate by
   at most SKIRT_SLEW omega_max per tick (the delay would otherwise make it
   chatter left and right). So the vehicle turns only as far as it must and
   then skirts the obstacle at the margin instead of flying a full circle
   beside it (`avoidd.supervisor.skirt`).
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
   progresses instead of circling (`avoidd.supervisor.release`).
6. Hysteresis on L and R: a maneuver that failed counts as failed until its
   clearance exceeds `hysteresis_m`, so fail modes do not flicker.
7. Memos that only save work (each decides exactly as a fresh measurement
   would; tests/test_supervisor.py checks it): every distance is 1-Lipschitz
   in the point it is measured from, so a clearance measured at one maneuver
   centre bounds it at the next (`memos.bounded`), an obstacle within reach stays
   within reach, a free disc stays free, and a convex obstacle in condition
   C's band keeps the side of its nearest point (`guards.band_risk`) while
   the vehicle has not moved far enough to change them
   (`avoidd.supervisor.memos`).
8. Timing (docs/timing.md): over a link the effect state is predicted with a bounded error, so the
   daemon gives `prediction_margin_m`, added to every viability comparison as a margin of its own (as
   the wind's below); degraded is judged without it. 0 headless: every decision is what it was.
9. Wind (docs/wind.md, section 4): with `wind` set, the state is the ground track
   (x, y, course), the command a curvature written as a turn rate at the nominal speed
   (`avoidd.wind.derive` gives the limits), and every viability comparison subtracts
   lemma 2's margin M_k(side, u) for the commands in flight; distances flown in a time use the
   largest ground speed and add M_max. Every line that does so is marked `# wind:`; in calm
   air (wind None) the margins are 0.0 and every decision is what it was.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from avoidd.supervisor.guards import NO_OBSTACLE_M, band_risk, centers, side_clearance
from avoidd.supervisor.memory import VIABLE_M, Constants, Decision, SupervisorState
from avoidd.supervisor.memos import bounded, measure_risk
from avoidd.supervisor.mission import Mission, PointAndGo, point_and_go
from avoidd.supervisor.modes import TRANSITIONS, Event, Mode
from avoidd.supervisor.release import rollout_clear
from avoidd.supervisor.skirt import skirt_command
from avoidd.vehicle import MAX_POSITION_M, DelayLine, VehicleLimits, VehicleState, arc, check_measured, fold, predict
from avoidd.wind.margins import TrackMargins
from avoidd.world import KnownWorld, bbox_distance

__all__ = ["Decision", "Supervisor", "SupervisorState"]

# Enum members under plain module names: in CPython 3.11 reading `Mode.X` off the class costs
# about as much as a whole guard comparison, and a tick reads a dozen.
_M_FAIL_LEFT, _M_FAIL_RIGHT, _M_AVOID_LEFT, _M_AVOID_RIGHT = (
    Mode.FAIL_LEFT,
    Mode.FAIL_RIGHT,
    Mode.AVOID_LEFT,
    Mode.AVOID_RIGHT,
)
_E_NO_RISK, _E_RISK, _E_LEFT_FAILS, _E_RIGHT_FAILS, _E_AVOID_LEFT, _E_AVOID_RIGHT, _E_HOLD = (
    Event.NO_RISK,
    Event.RISK,
    Event.LEFT_FAILS,
    Event.RIGHT_FAILS,
    Event.AVOID_LEFT,
    Event.AVOID_RIGHT,
    Event.HOLD,
)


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
    wind: TrackMargins | None = None  # wind: lemma 2's margins (docs/wind.md); None in calm air
    mission: Mission | None = None  # the mission controller; None: point-and-go to `target` (#11)
    # The daemon's timing allowance (docs/timing.md): every decision keeps a maneuver viable by this much more,
    # so that the next tick finds it viable from the state as it is, not only as predicted; degraded is judged
    # without it. 0 headless (the prediction is exact there).
    prediction_margin_m: float = 0.0
    _k: Constants = field(init=False, repr=False, compare=False)
    _mission: Mission = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        m = self.mission if self.mission is not None else PointAndGo(self.target, self.limits, self.arrival_radius_m)
        object.__setattr__(self, "_mission", m)  # (#11) what the release rule rolls out
        object.__setattr__(self, "_k", Constants.of(self.limits, self.release_margin_m, self.hysteresis_m, self.wind))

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

    def with_mission(self, mission: Mission) -> Supervisor:
        """The same supervisor flying another mission controller (#11: a new or advanced route)."""
        return replace(self, mission=mission)

    def with_world(self, world: KnownWorld) -> Supervisor:
        """The same supervisor over another world (a knowledge update); pair it with `forget_neighbourhood`."""
        return replace(self, world=world)

    @staticmethod
    def forget_neighbourhood(s: SupervisorState) -> SupervisorState:
        """Memory without the cached neighbourhood and measurements (they refer to the old world)."""
        return s._replace(
            hood_center=None,
            hood=(),
            local=(),
            memo_left=None,
            memo_right=None,
            near_memo=None,
            far_memo=None,
            band_memo=None,
        )

    def side_clearance(self, state: VehicleState, side: int, hood: tuple[int, ...], horizon_m: float) -> float:
        """Clearance of the left (+1) or right (-1) maneuver from `state` (> 0: viable)."""
        return side_clearance(self.world, hood, state, side, self._k.rc, self._k.radius, horizon_m)

    def step(self, s: SupervisorState, measured: VehicleState, t_s: float) -> tuple[SupervisorState, Decision]:
        """One tick: (memory, state measured at t) -> (memory, decision with omega_cmd and mode)."""
        if not (abs(measured[0]) <= MAX_POSITION_M and abs(measured[1]) <= MAX_POSITION_M and abs(measured[2]) <= 1e6):
            check_measured(measured, t_s)  # NaN or absurd: an InputError, never a decision (#16)
        lim = self.limits
        k = self._k
        tau, speed, delay = lim.step_s, lim.speed_m_s, lim.delay_s
        active, pending = fold(s.line.active_rad_s, s.line.pending, t_s)
        last_cmd = pending[-1][1] if pending else active
        eff = predict(measured, active, pending, t_s, t_s + delay, speed)
        ex, ey = eff.x_m, eff.y_m
        hood_center, hood, local = s.hood_center, s.hood, s.local
        if hood_center is None or math.hypot(ex - hood_center[0], ey - hood_center[1]) > k.rc:
            hood_center, hood = (ex, ey), self.world.near(ex, ey, k.hood_radius)
            # The obstacles that can matter to this tick's guards (condition C looks 4 r_c far,
            # which covers every maneuver circle from here) from any effect state within r_c of
            # the neighbourhood's centre; the whole neighbourhood is kept for the rollout.
            bounds_of = self.world.bounds_of
            local = tuple(i for i in hood if bbox_distance(bounds_of(i), ex, ey) <= k.look + k.rc)
        # (#11) the mission's command; point-and-go called directly when it is the default (it is the hot path)
        mission = self.mission
        u_m = point_and_go(eff, self.target, lim, self.arrival_radius_m) if mission is None else mission.command(eff)
        # wind: lemma 2's margins for the commands in flight, under the mission's command (0.0 in calm air)
        mp = self.prediction_margin_m  # (docs/timing.md) 0.0 headless
        ml = mr = mp
        tick_m: tuple[float, float, float] | None = None
        if self.wind is not None:
            tick_m = self.wind.tick_margins(active, pending, t_s)
            ml, mr = self.wind.margin(*tick_m, 1, u_m) + mp, self.wind.margin(*tick_m, -1, u_m) + mp
        horizon = k.horizon
        next_check = s.next_release_check_s
        degraded = False
        mode = s.mode
        avoiding = mode is _M_AVOID_LEFT or mode is _M_AVOID_RIGHT
        memo_l, memo_r = s.memo_left, s.memo_right
        near, far, band = s.near_memo, s.far_memo, s.band_memo
        skirt: tuple[float, float] | None = None
        plus: VehicleState | None = None
        lxy = rxy = (0.0, 0.0)

        released = False
        if avoiding:
            side = 1 if mode is _M_AVOID_LEFT else -1
            plus = arc(eff, u_m, tau, speed)
            lxy, rxy = centers(plus, k.rc)
            checking = t_s >= next_check
            m_s, m_o = (ml, mr) if side > 0 else (mr, ml)  # wind
            thr = (VIABLE_M + m_s, k.release + m_s) if checking else (VIABLE_M + m_s,)
            if side > 0:
                c_m, memo_l = bounded(self.world, k, memo_l, lxy[0], lxy[1], local, thr)
            else:
                c_m, memo_r = bounded(self.world, k, memo_r, rxy[0], rxy[1], local, thr)
            c_m -= m_s  # wind
            event = _E_HOLD
            if c_m > VIABLE_M:
                cmd, clr = u_m, c_m
                if c_m > k.release and checking:
                    if rollout_clear(self.world, lim, k, self._mission, self.target, plus, side, hood):
                        released = True  # the maneuver ends: the guards below say where to
                    else:
                        next_check = t_s + self.release_check_period_s
            else:
                thr = (VIABLE_M + k.hysteresis + m_o,)
                if side > 0:
                    c_o, memo_r = bounded(self.world, k, memo_r, rxy[0], rxy[1], local, thr)
                else:
                    c_o, memo_l = bounded(self.world, k, memo_l, lxy[0], lxy[1], local, thr)
                c_o -= m_o  # wind
                if c_o > VIABLE_M + k.hysteresis:
                    # The mission keeps the other maneuver viable, not this one: hand over to it
                    # rather than hold a circle beside the obstacle (which can orbit for ever).
                    event = _E_AVOID_RIGHT if side > 0 else _E_AVOID_LEFT
                    cmd, clr = u_m, c_o
                else:
                    cmd, clr, bad = skirt_command(
                        self.world,
                        lim,
                        k,
                        eff,
                        u_m,
                        c_m,
                        side,
                        local,
                        horizon,
                        s.skirt,
                        last_cmd,
                        self.wind,
                        tick_m,
                        mp,
                    )
                    skirt = (cmd, bad)
                    degraded = clr + mp <= 0.0  # judged at eps itself, without the timing allowance
        if released or not avoiding:
            # Condition C. A distance d measured from (x0, y0) is at most d + |P - (x0, y0)| and
            # at least d - |P - (x0, y0)| from P now: within reach it stays a risk, and while the
            # vehicle stays well inside a free disc there is none.
            if near is not None and near[0] + math.hypot(ex - near[1], ey - near[2]) <= k.reach:
                risk = True
            elif far is not None and far[0] - math.hypot(ex - far[1], ey - far[2]) > k.look:
                risk = False
            elif band is not None and (told := band_risk(*band, eff, k.rc, k.reach)) is not None:
                risk = told
            else:
                risk, near, far, band = measure_risk(self.world, k, local, hood_center, eff)
            if not risk:
                event, cmd, clr = _E_NO_RISK, u_m, NO_OBSTACLE_M
            else:
                if plus is None:
                    plus = arc(eff, u_m, tau, speed)
                    lxy, rxy = centers(plus, k.rc)
                thr_l = (VIABLE_M + ml, k.hysteresis + ml) if mode is _M_FAIL_LEFT else (VIABLE_M + ml,)
                thr_r = (VIABLE_M + mr, k.hysteresis + mr) if mode is _M_FAIL_RIGHT else (VIABLE_M + mr,)
                cl, memo_l = bounded(self.world, k, memo_l, lxy[0], lxy[1], local, thr_l)
                cr, memo_r = bounded(self.world, k, memo_r, rxy[0], rxy[1], local, thr_r)
                cl -= ml  # wind
                cr -= mr  # wind
                if cl > VIABLE_M or cr > VIABLE_M:
                    lfail = cl <= VIABLE_M or (mode is _M_FAIL_LEFT and cl <= k.hysteresis)
                    rfail = cr <= VIABLE_M or (mode is _M_FAIL_RIGHT and cr <= k.hysteresis)
                    if lfail and rfail:
                        event = _E_LEFT_FAILS if cl <= VIABLE_M else _E_RIGHT_FAILS
                    elif lfail:
                        event = _E_LEFT_FAILS
                    elif rfail:
                        event = _E_RIGHT_FAILS
                    else:
                        event = _E_RISK
                    cmd, clr = u_m, max(cl, cr)
                else:  # both fail under the mission (never after a release: its side stays viable)
                    # wind: the full turn adds no margin of its own, only the delay line's
                    fl, fr = (0.0, 0.0) if tick_m is None else tick_m[:2]
                    el = self.side_clearance(eff, 1, local, horizon) - fl
                    er = self.side_clearance(eff, -1, local, horizon) - fr
                    side = 1 if el >= er else -1
                    degraded = max(el, er) <= 0.0
                    event = _E_AVOID_LEFT if side > 0 else _E_AVOID_RIGHT
                    u_c = cl if side > 0 else cr
                    cmd, clr, bad = skirt_command(
                        self.world, lim, k, eff, u_m, u_c, side, local, horizon, None, last_cmd, self.wind, tick_m, mp
                    )
                    skirt = (cmd, bad)

        new_mode = TRANSITIONS[mode][event]
        s = SupervisorState(
            new_mode,
            DelayLine(active, pending + ((t_s + delay, cmd),)),
            hood_center,
            hood,
            local,
            next_check,
            s.degraded_ticks + 1 if degraded else s.degraded_ticks,
            memo_l,
            memo_r,
            near,
            far,
            band,
            skirt,
        )
        if mp and event is not _E_NO_RISK:
            clr += mp  # the clearance reported is at eps itself, as degraded is judged
        return s, Decision(cmd, new_mode, event, u_m, eff, clr, degraded)
