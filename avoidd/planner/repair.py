"""Where a repair may re-join the old route after a local change (docs/planner.md, P5 "Repair").

A repair is a search from the vehicle's state whose ends are, besides the goals, places on the
old route beyond the last part the new world fails, each with the old route from there, which
still holds: every circle the old route turns on there (the old arc on it is certified up to
its departure), and circles of radius rho_p tangent to its lines, every `spacing_m` back from
their ends, turning either way (the circle turns onto the line at the tangent point; its whole
arc is certified when the search reaches it). The old route is certified from its end back, a
line in pieces of `spacing_m` once it fails whole, so that the part of a line beyond a new
obstacle on it counts.

>>> from avoidd.planner.route import Line, Route
>>> r = Route.of((Line(0.0, 0.0, 100.0, 0.0),), (100.0, 0.0))
>>> ends = rejoins_of(r, 0, lambda p: p.ax >= 40.0, 10.0, 25.0)
>>> sorted({round(e.tail[0].ax) for e in ends}), {e.direction for e in ends}
([50, 75], {1, -1})
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

from avoidd.planner.route import Arc, Line, Piece, Route

MAX_PER_LINE = 4  # tangent circles on one line at most (the spacing grows on a longer line)


class Rejoin(NamedTuple):
    """A circle on which a repair re-joins the old route, and that route from where it leaves the circle.

    The circle's arc ends at `phi_out`, certified for `certified_rad` back from there (an old arc's
    part; 0 for a circle tangent to a line); `tail`, the pieces after it (`tail_m` long), holds.
    """

    cx: float
    cy: float
    radius_m: float
    direction: int
    phi_out: float
    certified_rad: float
    tail: tuple[Piece, ...]
    tail_m: float


def rejoins_of(
    route: Route, from_index: int, holds: Callable[[Piece], bool], rho_m: float, spacing_m: float
) -> list[Rejoin] | None:
    """The re-join circles of `route` from piece `from_index` on, in the world `holds` certifies pieces in;
    None where all of it holds (nothing to repair)."""
    pieces = route.pieces
    out: list[Rejoin] = []
    tail_m = 0.0
    for i in range(len(pieces) - 1, from_index - 1, -1):
        p = pieces[i]
        after = pieces[i + 1 :]
        if isinstance(p, Arc):
            if not holds(p):
                return out
            phi_out = p.phi0 + p.direction * p.sweep_rad
            out.append(Rejoin(p.cx, p.cy, p.radius_m, p.direction, phi_out, p.sweep_rad, after, tail_m))
            tail_m += p.length_m
            continue
        whole = holds(p)
        ln = p.length_m
        step = max(spacing_m, ln / MAX_PER_LINE)
        ux, uy = (p.bx - p.ax) / ln, (p.by - p.ay) / ln
        d = step
        while d < ln:  # tangent points d back from the line's end, as far back as the line holds
            qx, qy = p.bx - d * ux, p.by - d * uy
            if not whole and not holds(Line(qx, qy, p.bx - (d - step) * ux, p.by - (d - step) * uy)):
                return out
            out += _tangent_circles(qx, qy, math.atan2(uy, ux), rho_m, (Line(qx, qy, p.bx, p.by), *after), d + tail_m)
            d += step
        if not whole:
            return out
        tail_m += ln
    return None


def _tangent_circles(
    qx: float, qy: float, heading_rad: float, rho_m: float, tail: tuple[Piece, ...], tail_m: float
) -> list[Rejoin]:
    """The two circles of radius rho tangent to a line of heading psi at Q, flown onto it: counter-clockwise on its
    left (Q at polar angle psi - pi / 2), clockwise on its right (psi + pi / 2)."""
    nx, ny = -math.sin(heading_rad), math.cos(heading_rad)
    half = 0.5 * math.pi
    return [
        Rejoin(qx + rho_m * nx, qy + rho_m * ny, rho_m, 1, heading_rad - half, 0.0, tail, tail_m),
        Rejoin(qx - rho_m * nx, qy - rho_m * ny, rho_m, -1, heading_rad + half, 0.0, tail, tail_m),
    ]
