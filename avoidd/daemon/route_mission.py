"""The daemon's ``mission: route`` (#11): the planner's route flown through the supervisor, planned off the tick.

`DaemonRoute.after_tick` runs once per control tick, after the tick's setpoint went out. It drives the
shared route pilot (`avoidd.planner.pilot.RoutePilot`, docs/planner.md, P7) as the headless loop does,
with one difference: a plan never runs in the tick. The pilot's `observe` (cheap: where the vehicle
is on the route, whether a plan is due by replan.py's table) runs in the tick; a due plan
(`PlanRequest.run`, a pure computation on immutable values) runs in a worker thread; the tick that
finds it finished hands the result to the pilot (`adopt`), and the supervisor flies the newest
mission from the next tick on (`Supervisor.with_mission`). Meanwhile the supervisor flies the mission
it had: point-and-go to the target before the first route, the previous route after. One plan runs
at a time; a plan falling due while one runs is asked for again by the table at the next tick, and
a world that changed while a plan ran is certified again when it is adopted (`RoutePilot.adopt`).

Threads: the asyncio loop runs receive, tick, send and heartbeat; each plan runs in its own daemon
thread (the interpreter switches threads every 5 ms, so the tick runs between a plan's slices; one
long call into GEOS or NumPy that holds the GIL delays it by that call). The plan's wall time is kept
(`plan_wall_s`).

What it reads of the controller, each tick: the decision (its effect state and command), the known
world (`Controller.world`: configured files and scenario, the fence once downloaded, a mapped
world's published knowledge) and the supervisor's limits (the ground track's in wind; epsilon as
conformance widens it, the turn limit as the autopilot lowers it). A changed world goes to the
pilot, changed limits retune it (a plan against them at once).

What it says (log and STATUSTEXT, docs/messages.md): each route planned, the fallback to
point-and-go where the search finds none (WARNING), and the loiter where none exists (CRITICAL).
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from avoidd.daemon.announce import CRITICAL, INFO, WARNING, Say
from avoidd.daemon.control import Controller
from avoidd.daemon.tick_values import TickReport
from avoidd.planner.goalmargin import floor_proof
from avoidd.planner.params import TURN_HEADROOM, PlannerParams, turn_radius_factor_for
from avoidd.planner.pilot import PlanRequest, RoutePilot
from avoidd.planner.planner import Planner
from avoidd.planner.replan import Outcome, PlanEvent
from avoidd.planner.route import Route
from avoidd.planner.search import NoRoute
from avoidd.vehicle import arc

log = logging.getLogger("avoidd.route")

VehicleLimit = Callable[[], tuple[float, str] | None]  # the vehicle's own turn-rate limit and why, once known
RETUNE_SETTLE_S = 2.0  # looser limits (epsilon returning) reach the pilot once unchanged this long


class _Plan:
    """One plan running in its own thread: `result` once `done`."""

    def __init__(self, req: PlanRequest) -> None:
        self.req = req
        self.result: Route | NoRoute | None = None
        self.wall_s = 0.0
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._run, name="avoidd-plan", daemon=True)
        self.thread.start()

    def _run(self) -> None:
        t0 = time.perf_counter()
        try:
            self.result = self.req.run()
        except BaseException as e:  # handed to the tick, which raises it (the daemon stops: a bug)
            self.error = e
        self.wall_s = time.perf_counter() - t0

    @property
    def done(self) -> bool:
        return not self.thread.is_alive()


class DaemonRoute:
    """The route mission of one daemon flight (docs/planner.md, "The daemon")."""

    def __init__(
        self,
        c: Controller,
        mapping: Any = None,
        params: PlannerParams | None = None,
        vehicle_limit: VehicleLimit | None = None,
    ) -> None:
        """`c`: the flight's controller (its target, arrival radius, world, limits); `mapping`: the shadow mapping
        whose knowledge the world is (None: the world is the real one, so a proven NoRoute is the truth);
        `params`: the planner's (None: its defaults, but for the routes' turn radius factor, which leaves the
        follower headroom on a real vehicle: `turn_radius_factor_for`, P6 "Headroom"); `vehicle_limit`: the
        vehicle's own turn-rate limit as its autopilot's parameters give it (`Tuning.turn_limit`; None when it has
        none), which that factor follows."""
        assert c.cfg.target is not None, "mission: route has a target (the configuration's rule)"
        self.world = c.world
        self.limits = self.seen_limits = c.supervisor.limits
        self.seen_since_s = 0.0
        self.configured_eps_m = c.watch.configured_m  # the margin the proofs of no route are judged at
        self.vehicle_limit = vehicle_limit
        f = turn_radius_factor_for(self.limits.max_turn_rate_rad_s, None)
        self.params = params or PlannerParams(turn_radius_factor=f)
        self.tuned = params is None  # the factor follows the limits (not where the caller chose the parameters)
        self.pilot = RoutePilot(self.limits, c.cfg.target, c.arrival_radius_m, c.world, mapping, self.params)
        self.started = False
        self.running: _Plan | None = None
        self.said = 0  # the pilot's plan events already said
        self.plan_wall_s: list[float] = []  # every plan's wall time in its thread (s)
        self.widened_eps_m: dict[int, float] = {}  # plan event index -> the epsilon its plan had, where widened

    @property
    def phase(self) -> str:
        """The route controller's phase: following, pointing or loitering."""
        return self.pilot.state.phase.value

    def after_tick(self, now_s: float, c: Controller, report: TickReport) -> list[Say]:
        """This tick seen (after its setpoint went out): a finished plan adopted, a due plan started; what to say."""
        d = report.decision
        before = self.pilot.mission
        self._adopt_finished()
        self._retune(now_s, c)
        if d is not None:  # (a blind tick keeps a changed world for the next tick with a decision)
            world = c.world if c.world is not self.world else None  # the fence or a knowledge update, swapped in
            self.world = c.world
            if not self.started:
                self.pilot.known = c.world
                lim = self.limits
                eff = arc(d.effect_state, d.omega_cmd_rad_s, lim.step_s, lim.speed_m_s)
                self._start(self.pilot.request_start(eff, now_s + lim.step_s, report.state))
                self.started = True
            else:
                req = self.pilot.observe(d, now_s, world, report.state)
                if req is not None and self.running is None:
                    self._start(req)
        if self.pilot.mission is not before:
            c.supervisor = c.supervisor.with_mission(self.pilot.mission)
        return self._news()

    def _retune(self, now_s: float, c: Controller) -> None:
        """New limits to the pilot: stricter ones at once (the route may not hold in them), looser ones once settled.

        Stricter: epsilon widened, a lower turn limit. A route certified with the wider margin holds in the
        narrower one, so while epsilon returns (in 5 % steps of eps_0) the pilot is retuned once it has not
        changed for RETUNE_SETTLE_S, not at each step.
        """
        lim = c.supervisor.limits
        if lim != self.seen_limits:
            self.seen_limits, self.seen_since_s = lim, now_s
        found = self.vehicle_limit() if self.vehicle_limit is not None else None
        f = turn_radius_factor_for(lim.max_turn_rate_rad_s, None if found is None else found[0])
        if self.tuned and f != self.params.turn_radius_factor:
            self.params = replace(self.params, turn_radius_factor=f)
            log.info(
                "routes turn on circles of %.3f r_c: %.0f %% of the turn-rate limit left to the follower (%s)",
                f, 100.0 * TURN_HEADROOM, found[1] if found is not None else f"omega_max {lim.max_turn_rate_rad_s:g}",
            )  # fmt: skip
            self.limits = lim
            self.pilot.retune(lim, self.params)
            return
        if lim == self.limits:
            return
        stricter = (
            lim.tolerance_m > self.limits.tolerance_m or lim.max_turn_rate_rad_s < self.limits.max_turn_rate_rad_s
        )
        if stricter or now_s - self.seen_since_s >= RETUNE_SETTLE_S:
            self.limits = lim
            self.pilot.retune(lim)

    def _start(self, req: PlanRequest) -> None:
        self.running = _Plan(req)

    def _adopt_finished(self) -> None:
        p = self.running
        if p is None or not p.done:
            return
        self.running = None
        if p.error is not None:
            raise p.error
        assert p.result is not None
        self.plan_wall_s.append(p.wall_s)
        first = len(self.pilot.log)
        self.pilot.adopt(p.req, self._judged(p.req, p.result))
        eps = p.req.planner.limits.tolerance_m
        if eps > self.configured_eps_m * (1.0 + 1e-9):  # the operator is told why the route is not the usual one
            self.widened_eps_m.update(dict.fromkeys(range(first, len(self.pilot.log)), eps))

    def _judged(self, req: PlanRequest, result: Route | NoRoute) -> Route | NoRoute:
        """A proof of no route made with epsilon widened is no proof: it holds only until epsilon returns.

        The proofs (`avoidd.planner.reach`) are made with the limits the plan had. While the conformance watch
        has epsilon widened (the vehicle departing from the model) they prove the target out of the supervisor's
        reach only for now: the vehicle points (flies point-and-go, the supervisor keeping it safe) rather than
        loiters, and plans again as epsilon returns. But a target whose arrival disc is below the margin floor with
        the configured epsilon (`floor_proof`, docs/planner.md, P3 "Below the floor") stays below it whatever the
        watch says, since a wider epsilon only narrows it: that proof is the truth, and the vehicle loiters.
        """
        eps, eps0 = req.planner.limits.tolerance_m, self.configured_eps_m
        if isinstance(result, NoRoute) and result.proven and eps > eps0 * (1.0 + 1e-9):
            p = req.planner
            still = floor_proof(Planner(p.world, replace(p.limits, tolerance_m=eps0), p.params), req.target,
                                req.arrival_radius_m)  # fmt: skip
            if still is not None:  # below the floor with the configured epsilon too: the truth, not for now
                return NoRoute(still, proven=True)
            why = f"{result.reason} (with epsilon widened to {eps:.1f} m; configured {eps0:.1f} m)"
            return NoRoute(why, proven=False)
        return result

    def _news(self) -> list[Say]:
        """The plans adopted since the last tick: logged, and said to the ground station where they matter."""
        out: list[Say] = []
        events = self.pilot.log
        for i in range(self.said, len(events)):
            out.extend(self._say(events[i], events[i - 1] if i > 0 else None, self.widened_eps_m.pop(i, None)))
        self.said = len(events)
        return out

    def _say(self, e: PlanEvent, prev: PlanEvent | None, widened_eps_m: float | None = None) -> list[Say]:
        """What one plan event says: a log line, and a STATUSTEXT where it matters.

        A plan made while the conformance watch had epsilon widened says so (the epsilon it had and the
        configured one): a passage narrower than 2 (r_c + eps') is closed to it, so its route goes round, or
        there is none, until epsilon returns (docs/planner.md, P10).
        """
        again = prev is not None and prev.outcome is e.outcome and e.outcome is not Outcome.PLANNED
        where = f"route {e.reason.value} at t={e.t_s:.1f} s"
        message = e.message
        if widened_eps_m is not None and "epsilon widened" not in message:  # (`_judged` may have said it)
            message += (
                f" (planned with epsilon widened to {widened_eps_m:.1f} m; configured {self.configured_eps_m:.1f} m)"
            )
        if e.outcome is Outcome.PLANNED:
            log.info("%s: %s", where, message)
            narrow = f", margin {e.narrowed_margin_m:.1f} m" if e.narrowed_margin_m > 0.0 else ""
            eps = "" if widened_eps_m is None else f", eps {widened_eps_m:.0f} m"
            repair = ", repair" if e.repaired else ""
            return [Say(INFO, "route", f"route {e.route_length_m:.0f} m ({e.reason.value}{repair}{narrow}{eps})")]
        if e.outcome is Outcome.KEPT:
            log.info("%s: %s", where, message)
            return []
        if e.outcome is Outcome.NO_ROUTE:
            log.log(
                logging.INFO if again else logging.WARNING,
                "%s: the planner found no certified route (%s): flying point_and_go instead, the supervisor keeps "
                "it safe; planning again as the world changes and every %g s",
                where,
                message,
                self.pilot.controller.rules.retry_period_s,
            )
            return [] if again else [Say(WARNING, "route", "no route found: point_and_go")]
        log.log(
            logging.INFO if again else logging.ERROR,
            "%s: no feasible route reaches the target (%s): loitering on the safe circle, planning again as the "
            "world changes",
            where,
            message,
        )
        return [] if again else [Say(CRITICAL, "route", "target unreachable: loitering")]


def route_for(c: Controller, mapping: Any = None, vehicle_limit: VehicleLimit | None = None) -> DaemonRoute | None:
    """The flight's route mission (None unless ``mission: route``); `vehicle_limit` as `DaemonRoute` takes it."""
    return DaemonRoute(c, mapping, vehicle_limit=vehicle_limit) if c.cfg.mission == "route" else None
