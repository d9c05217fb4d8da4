"""When to plan again, and what to fly meanwhile: the route controller's automaton (docs/planner.md, P7).

Three phases and one table, in the style of `avoidd.supervisor.modes`:

* ``following``: a certified route is flown (`RouteMission`);
* ``pointing``: the search found no route, but one may exist that it cannot see (P5's
  incompleteness): point-and-go is flown (`PointAndGo`, the thesis' controller) and the supervisor
  keeps it safe, as it always has;
* ``loitering``: no feasible route exists (`NoRoute.proven`: the target inside an obstacle, its
  arrival disc nearer one than the vehicle is ever let come, or nearer than eps + the margin floor
  a route keeps, docs/planner.md P3 "Below the floor"): the full turn on the side whose
  maneuver centre has more clearance is flown (`Loiter`), which keeps the vehicle on one circle
  the supervisor keeps viable. Only a world that is the real one proves anything
  (`exact_world`); in a mapped world the planner's optimistic world proves nothing, and the
  controller points instead.

Each tick `RouteController.step` looks for a reason to plan (`decide`, below, in order):

* ``world``: the world changed and the rest of the route is no longer certified in it: at most
  once per `world_period_s` (a mapped world changes every few ticks while it is being seen; the
  supervisor is the safety filter meanwhile), and as soon as that period has passed;
* ``pushed``: the vehicle is off the route (cross-track beyond `off_route_m`, or heading beyond
  `off_heading_rad`), or the supervisor is avoiding: at most once per `replan_period_s`;
* ``refresh``: the world changed since the last plan and the route still holds, but a shorter one
  may have opened: at most once per `refresh_period_s`, and after `world_period_s` when the route is a
  repair (below);
* ``retry``: pointing or loitering, the world changed, or `retry_period_s` passed (a plan from
  another point may find what the last did not; a search that finds nothing costs the most).

A plan for ``world`` repairs the route the change failed where it can (`Planner.replan`, P5
"Repair": a route that re-joins it beyond the change, within 1 + slack of the shortest), in a world
of real obstacles (`exact_world`); the shortest follows as a ``refresh``.

A plan is made from the next tick's effect state, and its outcome moves the automaton along one
row of `TRANSITIONS`: ``planned`` to following, ``kept`` (no route found, the old one still
certified) stays following, ``no_route`` (the search found none) to pointing, ``closed`` (none
exists) to loitering.

`step` decides and plans at once (the headless loop). A shell that must not plan in its tick
(the daemon) calls `observe`, which only decides, plans from the state it names elsewhere
(`Planner.plan`), and hands the result to `adopt`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType
from typing import NamedTuple

from avoidd.planner.follower import Loiter, RouteMission
from avoidd.planner.params import PlannerParams
from avoidd.planner.planner import Planner
from avoidd.planner.route import Route, Where
from avoidd.planner.search import NoRoute
from avoidd.supervisor.mission import PointAndGo
from avoidd.vehicle import VehicleLimits, VehicleState, wrap_angle
from avoidd.world import KnownWorld


class Phase(StrEnum):
    FOLLOWING = "following"
    POINTING = "pointing"
    LOITERING = "loitering"


class Reason(StrEnum):
    START = "start"
    WORLD = "world"
    PUSHED = "pushed"
    REFRESH = "refresh"
    RETRY = "retry"


class Outcome(StrEnum):
    PLANNED = "planned"
    KEPT = "kept"
    NO_ROUTE = "no_route"  # the search found none
    CLOSED = "closed"  # none exists (NoRoute.proven)


F, P, L = Phase.FOLLOWING, Phase.POINTING, Phase.LOITERING
# phase -> outcome of a plan -> next phase
TRANSITIONS: Mapping[Phase, Mapping[Outcome, Phase]] = MappingProxyType(
    {
        F: MappingProxyType({Outcome.PLANNED: F, Outcome.KEPT: F, Outcome.NO_ROUTE: P, Outcome.CLOSED: L}),
        P: MappingProxyType({Outcome.PLANNED: F, Outcome.NO_ROUTE: P, Outcome.CLOSED: L}),
        L: MappingProxyType({Outcome.PLANNED: F, Outcome.NO_ROUTE: P, Outcome.CLOSED: L}),
    }
)


@dataclass(frozen=True)
class ReplanRules:
    """The periods and thresholds of `decide` (None: half the planner's margin m)."""

    replan_period_s: float = 1.0
    world_period_s: float = 0.5
    refresh_period_s: float = 5.0
    retry_period_s: float = 10.0
    off_route_m: float | None = None
    off_heading_rad: float = 0.3


class PlanEvent(NamedTuple):
    """One plan: when, why, what came of it, the route's length (0 without one) and the planner's words."""

    t_s: float
    reason: Reason
    outcome: Outcome
    route_length_m: float
    message: str
    narrowed_margin_m: float = 0.0  # a route planned with the smaller margin its goal allowed (P3): that margin
    repaired: bool = False  # a repair that re-joins the route it replaces (P5 "Repair")


class ControllerState(NamedTuple):
    phase: Phase
    mission: RouteMission | PointAndGo | Loiter
    planner: Planner
    route: Route | None
    last_plan_s: float
    log: tuple[PlanEvent, ...]
    changed: bool = False  # the world changed since the last plan
    stale: bool = False  # ... and the route no longer holds in it


@dataclass(frozen=True)
class RouteController:
    """Plans, follows, and plans again: a pure function of (state, what the tick saw).

    `exact_world`: the worlds it is given are the real obstacles (a known world, a fence), so a
    proven NoRoute is the truth; False for a mapped world's optimistic planning world.
    """

    limits: VehicleLimits
    target: tuple[float, float]
    arrival_radius_m: float = 0.0
    params: PlannerParams = PlannerParams()
    rules: ReplanRules = ReplanRules()
    exact_world: bool = True
    _off_m: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        m = self.params.constants(self.limits).margin_m
        object.__setattr__(self, "_off_m", 0.5 * m if self.rules.off_route_m is None else self.rules.off_route_m)

    def start(self, world: KnownWorld, eff: VehicleState, t_s: float = 0.0) -> ControllerState:
        """The first plan, from the state the first command acts from (loitering when there is no route)."""
        return self._plan(self.idle(world), eff, t_s, Reason.START)

    def idle(self, world: KnownWorld) -> ControllerState:
        """The state before the first plan: pointing, nothing planned yet (`start` plans from it)."""
        planner = Planner(world, self.limits, self.params)
        pg = PointAndGo(self.target, self.limits, self.arrival_radius_m)
        return ControllerState(Phase.POINTING, pg, planner, None, -math.inf, ())

    def step(
        self,
        cs: ControllerState,
        eff_next: VehicleState,
        avoiding: bool,
        t_s: float,
        world: KnownWorld | None = None,
    ) -> ControllerState:
        """One tick: `eff_next` is the next tick's effect state, `world` the new world when it changed."""
        cs, reason = self.observe(cs, eff_next, avoiding, t_s, world)
        if reason is not None:
            return self._plan(cs, eff_next, t_s, reason, not cs.stale)
        return cs

    def observe(
        self,
        cs: ControllerState,
        eff_next: VehicleState,
        avoiding: bool,
        t_s: float,
        world: KnownWorld | None = None,
    ) -> tuple[ControllerState, Reason | None]:
        """`step` without planning: the state (the world taken in, the route's hint moved) and the reason to plan."""
        if world is not None:
            cs = cs._replace(planner=cs.planner.with_world(world), changed=True)
            route, mission = cs.route, cs.mission
            if route is not None and isinstance(mission, RouteMission) and not cs.planner.certify(route, mission.hint):
                cs = cs._replace(stale=True)
        w = cs.mission.where(eff_next) if isinstance(cs.mission, RouteMission) else None
        reason = self.decide(cs, eff_next, avoiding, t_s, cs.changed, not cs.stale, w)
        if reason is None and w is not None and isinstance(cs.mission, RouteMission) and w.piece != cs.mission.hint:
            cs = cs._replace(mission=RouteMission(cs.mission.route, self.limits, w.piece))
        return cs, reason

    def decide(
        self,
        cs: ControllerState,
        eff: VehicleState,
        avoiding: bool,
        t_s: float,
        changed: bool,
        valid: bool,
        where: Where | None = None,
    ) -> Reason | None:
        """The reason to plan now, if any (the rules of the module docstring, in their order).

        `changed`: the world changed since the last plan; `valid`: the route still holds in it;
        `where`: the effect state's projection on the route, when the caller has it already.
        """
        rules = self.rules
        since = t_s - cs.last_plan_s
        if cs.phase is not Phase.FOLLOWING:
            return Reason.RETRY if changed or since >= rules.retry_period_s else None
        if changed and not valid and since >= rules.world_period_s:
            return Reason.WORLD
        mission = cs.mission
        assert isinstance(mission, RouteMission)
        if since >= rules.replan_period_s:
            w = where if where is not None else mission.where(eff)
            off_m = self._off_m
            if rules.off_route_m is None and 0.0 < mission.route.margin_m < 2.0 * off_m:
                off_m = 0.5 * mission.route.margin_m  # a route planned with the smaller margin its goal allowed (P3)
            off = w.distance_m > off_m or abs(wrap_angle(eff.heading_rad - w.heading_rad)) > rules.off_heading_rad
            if off or avoiding:
                return Reason.PUSHED
        repaired = cs.route is not None and cs.route.repaired
        if changed and since >= (rules.world_period_s if repaired else rules.refresh_period_s):
            return Reason.REFRESH
        return None

    def to_repair(self, cs: ControllerState, reason: Reason) -> tuple[Route | None, int]:
        """The route a plan for `reason` repairs, and the piece it is flown from: the route the world change
        failed, for ``world`` in a world of real obstacles; else (None, 0), a plan from scratch. Not in a mapped
        world's optimistic one (P5 "Repair", 4): the old route's tail there crosses space only assumed free."""
        if (
            self.exact_world
            and reason is Reason.WORLD
            and cs.stale
            and cs.route is not None
            and isinstance(cs.mission, RouteMission)
        ):
            return cs.route, cs.mission.hint
        return None, 0

    def _plan(
        self, cs: ControllerState, eff: VehicleState, t_s: float, reason: Reason, valid: bool = True
    ) -> ControllerState:
        old, hint = self.to_repair(cs, reason)
        result = cs.planner.replan(eff, self.target, self.arrival_radius_m, old, hint)
        return self.adopt(cs, eff, t_s, reason, result, valid)

    def adopt(
        self,
        cs: ControllerState,
        eff: VehicleState,
        t_s: float,
        reason: Reason,
        result: Route | NoRoute,
        valid: bool = True,
    ) -> ControllerState:
        """The state after a plan from `eff` at `t_s` came to `result` (`valid`: the old route still holds)."""
        if isinstance(result, Route):
            outcome, phase = Outcome.PLANNED, TRANSITIONS[cs.phase][Outcome.PLANNED]
            narrowed = self._narrowed(result)
            repaired = ", repaired: re-joins the route it replaces (the shortest follows)" if result.repaired else ""
            message = f"route of {result.length_m:.0f} m{narrowed}{repaired}"
            margin = result.margin_m if narrowed else 0.0
            event = PlanEvent(t_s, reason, outcome, result.length_m, message, margin, result.repaired)
            follow = RouteMission(result, self.limits)
            # a repair leaves the world marked changed: the shortest route is planned as a refresh
            return ControllerState(phase, follow, cs.planner, result, t_s, (*cs.log, event), result.repaired)
        if cs.phase is Phase.FOLLOWING and valid and cs.route is not None and not result.proven:
            event = PlanEvent(t_s, reason, Outcome.KEPT, cs.route.length_m, f"kept the route: {result.reason}")
            return cs._replace(last_plan_s=t_s, log=(*cs.log, event), changed=False)
        closed = result.proven and self.exact_world
        outcome = Outcome.CLOSED if closed else Outcome.NO_ROUTE
        event = PlanEvent(t_s, reason, outcome, 0.0, result.reason)
        phase = TRANSITIONS[cs.phase][outcome]
        mission: RouteMission | PointAndGo | Loiter = cs.mission
        if closed and not isinstance(mission, Loiter):
            mission = Loiter(self._loiter_side(cs.planner, eff), self.limits)
        elif not closed and not isinstance(mission, PointAndGo):
            mission = PointAndGo(self.target, self.limits, self.arrival_radius_m)
        return ControllerState(phase, mission, cs.planner, None, t_s, (*cs.log, event))

    def _narrowed(self, route: Route) -> str:
        """What a route planned with a smaller margin than the planner's says of it (P3), else nothing."""
        m = self.params.constants(self.limits).margin_m
        if 0.0 < route.margin_m < m * (1.0 - 1e-9):
            return f", margin {route.margin_m:.1f} m (the goal allows no more than that; m = {m:.1f} m)"
        return ""

    def _loiter_side(self, planner: Planner, eff: VehicleState) -> int:
        """The side whose maneuver centre is farther from every obstacle."""
        rc = self.limits.turn_radius_m
        reach = 4.0 * rc
        best, side = -math.inf, 1
        for s in (1, -1):
            cx = eff.x_m - s * rc * math.sin(eff.heading_rad)
            cy = eff.y_m + s * rc * math.cos(eff.heading_rad)
            d = planner.point_clearance(cx, cy, reach)[0]
            if d > best:
                best, side = d, s
        return side
