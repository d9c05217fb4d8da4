"""The planner: a world, a vehicle and its parameters; plans routes and re-certifies them (P3-P5, P7).

`Planner` is immutable in everything that decides an answer; it memoises each obstacle's
geometry and candidate circles (immutable obstacles, so the memo never changes a result) and
hands them on to the planner of a changed world for the obstacles the two share, which is what
makes a replan after a local change cheap.

>>> from avoidd.geometry.obstacles import Circle
>>> from avoidd.vehicle import VehicleLimits, VehicleState
>>> from avoidd.world import KnownWorld
>>> lim = VehicleLimits(300.0, 0.3, 0.02, 0.01, 27.0)
>>> p = Planner(KnownWorld((Circle((6000.0, 0.0), 800.0),), cell_m=2000.0), lim)
>>> route = p.plan(VehicleState(0.0, 0.0, 0.0), (12000.0, 0.0))
>>> 12000.0 < route.length_m < 12400.0
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from shapely.geometry.base import BaseGeometry

from avoidd.planner.candidates import ARRIVAL_KEEP, ARRIVAL_KEEP_RING, CircleSpec, InnerRing, arrival_circles
from avoidd.planner.certmemo import CertMemo
from avoidd.planner.clearance import Clearance, box_gap
from avoidd.planner.goalmargin import floor_proof, freest_goal, goal_margin, no_goal_holds
from avoidd.planner.params import PlannerConstants, PlannerParams
from avoidd.planner.reach import cut_off_proof, free_space, target_proof
from avoidd.planner.repair import Rejoin, rejoins_of
from avoidd.planner.route import Line, Piece, Route
from avoidd.planner.search import NoRoute, Search
from avoidd.planner.witness import certify
from avoidd.vehicle import VehicleLimits, VehicleState
from avoidd.world import KnownWorld

GOAL_DISC_POINTS = 16  # goals on the arrival disc when the target itself cannot be witnessed
GOAL_DISC_SHARE = 0.9  # ... at this share of the arrival radius


@dataclass
class _Memo:
    clearance: Clearance
    circles_of: dict[int, list[CircleSpec]]
    rings_of: dict[int, InnerRing] = field(default_factory=dict)
    last: Search | None = None  # the last search, for its counters (benchmarks, logs)
    free: list[BaseGeometry] | None = None  # the free space's components, once a search failed (reach.py)
    certs: CertMemo = field(default_factory=CertMemo)  # what searches learnt of moves (certmemo.py)
    added: list[tuple[float, float, float, float]] = field(default_factory=list)  # boxes new since the parent world
    # the passage circles of an obstacle for a target (candidates.passage_circles), by (obstacle, target)
    passages: dict[tuple[int, float, float], list[CircleSpec]] = field(default_factory=dict)
    narrow: dict[tuple[tuple[float, float], float], tuple[Planner | None, str, bool]] = field(default_factory=dict)


@dataclass(frozen=True)
class Planner:
    """Routes through one known world for one vehicle."""

    world: KnownWorld
    limits: VehicleLimits
    params: PlannerParams = PlannerParams()
    _memo: _Memo = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        k = self.constants
        object.__setattr__(self, "_memo", _Memo(Clearance(self.world, k.grown_m, k.eps + k.margin_m), {}, {}))

    @property
    def constants(self) -> PlannerConstants:
        return self.params.constants(self.limits)

    @property
    def last_search(self) -> Search | None:
        """The last plan's search (its counters: expansions, validations, restarts, obstacles examined)."""
        return self._memo.last

    def with_world(self, world: KnownWorld) -> Planner:
        """The planner of a changed world, keeping what it knew of the obstacles both worlds share."""
        new = Planner(world, self.limits, self.params)
        old = self._memo
        k = self.constants
        new._memo.clearance = Clearance(world, k.grown_m, k.eps + k.margin_m, carry=old.clearance)
        by_id = {id(o): i for i, o in enumerate(self.world.obstacles)}
        renamed: dict[int, int] = {}
        added = []
        for i, o in enumerate(world.obstacles):
            j = by_id.get(id(o))
            if j is None:
                added.append(world.bounds_of(i))
                continue
            renamed[j] = i
            if j in old.circles_of:
                new._memo.circles_of[i] = old.circles_of[j]
            if j in old.rings_of:
                new._memo.rings_of[i] = old.rings_of[j]
        removed = set(range(len(self.world.obstacles))) - renamed.keys()
        new._memo.added = added
        # An obstacle's passage circles read only the obstacles whose boxes come within
        # D = 2 free_m + max(R + m, 2 r_c) of its own (docs/planner.md, P5): kept where nothing was added or removed
        # within 2 free_m + R + m + 2 r_c >= D.
        changed = added + [self.world.bounds_of(j) for j in removed]
        reach = 2.0 * k.free_m + k.witness_m + 2.0 * k.rc
        for (j, tx, ty), specs in old.passages.items():
            now = renamed.get(j)
            if now is not None and all(box_gap(world.bounds_of(now), b) > reach for b in changed):
                new._memo.passages[(now, tx, ty)] = specs
        new._memo.certs = old.certs.carried(k.rc + k.grown_m + k.tol, added, removed, renamed)
        return new

    def point_clearance(self, x: float, y: float, reach_m: float) -> tuple[float, int]:
        """(distance to the nearest obstacle, its index), or (reach_m, -1) when none is within reach."""
        best, which = reach_m, -1
        obstacles = self.world.obstacles
        for i in self.world.near(x, y, reach_m):
            d = obstacles[i].distance(x, y, reach_m)
            if d < best:
                best, which = d, i
        return best, which

    def plan(self, start: VehicleState, target: tuple[float, float], arrival_radius_m: float = 0.0) -> Route | NoRoute:
        """The shortest certified route from `start` (the state its first command acts from) to the target (P5).

        A `NoRoute` says whether no feasible route exists at all (`proven`, P7: none that keeps at least the margin
        floor, `goalmargin.floor_proof`, or no flight at all, `reach.target_proof`) or the search found none.
        Where the margin m leaves no goal a witness can end on, but a smaller one does, the route is planned
        again with the margin the goal allows (`goal_margin`, P3 "A goal nearer than the margin"); the
        route says its margin (`Route.margin_m`).
        """
        why = target_proof(self.world, self.limits, target, arrival_radius_m) or floor_proof(
            self, target, arrival_radius_m
        )
        if why is not None:
            return NoRoute(why, proven=True)
        narrow, why_not, hopeless = self._narrowed(target, arrival_radius_m)
        if narrow is not None and hopeless:  # the search with m is skipped: it can only fail, slowly
            found = NoRoute(f"no goal can end a route with the margin m = {self.constants.margin_m:.2f} m")
        else:
            first = self._plan(start, target, arrival_radius_m)
            if isinstance(first, Route) or first.proven:
                return first
            found = first
        if narrow is None:
            return NoRoute(f"{found.reason}; {why_not}") if why_not else found
        again = narrow._plan(start, target, arrival_radius_m)
        if isinstance(again, Route) or again.proven:
            return again
        return NoRoute(
            f"{found.reason}; with the margin the goal allows, {narrow.constants.margin_m:.2f} m: {again.reason}"
        )

    def replan(
        self,
        start: VehicleState,
        target: tuple[float, float],
        arrival_radius_m: float,
        old: Route | None = None,
        from_index: int = 0,
    ) -> Route | NoRoute:
        """A plan after the world changed under route `old` (flown from piece `from_index`): its repair where one
        is found (`repair`), else a plan (`plan`)."""
        if old is not None:
            repaired = self.repair(start, old, from_index, target, arrival_radius_m)
            if repaired is not None:
                return repaired
        return self.plan(start, target, arrival_radius_m)

    def repair(
        self, start: VehicleState, old: Route, from_index: int, target: tuple[float, float], arrival_radius_m: float
    ) -> Route | None:
        """The route from `start` that re-joins `old` beyond the pieces this world fails (P5 "Repair"), or None.

        `old` itself where all of it from `from_index` on holds. The old route is certified from its end back to
        the last part that fails; the circles it turns on beyond, and circles tangent to its lines there, are ends
        of the search, each with the old route from there (`repair.rejoins_of`). None where nothing is left to
        re-join, the route was planned for another target, r_c, eps or margin (its certificate R + m is not this
        planner's: new limits), or the search finds no route.
        """
        k = self.constants
        same_m = abs(old.margin_m - k.margin_m) <= 1e-9 * k.margin_m
        if old.target != target or not same_m or abs(old.certified_m - k.witness_m) > 1e-9 * k.witness_m:
            return None  # planned for another target, or with other r_c, eps or m (new limits): its tail may not fly
        rejoins = rejoins_of(old, from_index, self._holds, k.rho, k.rho)
        if rejoins is None:
            return old  # it holds from from_index on
        if not rejoins:
            return None
        found = self._plan(start, target, arrival_radius_m, rejoins)
        return found if isinstance(found, Route) else None

    def _narrowed(self, target: tuple[float, float], arrival_radius_m: float) -> tuple[Planner | None, str, bool]:
        """The planner of the margin the goal allows where it is below m and not below the floor, else None and
        why not; and whether no goal can end a route with m at all (`no_goal_holds`). Memoised."""
        key = (target, arrival_radius_m)
        memo = self._memo.narrow
        if key not in memo:
            m2, why_not = goal_margin(self, target, arrival_radius_m, GOAL_DISC_SHARE)
            narrow = None if m2 is None else Planner(self.world, self.limits, replace(self.params, margin_m=m2))
            hopeless = no_goal_holds(self, self._goals(target, arrival_radius_m, True))
            memo[key] = (narrow, why_not, hopeless)
        return memo[key]

    def _goals(
        self, target: tuple[float, float], arrival_radius_m: float, reachable: bool
    ) -> list[tuple[float, float]]:
        """The goals (P3): the target where it can be witnessed, the arrival disc's points at GOAL_DISC_SHARE of its
        radius, and, where the target cannot be, the disc's freest point (goalmargin.py)."""
        goals: list[tuple[float, float]] = [target] if reachable else []
        if arrival_radius_m > 0.0:
            r = GOAL_DISC_SHARE * arrival_radius_m
            goals += [
                (
                    target[0] + r * math.cos(2 * math.pi * j / GOAL_DISC_POINTS),
                    target[1] + r * math.sin(2 * math.pi * j / GOAL_DISC_POINTS),
                )
                for j in range(GOAL_DISC_POINTS)
            ]
            if not reachable:
                goals.append(freest_goal(self, target, arrival_radius_m, GOAL_DISC_SHARE))
        return goals

    def _plan(
        self,
        start: VehicleState,
        target: tuple[float, float],
        arrival_radius_m: float,
        rejoins: list[Rejoin] | None = None,
    ) -> Route | NoRoute:
        """One search with this planner's margin (P5), with the ends a repair re-joins the old route on."""
        k = self.constants
        reach = k.free_m + k.rho + arrival_radius_m  # the arrival circles' reach: farther obstacles do not matter
        d_t, which = self.point_clearance(target[0], target[1], reach)
        r_m = k.rc + k.eps
        sx, sy, th = start
        best = -math.inf
        for side in (1, -1):
            cx, cy = sx - side * k.rc * math.sin(th), sy + side * k.rc * math.cos(th)
            best = max(best, self.point_clearance(cx, cy, k.witness_m + k.margin_m)[0] - r_m)
        if best <= 0.0:
            return NoRoute("no avoidance maneuver is viable from the start")
        # The first move keeps what the start has when that is less than m (P7): half its clearance
        # beyond r_c + eps, up to m.
        first = r_m + min(k.margin_m, 0.5 * best)
        reachable = d_t >= k.eps + k.margin_m + k.tol
        # Arriving is entering the arrival disc: its points at GOAL_DISC_SHARE of its radius are goals too, so
        # the route is the shortest into the disc (over an obstacle's corner beside the target, say).
        goals = self._goals(target, arrival_radius_m, reachable)
        if not goals:
            return self._unless_cut_off(
                start,
                target,
                arrival_radius_m,
                NoRoute(
                    f"the target is {d_t:.1f} m from obstacles[{which}]: the planner ends a route only where a "
                    f"maneuver centre keeps r_c + eps + m = {k.witness_m:.1f} m clear (it needs eps + m = "
                    f"{k.eps + k.margin_m:.1f} m), and gives no arrival radius to end short of it"
                ),
            )
        memo = self._memo
        # arrival circles through the target itself, or, when it cannot be reached, through the disc's points
        arrival = self._arrival(goals[:1] if reachable else goals, which) if d_t < reach else []
        search = Search(
            memo.clearance,
            k,
            start,
            goals,
            target,
            first,
            memo.circles_of,
            memo.rings_of,
            arrival,
            memo.certs,
            memo.passages,
            rejoins,
            0.0 if rejoins is None else k.params.repair_slack,  # a repair only is weighted
        )
        # a repair's graph: the corridor to where the old route is re-joined first (its nearest end); the rest
        # joins when a move meets it
        search.seed(k.params.corridor_rc * k.rc, _nearest_end(rejoins, start) if rejoins else None)
        result = search.run(k.params.max_expansions)
        memo.last = search
        if isinstance(result, Route):
            return replace(result, margin_m=k.margin_m, repaired=search.rejoined)
        return self._unless_cut_off(start, target, arrival_radius_m, result)

    def _unless_cut_off(
        self, start: VehicleState, target: tuple[float, float], arrival_radius_m: float, found: NoRoute
    ) -> NoRoute:
        """The search's NoRoute, or the proof that none exists from this start (`reach.cut_off_proof`)."""
        if self._memo.free is None:
            self._memo.free = free_space(self.world, self.limits)
        why = cut_off_proof(self._memo.free, self.limits, start, target, arrival_radius_m)
        return found if why is None else NoRoute(why, proven=True)

    def _arrival(self, goals: list[tuple[float, float]], which: int) -> list[CircleSpec]:
        """Arrival circles through the goals, where obstacle `which` is near enough to decide the heading (P3)."""
        k = self.constants
        cap = k.free_m + 1.0
        _, qx, qy = self.world.obstacles[which].nearest(*goals[0])
        dx, dy = goals[0][0] - qx, goals[0][1] - qy
        dn = math.hypot(dx, dy)
        away = (dx / dn, dy / dn) if dn > 0.0 else None
        keep = ARRIVAL_KEEP if len(goals) == 1 else ARRIVAL_KEEP_RING
        out: list[CircleSpec] = []
        for g in goals:
            out += arrival_circles(g, k, lambda x, y: self.point_clearance(x, y, cap)[0], keep, away)
        return out

    def certify(self, route: Route, from_index: int = 0) -> bool:
        """Is the route, from piece `from_index` on, still certified in this world (P4, P7)?

        Every piece is certified, nearest an obstacle new since the parent world (`with_world`) first:
        those are the ones a local change can fail (the answer is the same, found sooner when it is no).
        """
        pieces = route.pieces[from_index:]
        added = self._memo.added

        def gap(p: Piece) -> float:
            """How far the piece's box (an arc's: its circle's) lies from the nearest new obstacle's box."""
            if isinstance(p, Line):
                box = (min(p.ax, p.bx), min(p.ay, p.by), max(p.ax, p.bx), max(p.ay, p.by))
            else:
                box = (p.cx - p.radius_m, p.cy - p.radius_m, p.cx + p.radius_m, p.cy + p.radius_m)
            return min(box_gap(box, b) for b in added)

        ordered = sorted(pieces, key=gap) if added else pieces
        return all(self._holds(p) for p in ordered)

    def _holds(self, piece: Piece) -> bool:
        """Is the piece certified in this world (P4, the fast certificate at R + m)?"""
        k = self.constants
        return certify(piece, self._memo.clearance, k.rc, k.tol).ok


def _nearest_end(rejoins: list[Rejoin], start: VehicleState) -> tuple[float, float]:
    """The point where the nearest re-join circle meets the old route (its departure)."""
    best = min(rejoins, key=lambda r: math.hypot(r.cx - start.x_m, r.cy - start.y_m))
    return (best.cx + best.radius_m * math.cos(best.phi_out), best.cy + best.radius_m * math.sin(best.phi_out))
