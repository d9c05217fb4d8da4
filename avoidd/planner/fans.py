"""The moves out of each circle of a search's graph, what is known to fail among them, and the lookahead (P5).

A circle's *fan* is every tangent out of it to the graph's target circles and goals (numpy, once per
graph size), with its arrival angle and the straight-distance heuristic at its arrival point. A
tangent known to fail (a failed `LineFact` of the memo or of this search: no obstacle added makes it
pass, certmemo.py) is left out of the fans, so it is never popped again. `lookahead` is one step of
A*'s heuristic ahead: the least arc + tangent + heuristic over the fan of a move's arrival state,
which bounds every continuation from that state (P5).
"""

from __future__ import annotations

import math

import numpy as np

from avoidd.planner.moves import Graph, MoveChecker
from avoidd.planner.tangents import SWEEP_SNAP_M, TWO_PI, tangents


class Fans:
    """The fans of one search's graph (see the module docstring)."""

    def __init__(
        self, graph: Graph, checker: MoveChecker, goals: list[tuple[float, float]], target: tuple[float, float]
    ) -> None:
        self.graph = graph
        self.checker = checker
        self.goals = goals
        self.target = target
        self.goal_spread_m = max(math.hypot(gx - target[0], gy - target[1]) for gx, gy in goals)
        self._targets_for = -1
        self._arrays: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] = (np.zeros(0),) * 4
        self.index: dict[tuple, list[int]] = {}  # the targets by key (moves.MoveChecker.key)
        self._cache: dict[int, tuple] = {}  # circle -> (graph size, its fan)
        self._stale: dict[int, list[int]] = {}  # circle -> targets learnt to fail since its fan was built
        # the tangents known to fail, by their first circle's key
        self.refused: dict[tuple, set[tuple]] = {}
        for ka, kb in checker.memo.failed:
            self.refused.setdefault(ka, set()).add(kb)

    def of(self, i: int) -> tuple:
        """The moves out of circle i (`_fan`), once per graph size, less those learnt to fail since."""
        n_targets = len(self.targets()[0])
        fan = self._cache.get(i)
        if fan is None or fan[0] != n_targets:
            self._stale.pop(i, None)
            fan = (n_targets, *self._fan(i))
            self._cache[i] = fan
        elif i in self._stale:  # moves learnt to fail since it was built: drop them (the others stay as they are)
            keep = ~np.isin(fan[1], self._stale.pop(i))
            fan = self._cache[i] = (fan[0], *(a[keep] for a in fan[1:]))
        return fan

    def lookahead(self, i: int, j: int, phi_in: float) -> float:
        """The least f - g over the moves out of the state arriving on circle j from i at phi_in (P5: one step of
        A*'s own heuristic ahead, over the fan, which holds every move out of it but those known to fail)."""
        _, idx, _, _, _, _, ln, phi_out, _, hq = self.of(j)
        if not len(idx):
            return math.inf
        r = self.graph.r[j]
        sw = (self.graph.s[j] * (phi_out - phi_in)) % TWO_PI  # sweeps_rad, in place
        sw[(r * sw < SWEEP_SNAP_M) | (r * (TWO_PI - sw) < SWEEP_SNAP_M)] = 0.0
        h = r * sw + ln + hq
        fails = self.arc_fails(i, j)
        if fails < math.inf:
            h = h[sw < fails]
        return float(np.min(h)) if len(h) else math.inf

    def arc_fails(self, h: int, i: int) -> float:
        """The sweep from which the arc on i entered from h is known to fail (inf when none is known)."""
        arcs, key = self.checker.arc_store(h, i)
        fact = arcs.get(key)
        return math.inf if fact is None else fact.fails_rad

    def learn(self, i: int, j: int) -> None:
        """After a move from circle i to j failed: if its tangent is what failed, leave it out of i's fan."""
        lines, key = self.checker.line_store(i, j)
        fact = lines.get(key)
        if fact is not None and not fact.ok:
            refused = self.refused.setdefault(key[0], set())
            if key[1] not in refused:
                refused.add(key[1])
                if i in self._cache:
                    self._stale.setdefault(i, []).extend(self.index.get(key[1], ()))

    def _fan(self, i: int) -> tuple[np.ndarray, ...]:
        """The tangents out of circle i to every target circle and goal, with their angles and heuristic."""
        g = self.graph
        a = (g.cx[i], g.cy[i])
        bx, by, br, bs = self.targets()
        ok, px, py, qx, qy, ln = tangents(a, g.r[i], g.s[i], bx, by, br, bs)
        if i >= g.n_start:
            ok[i - g.n_start] = False
        refused = self.refused.get(self.checker.key(i))
        if refused:  # known to fail (certmemo.py): no obstacle added makes them pass
            index = self.index
            for key in refused:
                for t in index.get(key, ()):
                    ok[t] = False
        idx = np.flatnonzero(ok)
        px, py, qx, qy, ln = px[idx], py[idx], qx[idx], qy[idx], ln[idx]
        is_goal = idx >= len(bx) - len(self.goals)
        phi_j = np.where(is_goal, 0.0, np.arctan2(qy - by[idx], qx - bx[idx]))
        # the straight distance to the goals' disc (every goal within goal_spread_m of the target): a lower
        # bound of the distance to each goal, 1-Lipschitz, so admissible and consistent
        tx, ty = self.target
        hq = np.maximum(np.hypot(qx - tx, qy - ty) - self.goal_spread_m, 0.0)
        hq[is_goal] = 0.0
        return idx, px, py, qx, qy, ln, np.arctan2(py - a[1], px - a[0]), phi_j, hq

    def targets(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every circle a move may end on (the non-start ones), then the goals as circles of radius 0."""
        g = self.graph
        key = len(g.cx)
        if self._targets_for != key:
            cx, cy, r, s = (v[g.n_start :] for v in g.arrays)
            goals = np.array(self.goals, dtype=float).reshape(-1, 2)
            self._arrays = (
                np.concatenate([cx, goals[:, 0]]),
                np.concatenate([cy, goals[:, 1]]),
                np.concatenate([r, np.zeros(len(goals))]),
                np.concatenate([s, np.ones(len(goals))]),
            )
            keys = self.checker.key
            self.index = {}
            for t, c in enumerate([*range(g.n_start, key), *range(-1, -1 - len(goals), -1)]):
                self.index.setdefault(keys(c), []).append(t)
            self._targets_for = key
        return self._arrays
