"""The route mission of one flight: the pure RouteController driven tick by tick (docs/planner.md, P7).

Both shells fly it: the headless loop (`avoidd.offline.simulate`) and the daemon
(`avoidd.daemon.route_mission`). The controller is pure (`avoidd.planner.replan`); a `RoutePilot`
holds its state between ticks, gives the shell the mission to fly whenever it changes, and keeps
every route planned. In a mapped world it also keeps what the sensor saw and plans against the
optimistic world built from it (`avoidd.planner.optimism`), which proves nothing: there the
controller points (flies point-and-go) rather than loiters when it finds no route.

Planning is the one slow step. `after_tick` plans in place (the headless loop); a shell that must
not plan in its tick takes the plan out (`observe` returns a `PlanRequest`, whose `run` is a pure
computation on immutable values that may run in another thread) and hands its result back
(`adopt`). The world may change while the plan runs: the route is then certified again in the
world the controller has by then, and planned again at once if it no longer holds.

No I/O and no clock: the shells give it the time.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from avoidd.planner.optimism import OptimisticWorlds, SeenSurface, hits
from avoidd.planner.params import PlannerParams
from avoidd.planner.planner import Planner
from avoidd.planner.replan import ControllerState, PlanEvent, Reason, ReplanRules, RouteController
from avoidd.planner.route import Route
from avoidd.planner.search import NoRoute
from avoidd.supervisor.mission import Mission
from avoidd.supervisor.supervisor import Decision
from avoidd.vehicle import VehicleLimits, VehicleState, arc
from avoidd.world import KnownWorld

SEEN_DEPTH_RC = 1.0  # the planner assumes an obstacle this many r_c deep behind the surface the sensor saw
OPTIMISM_PERIOD_S = 1.0  # what was seen reaches the planning world at most this often (republishing: at once)


class PlanRequest(NamedTuple):
    """A plan to make: from `eff` (the state its first command acts from), at `t_s`, for `reason`."""

    planner: Planner
    eff: VehicleState
    t_s: float
    reason: Reason
    target: tuple[float, float]
    arrival_radius_m: float
    old: Route | None = None  # the route the world change failed, to repair (flown from piece from_index)
    from_index: int = 0

    def run(self) -> Route | NoRoute:
        """The plan itself (pure, on immutable values: it may run in a worker thread)."""
        return self.planner.replan(self.eff, self.target, self.arrival_radius_m, self.old, self.from_index)


class RoutePilot:
    """The route mission of one flight (the shells' only mutable part of it)."""

    def __init__(
        self,
        limits: VehicleLimits,
        target: tuple[float, float],
        arrival_radius_m: float,
        world: KnownWorld,
        mapping: Any = None,
        params: PlannerParams | None = None,
        rules: ReplanRules | None = None,
    ) -> None:
        """Nothing is planned yet (`start` or `request_start` plans).

        `world`: the known world (in a mapped world, the knowledge at the start); `mapping`: the shadow
        mapping whose sensor (`model`, `period_s`) the optimistic world is built from (None: plan
        against `world` as it is, which is then the real one, unless `mapping.pessimistic` says that its
        knowledge holds more than the obstacles, as a range sensor's does: a proof of no route there proves
        nothing and the controller points instead of loitering).
        """
        self.mapping: Any = mapping if hasattr(mapping, "model") else None
        self.controller = RouteController(
            limits,
            target,
            arrival_radius_m,
            params or PlannerParams(),
            rules or ReplanRules(),
            # a proof of no route loiters only in worlds of real obstacles: not in the optimistic world of a shadow
            # mapping, nor in a knowledge that says it is pessimistic (a range sensor's: shadows where nothing is)
            exact_world=self.mapping is None and not getattr(mapping, "pessimistic", False),
        )
        self.known = world
        self.worlds = OptimisticWorlds()
        self.seen = SeenSurface(SEEN_DEPTH_RC * limits.turn_radius_m)
        self._next_view_s = 0.0
        self._seen_planned = self.seen
        self._next_world_s = 0.0
        self.state: ControllerState = self.controller.idle(world)
        self.routes: list[Route] = []

    @property
    def limits(self) -> VehicleLimits:
        return self.controller.limits

    @property
    def mission(self) -> Mission:
        return self.state.mission

    @property
    def log(self) -> tuple[PlanEvent, ...]:
        return self.state.log

    def start(self, eff: VehicleState, t_s: float, state: VehicleState | None = None) -> Mission:
        """Plan at once from `eff` (the state the first command acts from); `state`: where the sensor is."""
        req = self.request_start(eff, t_s, state)
        self.adopt(req, req.run())
        return self.mission

    def request_start(self, eff: VehicleState, t_s: float, state: VehicleState | None = None) -> PlanRequest:
        """The first plan (or the first after the shell engages again), to run and `adopt`."""
        planning = self.known
        if self.mapping is not None:
            self._view(state if state is not None else eff, t_s)
            planning = self.worlds.world(self.known, self.seen)
            self._seen_planned = self.seen
        self.state = self.controller.idle(planning)
        return self._request(eff, t_s, Reason.START)

    def after_tick(
        self, d: Decision, t_s: float, world: KnownWorld | None, state: VehicleState | None = None
    ) -> Mission | None:
        """One tick, planning in place: the mission for the next tick when it changed, else None."""
        before = self.state.mission
        req = self.observe(d, t_s, world, state)
        if req is not None:
            self.adopt(req, req.run())
        return self.state.mission if self.state.mission is not before else None

    def observe(
        self, d: Decision, t_s: float, world: KnownWorld | None, state: VehicleState | None = None
    ) -> PlanRequest | None:
        """Take in what the tick saw and decide; a `PlanRequest` when a plan is due.

        `world`: the new known world when the knowledge changed this tick; `state`: the measured state
        (where the sensor is, in a mapped world). The mission's progress along its route moves on here
        (read `mission` after it).
        """
        lim = self.limits
        world = self._planning_world(t_s, world, state)
        eff_next: VehicleState = arc(d.effect_state, d.omega_cmd_rad_s, lim.step_s, lim.speed_m_s)
        self.state, reason = self.controller.observe(self.state, eff_next, d.mode.avoiding, t_s + lim.step_s, world)
        return None if reason is None else self._request(eff_next, t_s + lim.step_s, reason)

    def adopt(self, req: PlanRequest, result: Route | NoRoute) -> None:
        """The plan's result taken in (read `mission` after it)."""
        prev = self.state
        cs = self.controller.adopt(self.state, req.eff, req.t_s, req.reason, result, not self.state.stale)
        moved = self.state.planner is not req.planner  # the world changed while it planned
        if isinstance(result, Route) and moved and not self.state.planner.certify(result):
            cs = cs._replace(changed=True, stale=True)  # the route must hold in the world the controller has now
        self.state = cs
        if cs.route is not None and cs.route is not prev.route:
            self.routes.append(cs.route)

    def retune(self, limits: VehicleLimits, params: PlannerParams | None = None) -> None:
        """New vehicle limits (a lower turn-rate limit, a widened margin) or planner parameters (a turn radius factor
        for a vehicle at its own turn limit): plan again against them."""
        c = self.controller
        p = c.params if params is None else params
        self.controller = RouteController(limits, c.target, c.arrival_radius_m, p, c.rules, c.exact_world)
        planner = Planner(self.state.planner.world, limits, p)
        self.state = self.state._replace(planner=planner, changed=True, stale=True, last_plan_s=-1e9)

    def _request(self, eff: VehicleState, t_s: float, reason: Reason) -> PlanRequest:
        c = self.controller
        old, hint = self.controller.to_repair(self.state, reason)
        return PlanRequest(self.state.planner, eff, t_s, reason, c.target, c.arrival_radius_m, old, hint)

    def _view(self, state: VehicleState, t_s: float) -> None:
        """What the sensor hits from here joins the seen surface (at the mapping's own period)."""
        if t_s + 1e-9 < self._next_view_s:
            return
        self._next_view_s = t_s + self.mapping.period_s
        self.seen = self.seen.with_hits(*hits(self.mapping.model, self.known, state.x_m, state.y_m))

    def _planning_world(self, t_s: float, world: KnownWorld | None, state: VehicleState | None) -> KnownWorld | None:
        """The world the planner plans against when it changed this tick (the optimistic one, when mapped)."""
        if self.mapping is None:
            if world is not None:
                self.known = world
            return world
        if world is not None:
            self.known = world
        if state is not None:
            self._view(state, t_s)
        # The planning world follows the knowledge when it is republished, and what was seen at most
        # every OPTIMISM_PERIOD_S (each rebuild costs the planner its memo of the parts).
        fresh = self.seen is not self._seen_planned and t_s >= self._next_world_s
        if world is None and not fresh:
            return None
        self._seen_planned = self.seen
        self._next_world_s = t_s + OPTIMISM_PERIOD_S
        return self.worlds.world(self.known, self.seen)
