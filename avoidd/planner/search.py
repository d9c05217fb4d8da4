"""The search: A* over a tangent graph of directed circles, validated lazily, growing with the obstacles it meets (P5).

A state is (circle i, the circle h it was reached from): the tangent from h fixes the arrival
angle on i, so the cost of reaching i that way is exact. A move from (i, h) to (j, i) flies the
arc on i from its arrival angle to the tangent's departure point, then the tangent; its cost is
their length, and the heuristic is the straight distance from the arrival point to the nearest
goal (admissible and consistent): the straight distance first, refined by the Dubins length from
the arrival pose (`dubins.py`) when the move is popped (a move whose refined f is behind the
heap's best goes back in with it).

Work is done only for what is popped. Expanding a state computes every tangent out of it at once
(numpy) and sorts them by f, but puts only a cursor on the heap (partial expansion): popping the
cursor yields the next move and puts the cursor back with the one after. A popped move is
certified (`witness.certify`) then: the tangent once per circle pair, the arc as the prefix of
the circle from the arrival angle that is known to be witnessed (a longer arc from the same
state extends that prefix, a shorter one is known at once). A move that fails is dropped; the
obstacles that blocked it join the graph with their circles if they were not in it, and the
search starts again with what it learned. The first goal popped with a certified move ends the
search: the shortest certified chain through the graph's circles.

A repair after a local change (P5 "Repair") gives the search more ends (`repair.Rejoin`): circles
on which it re-joins the old route beyond the change, each with the old route from there, which holds
in the new world. A move onto one is keyed at its route's exact length (the arc on to the old
departure, then the old tail), every other move at g + w h with w = 1 + slack (weighted A*): the
route found is within w of the shortest chain through the graph's circles.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from avoidd.geometry.measurement import point_segment_distance
from avoidd.planner.candidates import (
    CircleSpec,
    InnerRing,
    circles_for,
    inner_ring,
    passage_circles,
)
from avoidd.planner.certmemo import CertMemo
from avoidd.planner.clearance import Clearance
from avoidd.planner.dubins import dubins_length
from avoidd.planner.moves import Graph, MoveChecker
from avoidd.planner.params import PlannerConstants
from avoidd.planner.repair import Rejoin
from avoidd.planner.route import Arc, Line, Piece, Route
from avoidd.planner.tangents import sweep_rad, sweeps_rad, tangents
from avoidd.vehicle import VehicleState


@dataclass(frozen=True)
class NoRoute:
    """Why no route was found; `reason` is one line for an operator.

    `proven`: no feasible route exists at all (the target inside an obstacle, its whole arrival disc
    nearer an obstacle than the supervisor ever lets the vehicle come, or than eps + the margin floor a
    route keeps; docs/planner.md, P3 "Below the floor", P7). Otherwise the search merely found none: a
    route it cannot see may still exist (P5, incompleteness).
    """

    reason: str
    proven: bool = False


@dataclass
class _State:
    circle: int
    came_from: int  # the circle it was reached from (-1 for a start state)
    parent: int  # index of the parent state (-1 for a start state)
    phi_in: float
    g: float
    pieces: tuple[Piece, ...]  # the move that reached it: the arc on the parent's circle, the tangent
    moves: tuple[list, ...] = ()  # the sorted moves out of it (filled when expanded)


class Search:
    """One plan's search; `run` returns the route or why there is none. Not reused across plans."""

    def __init__(
        self,
        clearance: Clearance,
        k: PlannerConstants,
        start: VehicleState,
        goals: list[tuple[float, float]],
        target: tuple[float, float],
        first_witness_m: float,
        circles_of: dict[int, list[CircleSpec]],
        rings_of: dict[int, InnerRing],
        arrival: list[CircleSpec] | None = None,
        memo: CertMemo | None = None,
        passages_of: dict[tuple[int, float, float], list[CircleSpec]] | None = None,
        rejoins: list[Rejoin] | None = None,
        slack: float = 0.0,
    ) -> None:
        self.clr = clearance
        self.k = k
        self.start = start
        self.goals = goals
        self.goal_spread_m = max(math.hypot(gx - target[0], gy - target[1]) for gx, gy in goals)
        self.target = target
        self.first_witness_m = first_witness_m
        self.circles_of = circles_of  # the obstacles' candidate circles, memoised by the planner
        self.rings_of = rings_of  # and their inner rings
        self.passages_of = {} if passages_of is None else passages_of  # and their passage circles, by target
        self.graph = Graph()
        self.checker = MoveChecker(self.graph, clearance, k, goals, first_witness_m, memo or CertMemo())
        self.rejoins = rejoins or []
        self.checker.ends += [(r.cx, r.cy, r.radius_m, r.direction) for r in self.rejoins]
        self.weight = 1.0 + slack  # a repair's: f = g + w h (weighted A*, within w of the optimum)
        self.rejoined = False  # the route found re-joins the old one (a repair)
        # each re-join circle's centre, radius, direction, departure angle and tail length, once
        self._ends = np.array(
            [(q.cx, q.cy, q.radius_m, float(q.direction), q.phi_out, q.tail_m) for q in self.rejoins], dtype=float
        ).reshape(-1, 6)
        self.expansions = 0
        self.restarts = 0
        sx, sy, th = start
        nx, ny = -math.sin(th), math.cos(th)
        specs: list[CircleSpec] = []
        for rho in sorted({k.rc, k.rho}):
            specs += [(sx + rho * nx, sy + rho * ny, rho, 1), (sx - rho * nx, sy - rho * ny, rho, -1)]
        self.graph.add(specs, -1)
        self.graph.n_start = len(specs)
        if arrival:
            self.graph.add(arrival, -2)  # circles through the goals (candidates.arrival_circles)
        self._targets_for = -1
        self._fans: dict[int, tuple] = {}  # circle -> (graph size, its tangents): see _expand
        self._target_arrays: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] = (np.zeros(0),) * 4

    def seed(self, corridor_m: float, to: tuple[float, float] | None = None) -> None:
        """Put the obstacles near the straight line from the start to the target (or to `to`) into the graph."""
        sx, sy = self.start.x_m, self.start.y_m
        tx, ty = self.target if to is None else to
        box = (min(sx, tx), min(sy, ty), max(sx, tx), max(sy, ty))
        world = self.clr.world
        for i in self.clr.near(box, corridor_m):
            b = world.bounds_of(i)
            if not all(math.isfinite(v) for v in b):
                continue
            cx, cy = 0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])
            half = 0.5 * math.hypot(b[2] - b[0], b[3] - b[1])
            if point_segment_distance(cx, cy, sx, sy, tx, ty) - half <= corridor_m:
                self._join(i)

    def _join(self, i: int) -> bool:
        """Add obstacle i's circles to the graph; False if it was in already."""
        g = self.graph
        if i in g.members:
            return False
        g.members.add(i)
        o = self.clr.world.obstacles[i]
        specs = self.circles_of.get(i)
        if specs is None:
            specs = circles_for(o, self.k)
            self.circles_of[i] = specs
        key = (i, *self.target)
        passages = self.passages_of.get(key)
        if passages is None:
            passages = self.passages_of[key] = passage_circles(self.clr, i, o, self.k, self.target)
        specs = specs + passages
        if specs:
            g.add(specs, i)
            ring = self.rings_of.get(i)
            if ring is None:
                ring = inner_ring(o, self.k)
                self.rings_of[i] = ring
            if ring[1]:
                g.rings[i] = ring
        return True

    @property
    def validations(self) -> int:
        """How many pieces were certified (the search's costliest step)."""
        return self.checker.validations

    def run(self, max_expansions: int) -> Route | NoRoute:
        while True:
            result = self._astar(max_expansions)
            if result is not None:
                return result
            self.restarts += 1

    def _astar(self, max_expansions: int) -> Route | NoRoute | None:
        """One A* over the current graph; None when it grew (start again)."""
        g = self.graph
        states: list[_State] = []
        # (f of a move, minus its cost (ties go to the move farther along), its state, its rank among the
        # state's moves, 1 if f is refined by the Dubins length)
        heap: list[tuple[float, float, int, int, int]] = []
        sx, sy, _ = self.start
        for c in range(g.n_start):
            states.append(_State(c, -1, -1, math.atan2(sy - g.cy[c], sx - g.cx[c]), 0.0, ()))
            self._expand(states, len(states) - 1, heap)
        closed: set[tuple[int, int]] = set()
        on_circle: dict[int, list[int]] = {}  # the states expanded on each circle
        while heap:
            f, _, si, rank, refined = heapq.heappop(heap)
            st = states[si]
            moves = st.moves
            if not refined and rank + 1 < len(moves[0]):
                heapq.heappush(heap, (moves[0][rank + 1], -moves[2][rank + 1], si, rank + 1, 0))
            j = int(moves[1][rank])
            if (j, st.circle) in closed:
                continue
            if not refined and j >= 0:
                # The move's f was keyed on the straight distance; the Dubins length from its arrival pose
                # (to the nearest goal) is a larger consistent bound: when it puts the move behind the heap's
                # best, queue it there.
                heading = moves[8][rank] + g.s[j] * 0.5 * math.pi
                f_d = self._refined(
                    moves[2][rank], moves[6][rank], moves[7][rank], heading, heap[0][0] if heap else None
                )
                if f_d is not None:
                    heapq.heappush(heap, (f_d, -moves[2][rank], si, rank, 1))
                    continue
            if j >= 0 and self._dominated(states, on_circle.get(j, ()), j, moves[8][rank], moves[2][rank]):
                continue
            line = Line(moves[4][rank], moves[5][rank], moves[6][rank], moves[7][rank])
            ok, blockers = self.checker.validate(
                st.came_from, st.circle, st.phi_in, st.parent < 0, j, moves[3][rank], line
            )
            end: tuple[Piece, ...] = ()
            if ok and j < -len(self.goals):  # a repair's end: the old route from there, its arc certified too
                ok, end, blockers = self._rejoin(-1 - j - len(self.goals), moves[8][rank])
            if not ok:
                grew = False
                for b in blockers:
                    grew = self._join(b) or grew
                if grew:
                    return None
                continue
            closed.add((j, st.circle))
            arc = Arc(g.cx[st.circle], g.cy[st.circle], g.r[st.circle], g.s[st.circle], st.phi_in, moves[3][rank])
            if j < 0:
                self.rejoined = bool(end)
                return self._route(states, si, (arc, line, *end))
            states.append(_State(j, st.circle, si, moves[8][rank], moves[2][rank], (arc, line)))
            on_circle.setdefault(j, []).append(len(states) - 1)
            self.expansions += 1
            if self.expansions > max_expansions:
                return NoRoute(f"the search expanded {max_expansions} states without reaching the target")
            self._expand(states, len(states) - 1, heap)
        return NoRoute(
            f"no certified route through the circles of {len(g.members)} obstacles (every way brings a maneuver "
            f"centre within r_c + eps + m = {self.k.witness_m:.1f} m of an obstacle)"
        )

    def _rejoin(self, e: int, phi_in: float) -> tuple[bool, tuple[Piece, ...], list[int]]:
        """The old route from arrival angle phi_in on re-join circle e: the arc to its departure, then its tail.

        The part of the arc the old route flew is certified in the new world already (its tail was); an arc
        that starts before it is certified for the rest. Returns whether it holds, the pieces, the blockers.
        """
        rj = self.rejoins[e]
        sw = sweep_rad(phi_in, rj.phi_out, rj.direction, rj.radius_m)
        arc = Arc(rj.cx, rj.cy, rj.radius_m, rj.direction, phi_in, sw)
        extra = sw - rj.certified_rad
        if extra > 1e-9:
            v = self.checker.certify_piece(arc._replace(sweep_rad=extra))
            if not v.ok:
                return False, (), list(v.blockers)
        return True, (arc, *rj.tail), []

    def _refined(self, cost: float, qx: float, qy: float, heading: float, best_f: float | None) -> float | None:
        """cost + the Dubins length from the arrival pose to the nearest goal, when that puts the move behind
        `best_f` (the heap's best), else None (the move goes on now).

        The goals are tried nearest first (by straight distance, a lower bound of the Dubins length):
        the search stops as soon as the move is known to go on, or no goal left can come nearer.
        """
        if best_f is None:
            return None
        rc = self.k.rc
        if len(self.goals) == 1:
            gx, gy = self.goals[0]
            f_d = cost + self.weight * dubins_length(qx, qy, heading, gx, gy, rc)
            return f_d if f_d > best_f else None
        order = sorted((math.hypot(gx - qx, gy - qy), gx, gy) for gx, gy in self.goals)
        least = math.inf
        for straight, gx, gy in order:
            if straight >= least:
                break
            least = min(least, dubins_length(qx, qy, heading, gx, gy, rc))
            if cost + self.weight * least <= best_f:
                return None
        return cost + self.weight * least

    def _dominated(self, states: list[_State], here: list[int] | tuple[()], j: int, phi: float, g_new: float) -> bool:
        """Does a state expanded on circle j reach angle phi along j's certified prefix at no more cost?

        Then arriving at phi with cost g_new adds nothing: every continuation from it is one from that
        state too (the arc there is certified), no longer. Only a prefix already certified counts.
        """
        g = self.graph
        r, s = g.r[j], g.s[j]
        for a in here:
            st = states[a]
            arcs, key = self.checker.arc_store(st.came_from, j)
            prefix = arcs.get(key)
            if prefix is None:
                continue
            sw = sweep_rad(st.phi_in, phi, s, r)
            if sw <= prefix.ok_rad and st.g + r * sw <= g_new + 1e-9:
                return True
        return False

    def _expand(self, states: list[_State], si: int, heap: list) -> None:
        """Every move out of state si (tangents to every non-start circle and to every goal), sorted by f."""
        st = states[si]
        g = self.graph
        i = st.circle
        ra, sa = g.r[i], g.s[i]
        n_targets = len(self._targets()[0])
        fan = self._fans.get(i)
        if fan is None or fan[0] != n_targets:  # the tangents out of circle i, once per graph size
            fan = (n_targets, *self._fan(i))
            self._fans[i] = fan
        _, idx, px, py, qx, qy, ln, phi_out, phi_j, hq, rejoin = fan
        if not len(idx):
            return
        sw = sweeps_rad(st.phi_in, phi_out, sa, ra)
        cost = st.g + ra * sw + ln
        f = cost + self.weight * hq  # (w = 1 but in a repair: exactly cost + hq)
        if rejoin is not None:  # a repair's ends: their exact length
            f = np.where(rejoin, cost + hq, f)
        n_c = n_targets - len(self.goals) - len(self.rejoins)
        j = np.where(idx >= n_c, -1 - (idx - n_c), idx + g.n_start)
        order = np.argsort(f, kind="stable")
        st.moves = tuple(np.stack((f, j, cost, sw, px, py, qx, qy, phi_j))[:, order].tolist())
        heapq.heappush(heap, (st.moves[0][0], -st.moves[2][0], si, 0, 0))

    def _fan(self, i: int) -> tuple[np.ndarray | None, ...]:
        """The tangents out of circle i to every target circle and goal, with their angles and heuristic."""
        g = self.graph
        a = (g.cx[i], g.cy[i])
        bx, by, br, bs = self._targets()
        ok, px, py, qx, qy, ln = tangents(a, g.r[i], g.s[i], bx, by, br, bs)
        if i >= g.n_start:
            ok[i - g.n_start] = False
        idx = np.flatnonzero(ok)
        px, py, qx, qy, ln = px[idx], py[idx], qx[idx], qy[idx], ln[idx]
        n_rj = len(self.rejoins)
        first_goal = len(bx) - len(self.goals) - n_rj
        is_goal = (idx >= first_goal) & (idx < len(bx) - n_rj)
        phi_j = np.where(is_goal, 0.0, np.arctan2(qy - by[idx], qx - bx[idx]))
        # the straight distance to the goals' disc (every goal within goal_spread_m of the target): a lower
        # bound of the distance to each goal, 1-Lipschitz, so admissible and consistent
        tx, ty = self.target
        hq = np.maximum(np.hypot(qx - tx, qy - ty) - self.goal_spread_m, 0.0)
        hq[is_goal] = 0.0
        rejoin = None
        if n_rj:
            # a re-join circle's end: the arc on to the old departure, then the old tail (exact)
            rejoin = idx >= len(bx) - n_rj
            r, d, phi_out, tail_m = self._ends[idx[rejoin] - (len(bx) - n_rj), 2:].T
            hq[rejoin] = r * sweeps_rad(phi_j[rejoin], phi_out, d, r) + tail_m
        return idx, px, py, qx, qy, ln, np.arctan2(py - a[1], px - a[0]), phi_j, hq, rejoin

    def _targets(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every circle a move may end on (the non-start ones), then the goals as circles of radius 0."""
        g = self.graph
        key = len(g.cx)
        if self._targets_for != key:
            cx, cy, r, s = (v[g.n_start :] for v in g.arrays)
            goals = np.array(self.goals, dtype=float).reshape(-1, 2)
            ends = self._ends
            self._target_arrays = (
                np.concatenate([cx, goals[:, 0], ends[:, 0]]),
                np.concatenate([cy, goals[:, 1], ends[:, 1]]),
                np.concatenate([r, np.zeros(len(goals)), ends[:, 2]]),
                np.concatenate([s, np.ones(len(goals)), ends[:, 3]]),
            )
            self._targets_for = key
        return self._target_arrays

    def _route(self, states: list[_State], si: int, last: tuple[Piece, ...]) -> Route:
        moves = [last]
        while si >= 0:
            st = states[si]
            if st.pieces:
                moves.append(st.pieces)
            si = st.parent
        pieces: list[Piece] = [p for move in reversed(moves) for p in move]
        return Route.of(tuple(pieces), self.target, self.k.witness_m, self.first_witness_m)
