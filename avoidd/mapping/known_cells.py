"""The range knowledge as the supervisor sees it: one obstacle, the union of the known cells (definition 9).

`KnownCells` answers what every obstacle answers (`avoidd.geometry.obstacles.protocol`)
exactly for the union of the K cells of a `CellMap`: d_Q(P) is the least
distance from P to the known cells' merged rectangles (0 inside one). The
rectangles are the row runs of known cells, runs of the same columns in
consecutive rows merged into one: a few hundred for a window's worth of
shadows, against thousands of cells.

>>> import numpy as np
>>> from avoidd.mapping.cell_grid import CellMap
>>> g = CellMap.empty(1.0, 4.0, 0.0, 0.0)
>>> k = g.known.copy(); k[g.size // 2, g.size // 2 : g.size // 2 + 2] = True
>>> cells = known_cells(g.with_cells(g.seen_free, k))
>>> cells.bounds, cells.distance(3.0, 0.5), cells.contains(0.5, 0.5)
((0.0, 0.0, 2.0, 1.0), 1.0, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from avoidd.geometry.measurement import FloatArray
from avoidd.geometry.obstacles import INF, WALL_EXTENT_M
from avoidd.mapping.cell_grid import CellMap


def rectangles(grid: CellMap) -> FloatArray:
    """The known cells as rectangles (rows x0, y0, x1, y1): row runs, merged down identical columns."""
    k = grid.known
    n = grid.size
    pad = np.zeros((n, n + 2), dtype=np.int8)
    pad[:, 1:-1] = k
    step = np.diff(pad, axis=1)
    rows, c0 = np.nonzero(step == 1)
    _, c1 = np.nonzero(step == -1)
    if len(rows) == 0:
        return np.zeros((0, 4))
    order = np.lexsort((rows, c1, c0))
    rows, c0, c1 = rows[order], c0[order], c1[order]
    start = np.ones(len(rows), dtype=bool)
    start[1:] = (c0[1:] != c0[:-1]) | (c1[1:] != c1[:-1]) | (rows[1:] != rows[:-1] + 1)
    group = np.cumsum(start) - 1
    top = np.zeros(int(group[-1]) + 1, dtype=np.intp)
    np.maximum.at(top, group, rows)
    c = grid.cell_m
    return np.column_stack(
        [
            (c0[start] + grid.i0) * c,
            (rows[start] + grid.j0) * c,
            (c1[start] + grid.i0) * c,
            (top + 1 + grid.j0) * c,
        ]
    ).astype(float)


@dataclass(frozen=True)
class KnownCells:
    """The union of a CellMap's known cells, as one obstacle (a snapshot: later updates do not change it)."""

    rects: FloatArray  # rows x0, y0, x1, y1
    kind: str = field(default="known", init=False)
    _cols: tuple[FloatArray, FloatArray, FloatArray, FloatArray] = field(init=False, repr=False, compare=False)
    _bounds: tuple[float, float, float, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        r = np.asarray(self.rects, dtype=float).reshape(-1, 4)
        if len(r) == 0:
            raise ValueError("KnownCells needs at least one cell")
        object.__setattr__(self, "rects", r)
        object.__setattr__(self, "_cols", (r[:, 0].copy(), r[:, 1].copy(), r[:, 2].copy(), r[:, 3].copy()))
        object.__setattr__(
            self, "_bounds", (float(r[:, 0].min()), float(r[:, 1].min()), float(r[:, 2].max()), float(r[:, 3].max()))
        )

    def __len__(self) -> int:
        return len(self.rects)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self._bounds

    @property
    def convex(self) -> bool:
        return False

    def _gaps(self, x: float, y: float) -> tuple[FloatArray, FloatArray]:
        x0, y0, x1, y1 = self._cols
        return np.maximum(np.maximum(x0 - x, x - x1), 0.0), np.maximum(np.maximum(y0 - y, y - y1), 0.0)

    def distance(self, x: float, y: float, limit: float = INF) -> float:
        """d_Q(P): the least distance to a known cell (0 inside one)."""
        gx, gy = self._gaps(x, y)
        return math.sqrt(float(np.min(gx * gx + gy * gy)))

    def nearest(self, x: float, y: float) -> tuple[float, float, float]:
        gx, gy = self._gaps(x, y)
        k = int(np.argmin(gx * gx + gy * gy))
        x0, y0, x1, y1 = self.rects[k]
        qx, qy = min(max(x, x0), x1), min(max(y, y0), y1)
        return math.hypot(x - qx, y - qy), qx, qy

    def contains(self, x: float, y: float) -> bool:
        x0, y0, x1, y1 = self._cols
        return bool(np.any((x0 <= x) & (x <= x1) & (y0 <= y) & (y <= y1)))

    def distances(self, xs: FloatArray, ys: FloatArray) -> FloatArray:
        x0, y0, x1, y1 = self._cols
        out = np.empty(len(xs))
        block = max(1, 200_000 // len(x0))
        for i in range(0, len(xs), block):
            px, py = xs[i : i + block, None], ys[i : i + block, None]
            gx = np.maximum(np.maximum(x0 - px, px - x1), 0.0)
            gy = np.maximum(np.maximum(y0 - py, py - y1), 0.0)
            out[i : i + block] = np.sqrt(np.min(gx * gx + gy * gy, axis=1))
        return out

    def shape(self, extent_m: float = WALL_EXTENT_M) -> BaseGeometry:
        """The union of the cells as a shapely geometry (for plots and known_obstacles.geojson)."""
        r = self.rects
        return shapely.union_all(shapely.box(r[:, 0], r[:, 1], r[:, 2], r[:, 3]))


def known_cells(grid: CellMap) -> KnownCells | None:
    """The grid's known cells as one obstacle, or None when none is known."""
    r = rectangles(grid)
    return KnownCells(r) if len(r) else None
