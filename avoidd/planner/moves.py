"""The search's graph of directed circles, and what it knows of the moves between them (P4, P5).

`Graph` holds one plan's circles (start circles first) and the obstacles they belong to.
`MoveChecker` certifies a move (an arc on a circle, then the tangent to the next) lazily, when
the search pops it, with what is known already: a tangent once per circle pair, an arc as the
extension of the prefix of its circle already certified from the same entry. Moves between
candidate circles are memoised by the circles' geometry in the planner's `CertMemo`, so a retry
or a replan in a changed world does not certify them again (certmemo.py); moves from a start
circle, new at every plan, stay in the graph's own dictionaries.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from avoidd.planner.candidates import CircleSpec, InnerRing, segment_crosses_ring
from avoidd.planner.certmemo import ArcFact, CertMemo, LineFact
from avoidd.planner.clearance import Clearance
from avoidd.planner.params import PlannerConstants
from avoidd.planner.route import Arc, Line, Piece
from avoidd.planner.witness import Verdict, certify, certify_at

ARC_EPS_RAD = 1e-9  # an arc this much longer than one certified needs no new certificate


@dataclass
class Graph:
    """The circles of one plan (start circles first), their obstacles, and what is known of moves."""

    cx: list[float] = field(default_factory=list)
    cy: list[float] = field(default_factory=list)
    r: list[float] = field(default_factory=list)
    s: list[int] = field(default_factory=list)
    owner: list[int] = field(default_factory=list)
    members: set[int] = field(default_factory=set)
    rings: dict[int, InnerRing] = field(default_factory=dict)
    n_start: int = 0
    # what is known of moves that touch a start circle (the others: the planner's CertMemo, by geometry)
    lines: dict[tuple, LineFact] = field(default_factory=dict)
    arcs: dict[tuple, ArcFact] = field(default_factory=dict)
    arrays: tuple[np.ndarray, ...] = ()

    def add(self, specs: list[CircleSpec], owner: int) -> None:
        for cx, cy, r, s in specs:
            self.cx.append(cx)
            self.cy.append(cy)
            self.r.append(r)
            self.s.append(s)
            self.owner.append(owner)
        self.arrays = (np.array(self.cx), np.array(self.cy), np.array(self.r), np.array(self.s, dtype=float))


class MoveChecker:
    """Certifies the moves of one search (see the module docstring)."""

    def __init__(
        self,
        graph: Graph,
        clearance: Clearance,
        k: PlannerConstants,
        goals: list[tuple[float, float]],
        first_witness_m: float,
        memo: CertMemo,
    ) -> None:
        self.graph = graph
        self.clr = clearance
        self.k = k
        self.goals = goals
        self.first_witness_m = first_witness_m
        self.memo = memo
        self.validations = 0
        # the keys of the ends a move may reach other than a circle of the graph (index -1 - e): the goals, by their
        # point, then the circles a repair re-joins the old route on (repair.Rejoin), by their geometry
        self.ends: list[tuple] = [("goal", *g) for g in goals]

    def crosses_member(self, line: Line) -> int:
        """An obstacle of the graph whose inner ring the tangent crosses (the vehicle would meet it), or -1.

        A cheap early no before `certify`, which would reject the move too (its vehicle path test).
        """
        g = self.graph
        ax, ay, bx, by = line
        lo_x, hi_x = (ax, bx) if ax < bx else (bx, ax)
        lo_y, hi_y = (ay, by) if ay < by else (by, ay)
        for o, (box, ring) in g.rings.items():
            if box[0] > hi_x or box[2] < lo_x or box[1] > hi_y or box[3] < lo_y:
                continue
            if segment_crosses_ring(line, ring):
                return o
        return -1

    def _key(self, i: int) -> tuple:
        """A circle by its geometry (a start circle, new at every plan, by its index; a goal by its point)."""
        g = self.graph
        if i < 0:
            return self.ends[-1 - i]
        if i < g.n_start:
            return ("start", i)
        return (g.cx[i], g.cy[i], g.r[i], g.s[i])

    def _line_store(self, i: int, j: int) -> tuple[dict, tuple]:
        shared = i >= self.graph.n_start
        return (self.memo.lines if shared else self.graph.lines), (self._key(i), self._key(j))

    def arc_store(self, h: int, i: int) -> tuple[dict, tuple]:
        shared = h >= self.graph.n_start
        return (self.memo.arcs if shared else self.graph.arcs), (self._key(h), self._key(i))

    def validate(
        self, h: int, i: int, phi_in: float, first: bool, j: int, sweep: float, line: Line
    ) -> tuple[bool, list[int]]:
        """Certify a move from circle i (entered from h at phi_in): the arc `sweep` on i, then `line` to j.

        The arc as an extension of the prefix of i already certified from that entry; the tangent
        once per circle pair. `first`: a move of the start state, certified at the start's own
        threshold (P4). Returns whether it holds, and the obstacles that blocked it.
        """
        g = self.graph
        need = self.first_witness_m if first else self.k.witness_m
        lines, key_line = self._line_store(i, j)
        known = lines.get(key_line)
        if known is not None and not known.ok:
            return False, list(known.blockers)
        box = (min(line.ax, line.bx), min(line.ay, line.by), max(line.ax, line.bx), max(line.ay, line.by))
        if known is None and line.length_m > 0.0:
            o = self.crosses_member(line)
            if o >= 0:
                lines[key_line] = LineFact(False, (o,), box)
                return False, [o]
        if sweep > 0.0:
            arcs, key_arc = self.arc_store(h, i)
            prefix = arcs.get(key_arc)
            if prefix is None:
                cx, cy, r = g.cx[i], g.cy[i], g.r[i]
                prefix = arcs[key_arc] = ArcFact(0.0, math.inf, (), (cx - r, cy - r, cx + r, cy + r))
            if sweep >= prefix.fails_rad:
                return False, list(prefix.blockers)
            if sweep > prefix.ok_rad + ARC_EPS_RAD:
                rest = Arc(g.cx[i], g.cy[i], g.r[i], g.s[i], phi_in + g.s[i] * prefix.ok_rad, sweep - prefix.ok_rad)
                self.validations += 1
                v = self._certify(rest, need)
                if not v.ok:
                    prefix.fails_rad, prefix.blockers = sweep, tuple(v.blockers)
                    return False, list(v.blockers)
                prefix.ok_rad = sweep
        if known is None:
            ok, blockers = True, tuple[int, ...]()
            if line.length_m > 0.0:
                self.validations += 1
                v = self._certify(line, need)
                ok, blockers = v.ok, tuple(v.blockers)
            lines[key_line] = LineFact(ok, blockers, box)
            return ok, list(blockers)
        return True, []

    def certify_piece(self, piece: Piece) -> Verdict:
        """One piece at the witness clearance R + m, counted among the validations."""
        self.validations += 1
        return self._certify(piece, self.k.witness_m)

    def _certify(self, piece: Piece, need_m: float) -> Verdict:
        """The fast certificate at R + m, the general one at any other threshold (the first move's)."""
        k = self.k
        if need_m == k.witness_m:
            return certify(piece, self.clr, k.rc, k.tol)
        return certify_at(piece, self.clr, k.rc, k.tol, need_m, k.params.split_depth)
