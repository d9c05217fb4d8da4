"""What searches learnt about moves, kept across the plans of one planner and carried to a changed world (P5).

A move's certificate (`witness.certify`) depends only on the move's geometry and the obstacles near
it. Between two plans of the same world (a retry, a replan after the vehicle was pushed off its
route) every certificate still holds; after a local change (an obstacle appears, a mapped part
shrinks) only those near the change can differ. So the tangents between two candidate circles and
the certified prefixes of arcs are memoised by the circles' geometry (centre, radius, direction),
not by their index in one search's graph. Moves that touch a start circle (new at every plan) stay
in the search's own dictionaries.

Carried to a changed world (`carried`), an entry survives unless the change can alter it: a
certified piece is dropped when an added obstacle comes within reach of it (its box grown by r_c
plus the outer growth R + m + tol); a failed one when one of the obstacles that blocked it went
away (its blockers are renamed to the new world's indices, as obstacles are matched by identity).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from avoidd.planner.candidates import CircleSpec

Box = tuple[float, float, float, float]
LineKey = tuple[CircleSpec, CircleSpec]


@dataclass
class LineFact:
    """A tangent between two candidate circles: certified or not, what blocked it, its box."""

    ok: bool
    blockers: tuple[int, ...]
    box: Box


@dataclass
class ArcFact:
    """An arc on a circle entered from another: certified up to `ok_rad`, failing from `fails_rad`."""

    ok_rad: float
    fails_rad: float
    blockers: tuple[int, ...]
    box: Box


@dataclass
class CertMemo:
    lines: dict[LineKey, LineFact] = field(default_factory=dict)
    arcs: dict[LineKey, ArcFact] = field(default_factory=dict)

    def carried(self, reach_m: float, added: Sequence[Box], removed: set[int], renamed: dict[int, int]) -> CertMemo:
        """What still holds in a changed world (see the module docstring).

        `added`: the bounds of the new world's obstacles the old one did not have; `removed`: the old
        indices of those it lost; `renamed`: old index -> new index of the obstacles both share.
        """
        grown = [(b[0] - reach_m, b[1] - reach_m, b[2] + reach_m, b[3] + reach_m) for b in added]

        def near(box: Box) -> bool:
            return any(not (g[0] > box[2] or g[2] < box[0] or g[1] > box[3] or g[3] < box[1]) for g in grown)

        def kept(blockers: tuple[int, ...]) -> tuple[int, ...] | None:
            if any(b in removed for b in blockers):
                return None
            return tuple(renamed[b] for b in blockers if b in renamed)

        out = CertMemo()
        for key, f in self.lines.items():
            if f.ok:
                if not near(f.box):
                    out.lines[key] = f
            else:
                b = kept(f.blockers)
                if b is not None:
                    out.lines[key] = LineFact(False, b, f.box)
        for key, a in self.arcs.items():
            b = kept(a.blockers)
            if b is None:  # what failed may pass now: keep only what was certified, if nothing came near
                b, a = (), ArcFact(a.ok_rad, float("inf"), (), a.box)
            if near(a.box):
                a = ArcFact(0.0, a.fails_rad, b, a.box)  # what was certified may fail now
            out.arcs[key] = ArcFact(a.ok_rad, a.fails_rad, b, a.box)
        return out
