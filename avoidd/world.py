"""The known world: the obstacles, a spatial index over them, and theorem 3's separation.

The index is a uniform grid over the obstacles' bounding boxes, with walls
(unbounded half planes) kept aside and returned by every query. A query
costs the cells it touches, not the number of obstacles, so a world of
10,000 obstacles costs about what a world of 10 does.

Theorem 3 needs a minimum distance between obstacles and leaves it open.
The maneuver with centre X^C fails on Q when d_Q(X^C) < r_c + eps (eq. 5.5-5.6),
so the set of centres that fail on Q is Q grown by r_c + eps. Two such sets
are disjoint exactly when d(Q_i, Q_j) >= 2 (r_c + eps): then no maneuver is
failed by two obstacles at once, each obstacle can be analysed alone as the
theorem's proof assumes, and every gap between obstacles admits a whole
maneuver circle with the tolerance on both sides. `separation_violation`
finds the first pair closer than that.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import chain

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry
from shapely.strtree import STRtree

from avoidd.geometry.measurement import FloatArray
from avoidd.geometry.obstacles import Circle, Obstacle, Polygon, Spline, Wall

INF = math.inf
MAX_CELLS_PER_OBSTACLE = 4096  # beyond this an obstacle is kept out of the grid (see KnownWorld)


def bbox_distance(b: tuple[float, float, float, float], x: float, y: float) -> float:
    """Distance from P to an axis-aligned box (0 inside)."""
    dx = b[0] - x if x < b[0] else x - b[2] if x > b[2] else 0.0
    dy = b[1] - y if y < b[1] else y - b[3] if y > b[3] else 0.0
    return math.hypot(dx, dy)


def bounds_array(obstacles: Sequence[Obstacle]) -> FloatArray:
    """The obstacles' boxes (x0, y0, x1, y1) as an (n, 4) array (infinite for walls)."""
    return np.fromiter(chain.from_iterable(o.bounds for o in obstacles), np.float64, 4 * len(obstacles)).reshape(-1, 4)


@dataclass(frozen=True)
class KnownWorld:
    """Obstacles (each keeps its scenario index as its position here) and a grid over them."""

    obstacles: tuple[Obstacle, ...]
    cell_m: float = 2000.0
    _unbounded: tuple[int, ...] = field(init=False, repr=False, compare=False)
    _grid: dict[tuple[int, int], tuple[int, ...]] = field(init=False, repr=False, compare=False)
    _bounds: tuple[tuple[float, float, float, float], ...] = field(init=False, repr=False, compare=False)
    boxes: FloatArray = field(init=False, repr=False, compare=False)  # bounds_array(obstacles), shared with checks

    def __post_init__(self) -> None:
        bounds = tuple(o.bounds for o in self.obstacles)
        b = bounds_array(self.obstacles)
        b.flags.writeable = False
        unbounded, grid = _grid(b, self.cell_m)
        object.__setattr__(self, "_unbounded", unbounded)
        object.__setattr__(self, "_grid", grid)
        object.__setattr__(self, "_bounds", bounds)
        object.__setattr__(self, "boxes", b)

    def __len__(self) -> int:
        return len(self.obstacles)

    def bounds_of(self, i: int) -> tuple[float, float, float, float]:
        return self._bounds[i]

    def near(self, x: float, y: float, radius_m: float) -> tuple[int, ...]:
        """Indices of the obstacles whose bounding box comes within `radius_m` of P, walls included.

        Walls and obstacles too large for the grid are always returned (callers filter by box).
        """
        c = self.cell_m
        found: set[int] = set()
        grid = self._grid
        for gx in range(math.floor((x - radius_m) / c), math.floor((x + radius_m) / c) + 1):
            for gy in range(math.floor((y - radius_m) / c), math.floor((y + radius_m) / c) + 1):
                cell = grid.get((gx, gy))
                if cell:
                    found.update(cell)
        bounds = self._bounds
        out = [i for i in found if bbox_distance(bounds[i], x, y) <= radius_m]
        out.sort()
        return self._unbounded + tuple(out)

    def distance(self, x: float, y: float) -> float:
        """min_i d_{Q_i}(P) over the whole world (for checks and summaries, not the tick)."""
        return min((o.distance(x, y) for o in self.obstacles), default=INF)

    def extent(self) -> tuple[float, float, float, float]:
        """The box around every bounded obstacle (walls excluded)."""
        return extent_of(self._bounds)


def _grid(b: FloatArray, c: float) -> tuple[tuple[int, ...], dict[tuple[int, int], tuple[int, ...]]]:
    """The obstacles kept aside (walls, huge boxes), and each cell's obstacles (ascending) by cell (gx, gy).

    Cell (gx, gy) is [gx c, (gx + 1) c) x [gy c, (gy + 1) c); an obstacle is in every cell its box touches.
    Built with array operations (a world file may hold 200,000 obstacles): every (cell, obstacle) pair,
    sorted by cell and then obstacle, cut where the cell changes.
    """
    if not len(b):
        return (), {}
    finite = np.asarray(np.isfinite(b).all(axis=1))
    with np.errstate(invalid="ignore", over="ignore"):
        g = np.floor(np.where(finite[:, None], b, 0.0) / c)
    g = np.clip(g, -(2.0**62), 2.0**62).astype(np.int64)
    nx, ny = g[:, 2] - g[:, 0] + 1, g[:, 3] - g[:, 1] + 1
    # A huge box (a wide zone, a half plane drawn as a polygon) would fill the grid with
    # millions of cells: keep it beside the walls, examined by every query.
    spread = ~finite | (nx * ny > MAX_CELLS_PER_OBSTACLE)
    unbounded = tuple(np.flatnonzero(spread).tolist())
    kept = np.flatnonzero(~spread)
    counts = (nx * ny)[kept]
    ob = np.repeat(kept, counts)
    k = np.arange(len(ob)) - np.repeat(np.cumsum(counts) - counts, counts)  # the cell's rank in its box
    gx, gy = g[ob, 0] + k // ny[ob], g[ob, 1] + k % ny[ob]
    order = np.lexsort((ob, gy, gx))
    gx, gy, ob = gx[order], gy[order], ob[order]
    if not len(ob):
        return unbounded, {}
    cut = np.flatnonzero((gx[1:] != gx[:-1]) | (gy[1:] != gy[:-1])) + 1
    starts, ends = np.concatenate(([0], cut)).tolist(), np.concatenate((cut, [len(ob)])).tolist()
    obl = ob.tolist()
    keys = zip(gx[starts].tolist(), gy[starts].tolist(), strict=True)
    return unbounded, dict(zip(keys, [tuple(obl[s:e]) for s, e in zip(starts, ends, strict=True)], strict=True))


def extent_of(bounds: Sequence[tuple[float, float, float, float]] | FloatArray) -> tuple[float, float, float, float]:
    """The box around the finite boxes among `bounds` (0s when there are none)."""
    arr = np.asarray(bounds, dtype=np.float64).reshape(-1, 4)
    arr = arr[np.isfinite(arr).all(axis=1)]
    if not len(arr):
        return (0.0, 0.0, 0.0, 0.0)
    return (float(arr[:, 0].min()), float(arr[:, 1].min()), float(arr[:, 2].max()), float(arr[:, 3].max()))


def min_separation_m(turn_radius_m: float, tolerance_m: float) -> float:
    """The distance theorem 3 needs between any two obstacles: 2 (r_c + eps)."""
    return 2.0 * (turn_radius_m + tolerance_m)


def pair_distance(a: Obstacle, b: Obstacle, extent_m: float) -> float:
    """d(Q_a, Q_b), with walls drawn out to `extent_m` and splines counted at their error bound."""
    if isinstance(a, Wall) and isinstance(b, Wall):
        na, nb = a.normal, b.normal
        if abs(na[0] * nb[1] - na[1] * nb[0]) > 1e-12:
            return 0.0  # two half planes that are not parallel always meet
        if na[0] * nb[0] + na[1] * nb[1] > 0.0:
            return 0.0  # parallel and facing the same way: one contains the other
        return max(0.0, -a.depth(*b.v0))
    d = float(shapely.distance(a.shape(extent_m), b.shape(extent_m)))
    for o in (a, b):
        if isinstance(o, Spline):
            d -= o.error_m
    return max(d, 0.0)


def separation_violation(
    obstacles: Sequence[Obstacle], required_m: float, boxes: FloatArray | None = None
) -> tuple[int, int, float] | None:
    """The first pair (i, j, distance) of obstacles closer than `required_m`, or None.

    `boxes`: the obstacles' `bounds_array`, when the caller has it (a KnownWorld's `boxes`).
    """
    if len(obstacles) < 2:
        return None
    bx = bounds_array(obstacles) if boxes is None else boxes
    is_finite = np.asarray(np.isfinite(bx).all(axis=1))
    finite = np.flatnonzero(is_finite).tolist()
    walls = np.flatnonzero(~is_finite).tolist()
    ext_box = extent_of(bx)
    extent = 10.0 * (max(abs(v) for v in ext_box) + required_m) + 1.0e5
    worst: tuple[int, int, float] | None = None

    def consider(i: int, j: int) -> None:
        nonlocal worst
        a, b = (i, j) if i < j else (j, i)
        d = pair_distance(obstacles[a], obstacles[b], extent)
        if d < required_m and (worst is None or (a, b) < (worst[0], worst[1])):
            worst = (a, b, d)

    if len(finite) > 1:
        # Candidates from the boxes (a box is never farther than its obstacle), then the shapes of those only:
        # 200,000 zones far enough apart need no shape at all.
        b = bx[is_finite]
        rects = shapely.box(b[:, 0], b[:, 1], b[:, 2], b[:, 3])
        left, right = STRtree(rects).query(rects, predicate="dwithin", distance=required_m)
        keep = left < right
        left, right = left[keep], right[keep]
        if len(left):
            need = np.unique(np.concatenate([left, right]))
            shapes = np.empty(len(finite), dtype=object)
            shapes[need] = _shapes([obstacles[finite[k]] for k in need.tolist()])
            close = shapely.dwithin(shapes[left], shapes[right], required_m)
            for li, ri in zip(left[close].tolist(), right[close].tolist(), strict=True):
                consider(finite[li], finite[ri])
    for w in walls:
        for j in range(len(obstacles)):
            if j != w:
                consider(w, j)
    return worst


def _shapes(obstacles: Sequence[Obstacle]) -> list[BaseGeometry]:
    """`o.shape()` of each obstacle; the polygons' made in one vectorised call (a world file may hold 200,000)."""
    out: list[BaseGeometry | None] = [None] * len(obstacles)
    plain = [k for k, o in enumerate(obstacles) if type(o) is Polygon]
    if plain:
        rings = [obstacles[k].points for k in plain]  # type: ignore[attr-defined]
        coords = np.array([p for r in rings for p in r], dtype=np.float64)
        index = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
        for k, g in zip(plain, shapely.polygons(shapely.linearrings(coords, indices=index)).tolist(), strict=True):
            out[k] = g
    discs = [k for k, o in enumerate(obstacles) if type(o) is Circle]
    if discs:  # Circle.shape(): the circumscribed 128-gon, for all of them at once
        c = np.array([obstacles[k].center for k in discs])  # type: ignore[attr-defined]
        r = np.array([obstacles[k].radius for k in discs])  # type: ignore[attr-defined]
        a = 2.0 * np.pi * np.arange(_DISC_SIDES) / _DISC_SIDES
        kr = (r / np.cos(np.pi / _DISC_SIDES))[:, None]
        xy = np.stack([c[:, :1] + kr * np.cos(a), c[:, 1:] + kr * np.sin(a)], axis=-1)
        for k, g in zip(discs, shapely.polygons(xy).tolist(), strict=True):
            out[k] = g
    return [g if g is not None else obstacles[k].shape() for k, g in enumerate(out)]


_DISC_SIDES = 128  # as Circle.shape() draws a disc
