"""The route: an immutable chain of arcs and tangent segments, and where a state lies along it (P3, P6).

A route starts at the state it was planned from and ends at its goal (the target, or a point of
the arrival disc); beyond the goal it continues along its last heading, so a follower that
overshoots keeps flying straight rather than turning back.

>>> r = Route.of((Line(0.0, 0.0, 10.0, 0.0),), target=(10.0, 0.0))
>>> r.length_m, r.locate(4.0, 1.0).cross_track_m
(10.0, 1.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from avoidd.vehicle import TWO_PI, VehicleState

_HALF_PI = 0.5 * math.pi
LOCATE_WINDOW = 6  # pieces searched ahead of the hint before the search widens
END_STUB_M = 1e-3  # the line a route that ends on an arc gets, to give its end a heading


class Line(NamedTuple):
    """A straight piece from A to B."""

    ax: float
    ay: float
    bx: float
    by: float

    @property
    def length_m(self) -> float:
        return math.hypot(self.bx - self.ax, self.by - self.ay)


class Arc(NamedTuple):
    """A circular piece: centre, radius, direction (+1 counter-clockwise), start polar angle, angle swept (>= 0)."""

    cx: float
    cy: float
    radius_m: float
    direction: int
    phi0: float
    sweep_rad: float

    @property
    def length_m(self) -> float:
        return self.radius_m * self.sweep_rad

    def point(self, sigma_rad: float) -> tuple[float, float]:
        """The point reached after turning sigma (0 <= sigma <= sweep) from the start."""
        phi = self.phi0 + self.direction * sigma_rad
        return (self.cx + self.radius_m * math.cos(phi), self.cy + self.radius_m * math.sin(phi))


Piece = Line | Arc


class Where(NamedTuple):
    """A state's projection on a route: the piece, arc length, route point, heading, curvature, errors."""

    piece: int
    s_m: float
    x_m: float
    y_m: float
    heading_rad: float
    curvature_1_m: float
    cross_track_m: float  # left of the route positive
    distance_m: float


def _on_line(p: Line, s0: float, x: float, y: float, last: bool, i: int) -> Where:
    ln = p.length_m
    ux, uy = (p.bx - p.ax) / ln, (p.by - p.ay) / ln
    t = (x - p.ax) * ux + (y - p.ay) * uy
    t = 0.0 if t < 0.0 else (t if last or t < ln else ln)
    qx, qy = p.ax + t * ux, p.ay + t * uy
    e = ux * (y - qy) - uy * (x - qx)
    return Where(i, s0 + t, qx, qy, math.atan2(uy, ux), 0.0, e, math.hypot(x - qx, y - qy))


def _on_arc(p: Arc, s0: float, x: float, y: float, i: int) -> Where:
    vx, vy = x - p.cx, y - p.cy
    r = math.hypot(vx, vy)
    psi = math.atan2(vy, vx) if r > 0.0 else p.phi0
    rel = (p.direction * (psi - p.phi0)) % TWO_PI
    if rel > p.sweep_rad:  # beyond an end: the nearer end in angle
        rel = p.sweep_rad if rel - p.sweep_rad < TWO_PI - rel else 0.0
    phi = p.phi0 + p.direction * rel
    qx, qy = p.cx + p.radius_m * math.cos(phi), p.cy + p.radius_m * math.sin(phi)
    heading = phi + p.direction * _HALF_PI
    e = math.cos(heading) * (y - qy) - math.sin(heading) * (x - qx)
    kappa = p.direction / p.radius_m
    return Where(i, s0 + p.radius_m * rel, qx, qy, heading, kappa, e, math.hypot(x - qx, y - qy))


@dataclass(frozen=True)
class Route:
    """Pieces in flying order, where each starts (arc length), the target it serves, and what was certified.

    certified_m: every point has a maneuver centre at least this far from every obstacle (r_c + eps
    + m), but for the first move, certified at first_move_m (at most that: what the start had, P7).
    margin_m: the m it was certified with (the planner's, or the smaller one its goal allowed, P3).
    repaired: a repair after a local change (P5 "Repair"): it re-joins the route it replaces beyond the
    change, within (1 + repair_slack) of the shortest chain through the search's circles; not the shortest.
    """

    pieces: tuple[Piece, ...]
    target: tuple[float, float]
    starts_m: tuple[float, ...] = field(default=())
    length_m: float = 0.0
    certified_m: float = 0.0
    first_move_m: float = 0.0
    margin_m: float = 0.0
    repaired: bool = False

    @staticmethod
    def of(
        pieces: tuple[Piece, ...], target: tuple[float, float], certified_m: float = 0.0, first_move_m: float = 0.0
    ) -> Route:
        """A route from its pieces (zero-length ones dropped)."""
        kept_list: list[Piece] = []
        for p in pieces:
            if p.length_m <= 0.0:
                continue
            last = kept_list[-1] if kept_list else None
            if isinstance(p, Arc) and isinstance(last, Arc) and last[:4] == p[:4]:
                kept_list[-1] = last._replace(sweep_rad=last.sweep_rad + p.sweep_rad)  # one circle, one arc
            else:
                kept_list.append(p)
        if kept_list and isinstance(kept_list[-1], Arc):
            # a route ends with a line, which the follower extends beyond the goal
            a = kept_list[-1]
            ex, ey = a.point(a.sweep_rad)
            h = a.phi0 + a.direction * (a.sweep_rad + _HALF_PI)
            kept_list.append(Line(ex, ey, ex + END_STUB_M * math.cos(h), ey + END_STUB_M * math.sin(h)))
        kept = tuple(kept_list) or pieces[-1:]
        starts, s = [], 0.0
        for p in kept:
            starts.append(s)
            s += p.length_m
        return Route(kept, target, tuple(starts), s, certified_m, min(first_move_m, certified_m))

    @property
    def goal(self) -> tuple[float, float]:
        """Where the route ends."""
        p = self.pieces[-1]
        return (p.bx, p.by) if isinstance(p, Line) else p.point(p.sweep_rad)

    def locate(self, x: float, y: float, hint: int = 0) -> Where:
        """The projection of (x, y) on the pieces from hint - 1 on, nearest first (earliest on a tie).

        The search looks LOCATE_WINDOW pieces ahead and goes on while the best is the last it looked at.
        """
        n = len(self.pieces)
        lo = max(0, min(hint, n - 1) - 1)
        hi = min(n, lo + LOCATE_WINDOW + 1)
        best: Where | None = None
        i = lo
        while i < hi:
            w = self._at(i, x, y)
            if best is None or w.distance_m < best.distance_m:
                best = w
                if i == hi - 1 and hi < n:
                    hi += 1
            i += 1
        assert best is not None
        return best

    def _at(self, i: int, x: float, y: float) -> Where:
        p = self.pieces[i]
        if isinstance(p, Line):
            return _on_line(p, self.starts_m[i], x, y, i == len(self.pieces) - 1, i)
        return _on_arc(p, self.starts_m[i], x, y, i)

    def point_at(self, s_m: float) -> tuple[float, float]:
        """The point at arc length s (beyond the end: along the last heading)."""
        i = self.piece_at(s_m)
        p, ds = self.pieces[i], s_m - self.starts_m[i]
        if isinstance(p, Line):
            ln = p.length_m
            return (p.ax + (p.bx - p.ax) * ds / ln, p.ay + (p.by - p.ay) * ds / ln)
        if ds > p.length_m:
            ex, ey = p.point(p.sweep_rad)
            h = p.phi0 + p.direction * (p.sweep_rad + _HALF_PI)
            return (ex + (ds - p.length_m) * math.cos(h), ey + (ds - p.length_m) * math.sin(h))
        return p.point(max(ds, 0.0) / p.radius_m)

    def piece_at(self, s_m: float) -> int:
        """The index of the piece that arc length s falls in."""
        i = 0
        starts = self.starts_m
        while i + 1 < len(starts) and starts[i + 1] <= s_m:
            i += 1
        return i

    def start_state(self) -> VehicleState:
        """The state the route starts from (position and heading)."""
        w = self._at(0, *self.point_at(0.0))
        return VehicleState(w.x_m, w.y_m, w.heading_rad)

    def sample(self, step_m: float) -> tuple[list[float], list[float]]:
        """Points along the route every `step_m` (and at every piece's ends), for drawing and checking."""
        xs, ys = [], []
        for p in self.pieces:
            n = max(1, math.ceil(p.length_m / step_m))
            for k in range(n):
                if isinstance(p, Line):
                    xs.append(p.ax + (p.bx - p.ax) * k / n)
                    ys.append(p.ay + (p.by - p.ay) * k / n)
                else:
                    px, py = p.point(p.sweep_rad * k / n)
                    xs.append(px)
                    ys.append(py)
        gx, gy = self.goal
        xs.append(gx)
        ys.append(gy)
        return xs, ys
