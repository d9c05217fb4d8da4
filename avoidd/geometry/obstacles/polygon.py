"""Polygon obstacles, convex (definition 28) or not (section 5.1.3, remark 1), and condition 2.

`RingMeasures` holds the distances of any set bounded by one simple ring
(shared with the mapped world's known approximations); `Polygon` adds the
convex partition and condition 2 on each of its pieces.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from shapely.geometry import LineString
from shapely.geometry import Polygon as ShapelyPolygon
from shapely.geometry.base import BaseGeometry

from avoidd.errors import GeometryError
from avoidd.geometry.measurement import EdgeSet, FloatArray, rings_contain, signed_area
from avoidd.geometry.obstacles.protocol import INF, WALL_EXTENT_M, finite_point
from avoidd.geometry.partition import convex_partition, cross, drop_straight_corners, is_convex


def _clean_ring(points: Sequence[Sequence[float]], what: str) -> list[tuple[float, float]]:
    """Finite vertices, consecutive repeats and straight corners dropped, counter-clockwise."""
    pts = [finite_point(p, f"{what} vertex") for p in points]
    if len(pts) > 1 and pts[0] == pts[-1]:
        pts = pts[:-1]
    dedup: list[tuple[float, float]] = []
    for p in pts:
        if not dedup or p != dedup[-1]:
            dedup.append(p)
    if len(dedup) > 1 and dedup[0] == dedup[-1]:
        dedup.pop()
    if len(dedup) < 3:
        raise GeometryError(f"{what} needs at least 3 distinct vertices, got {len(dedup)}")
    xs = np.array([p[0] for p in dedup])
    ys = np.array([p[1] for p in dedup])
    scale = max(1.0, max(abs(c) for p in dedup for c in p))
    if all(abs(cross(dedup[0], dedup[1], p)) <= 1e-12 * scale * scale for p in dedup[2:]):
        raise GeometryError(f"{what} has zero area (all its vertices lie on one line)")
    ring = LineString(dedup + [dedup[0]])
    if not ring.is_simple:
        raise GeometryError(f"{what} is self-intersecting")
    if signed_area(xs, ys) < 0.0:
        dedup.reverse()
    out = drop_straight_corners(dedup, 1e-12 * scale * scale)
    if abs(signed_area(np.array([p[0] for p in out]), np.array([p[1] for p in out]))) <= 1e-12 * scale * scale:
        raise GeometryError(f"{what} has zero area")
    return out


class RingMeasures:
    """Distances of a set bounded by one simple ring: 0 inside, else the nearest edge.

    Shared by Polygon and the mapped world's known approximations; a subclass
    provides `contains` (its own inside test), `_edges`, `_xs`, `_ys` and `_bounds`.
    """

    _edges: EdgeSet
    _xs: FloatArray
    _ys: FloatArray
    _bounds: tuple[float, float, float, float]

    def contains(self, x: float, y: float) -> bool:  # pragma: no cover - every subclass has its own
        raise NotImplementedError

    def distance(self, x: float, y: float, limit: float = INF) -> float:
        """d_Q(P); any value >= `limit` when d_Q(P) >= `limit`."""
        b = self._bounds
        if b[0] <= x <= b[2] and b[1] <= y <= b[3] and self.contains(x, y):
            return 0.0
        return self._edges.distance(x, y, limit)

    def distances(self, xs: FloatArray, ys: FloatArray) -> FloatArray:
        """d_Q at many points (vectorised): 0 inside, else the nearest edge."""
        d = self._edges.distances(xs, ys)
        d[rings_contain(self._xs, self._ys, xs, ys)] = 0.0
        return d

    def nearest(self, x: float, y: float) -> tuple[float, float, float]:
        """The closest point of the set to P, and its distance."""
        if self.contains(x, y):
            return 0.0, x, y
        d, qx, qy, _ = self._edges.nearest(x, y)
        return d, qx, qy


@dataclass(frozen=True)
class Polygon(RingMeasures):
    """A polygon, convex (definition 28) or not (section 5.1.3), in either orientation.

    Condition 2 per convex piece: a point is inside a piece when it is behind
    every edge (max_i (X_T M_i)^T R_i < 0); a maneuver is viable when no edge
    comes within r_c + eps of its centre (the edge test points of eq. 5.14
    with the projection inside the edge) and no vertex does (the d_0, d_1 of
    condition 2). Non-convex polygons apply it to each piece of a convex
    partition (remark 1), which is the exact distance to their union.
    """

    points: tuple[tuple[float, float], ...]
    kind: str = field(default="polygon", init=False)
    pieces: tuple[tuple[tuple[float, float], ...], ...] = field(init=False, repr=False, compare=False)
    _bounds: tuple[float, float, float, float] = field(init=False, repr=False, compare=False)
    # True when `points` is already a clean counter-clockwise ring (avoidd.geometry.bulk checked it).
    _clean: bool = field(default=False, kw_only=True, repr=False, compare=False)

    def __post_init__(self) -> None:
        ring = self.points if self._clean else tuple(_clean_ring(self.points, "polygon"))
        object.__setattr__(self, "points", ring)
        xs = [p[0] for p in ring]
        ys = [p[1] for p in ring]
        b = (min(xs), min(ys), max(xs), max(ys))
        object.__setattr__(self, "_bounds", b)
        # Eager: a polygon that cannot be partitioned is refused when it is loaded, not in flight.
        scale = max(1.0, -b[0], -b[1], b[2], b[3])
        convex = is_convex(ring, scale=scale)
        pieces = (ring,) if convex else tuple(tuple(p) for p in convex_partition(ring, scale))
        object.__setattr__(self, "pieces", pieces)

    @classmethod
    def checked_convex(
        cls, ring: tuple[tuple[float, float], ...], bounds: tuple[float, float, float, float]
    ) -> Polygon:
        """The Polygon of a ring already checked clean, counter-clockwise and convex, with its box given.

        `avoidd.geometry.bulk` checks a world file's rings together and knows all that `__post_init__`
        would compute; the dataclass' own initialiser, which recomputes it, is skipped (a file of 200,000
        building footprints: 7 us a polygon through it, under 1 us so). The fields are those it would set.
        """
        p = object.__new__(cls)
        d = p.__dict__
        d["points"] = ring
        d["kind"] = "polygon"
        d["pieces"] = (ring,)
        d["_bounds"] = bounds
        d["_clean"] = True
        return p

    # Built on first use: of a world file's 200,000 zones only those near the flight are ever measured.
    @cached_property
    def _xs(self) -> FloatArray:  # type: ignore[override]
        return np.array([p[0] for p in self.points])

    @cached_property
    def _ys(self) -> FloatArray:  # type: ignore[override]
        return np.array([p[1] for p in self.points])

    @cached_property
    def _edges(self) -> EdgeSet:  # type: ignore[override]
        return EdgeSet(self._xs, self._ys, closed=True)

    @cached_property
    def _piece_planes(
        self,
    ) -> tuple[tuple[tuple[float, float, float, float], tuple[tuple[float, float, float, float], ...]], ...]:
        """Per piece: its box and its outward half planes (x0, y0, nx, ny), for condition 2."""
        planes = []
        for piece in self.pieces:
            hp = []
            for i, (x0, y0) in enumerate(piece):
                x1, y1 = piece[(i + 1) % len(piece)]
                ln = math.hypot(x1 - x0, y1 - y0)
                hp.append((x0, y0, (y1 - y0) / ln, -(x1 - x0) / ln))  # outward normal of a CCW ring
            pxs = [p[0] for p in piece]
            pys = [p[1] for p in piece]
            planes.append(((min(pxs), min(pys), max(pxs), max(pys)), tuple(hp)))
        return tuple(planes)

    @property
    def convex(self) -> bool:
        return len(self.pieces) == 1

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self._bounds

    def contains(self, x: float, y: float) -> bool:
        """Remark 1: inside the polygon iff inside one convex piece (condition 2, case i or ii)."""
        for (x0, y0, x1, y1), planes in self._piece_planes:
            if x < x0 or x > x1 or y < y0 or y > y1:
                continue
            for ax, ay, nx, ny in planes:
                if (x - ax) * nx + (y - ay) * ny > 0.0:
                    break
            else:
                return True
        return False

    def condition_2(self, cx: float, cy: float, radius_m: float) -> bool:
        """Condition 2 with remark 1, literally: edge test points and vertex distances, per piece.

        For each piece and each edge with inward normal R_i, the test point is
        X_T = X^C + (r_c + eps) R_i; the edge fails the maneuver when the centre
        is outside the edge's line, X_T is across it and the foot of the
        perpendicular falls on the edge; a vertex fails it when it is within
        r_c + eps of the centre. True when the maneuver is viable.
        """
        for piece in self.pieces:
            n = len(piece)
            inside = True
            for i in range(n):
                (x0, y0), (x1, y1) = piece[i], piece[(i + 1) % n]
                if math.hypot(x0 - cx, y0 - cy) <= radius_m:
                    return False
                ln = math.hypot(x1 - x0, y1 - y0)
                rx, ry = -(y1 - y0) / ln, (x1 - x0) / ln  # inward normal R_i
                mx, my = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
                c_side = (mx - cx) * rx + (my - cy) * ry  # > 0: centre outside this edge
                if c_side <= 0.0:
                    continue
                inside = False
                tx, ty = cx + radius_m * rx, cy + radius_m * ry
                t_side = (mx - tx) * rx + (my - ty) * ry
                foot = ((cx - x0) * (x1 - x0) + (cy - y0) * (y1 - y0)) / (ln * ln)
                if t_side <= 0.0 and 0.0 <= foot <= 1.0:
                    return False
            if inside:
                return False
        return True

    def visible_edges(self, x: float, y: float) -> list[int]:
        """Indices of the edges that can be seen from P (figure 5.12).

        An edge is visible when P is on its outer side and some point of it
        (its ends, pulled in slightly, or its midpoint) can be joined to P by a
        segment that crosses no other edge.
        """
        n = len(self.points)
        out: list[int] = []
        ring = LineString(list(self.points) + [self.points[0]])
        for i in range(n):
            (x0, y0), (x1, y1) = self.points[i], self.points[(i + 1) % n]
            if cross((x0, y0), (x1, y1), (x, y)) >= 0.0:
                continue  # P is on the inner side (or on the line): back-facing
            for f in (0.02, 0.5, 0.98):
                qx, qy = x0 + f * (x1 - x0), y0 + f * (y1 - y0)
                ex, ey = x + 0.999 * (qx - x), y + 0.999 * (qy - y)
                if not LineString([(x, y), (ex, ey)]).intersects(ring):
                    out.append(i)
                    break
        return out

    def shape(self, extent_m: float = WALL_EXTENT_M) -> BaseGeometry:
        return ShapelyPolygon(self.points)
