"""The range knowledge's grid: cells seen free (E) and known obstacle cells (K) in a window that follows the vehicle.

Docs/range_sensing.md, section 3. Cell (i, j) is the square
[i c, (i + 1) c] x [j c, (j + 1) c] of the world frame, on one lattice for
the whole flight; the window holds n x n of them around the vehicle and is
moved (by whole cells, so that each cell keeps its identity) when the vehicle
strays more than `shift_m` from its centre. Cells that leave it are
forgotten. Memory is the window, two bits a cell, however long the flight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from avoidd.errors import InputError


@dataclass(frozen=True)
class CellMap:
    """E (seen_free) and K (known) over the window of n x n cells whose lower-left cell is (i0, j0).

    Arrays are indexed [j - j0, i - i0] (rows north, columns east) and never
    changed in place once the value is built: an update makes new arrays.
    """

    cell_m: float
    i0: int
    j0: int
    seen_free: np.ndarray
    known: np.ndarray
    shift_m: float
    updates: int = 0

    @staticmethod
    def empty(cell_m: float, keep_m: float, x_m: float, y_m: float) -> CellMap:
        """An empty window keeping at least keep_m around (x, y) while the vehicle is within shift_m of its centre."""
        if not (math.isfinite(cell_m) and cell_m > 0.0):
            raise InputError("mapping", f"cell_m: must be a positive number, got {cell_m!r}")
        if not (math.isfinite(keep_m) and keep_m >= cell_m):
            raise InputError("mapping", f"keep_m: must be at least one cell, got {keep_m!r}")
        shift = 0.25 * keep_m
        n = int(math.ceil(2.0 * (keep_m + shift) / cell_m)) + 1
        i0, j0 = _lower_left(x_m, y_m, cell_m, n)
        z = np.zeros((n, n), dtype=bool)
        return CellMap(cell_m, i0, j0, z, z.copy(), shift)

    @property
    def size(self) -> int:
        return int(self.known.shape[0])

    @property
    def centre(self) -> tuple[float, float]:
        h = 0.5 * self.size * self.cell_m
        return self.i0 * self.cell_m + h, self.j0 * self.cell_m + h

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        c = self.cell_m
        return self.i0 * c, self.j0 * c, (self.i0 + self.size) * c, (self.j0 + self.size) * c

    def recentred(self, x_m: float, y_m: float) -> CellMap:
        """This map, its window moved over (x, y) if the vehicle strayed more than shift_m (the rest forgotten)."""
        cx, cy = self.centre
        if abs(x_m - cx) <= self.shift_m and abs(y_m - cy) <= self.shift_m:
            return self
        n = self.size
        i0, j0 = _lower_left(x_m, y_m, self.cell_m, n)
        return CellMap(
            self.cell_m,
            i0,
            j0,
            _moved(self.seen_free, self.i0 - i0, self.j0 - j0),
            _moved(self.known, self.i0 - i0, self.j0 - j0),
            self.shift_m,
            self.updates,
        )

    def with_cells(self, seen_free: np.ndarray, known: np.ndarray) -> CellMap:
        return CellMap(self.cell_m, self.i0, self.j0, seen_free, known, self.shift_m, self.updates + 1)

    def cell_of(self, x_m: float, y_m: float) -> tuple[int, int] | None:
        """(row, column) of the window's cell holding (x, y), or None outside the window."""
        c = self.cell_m
        col, row = math.floor(x_m / c) - self.i0, math.floor(y_m / c) - self.j0
        if 0 <= row < self.size and 0 <= col < self.size:
            return row, col
        return None

    def known_count(self) -> int:
        return int(np.count_nonzero(self.known))


def _lower_left(x_m: float, y_m: float, cell_m: float, n: int) -> tuple[int, int]:
    return math.floor(x_m / cell_m) - n // 2, math.floor(y_m / cell_m) - n // 2


def _moved(a: np.ndarray, di: int, dj: int) -> np.ndarray:
    """a's cells in a window whose lower-left cell moved by (-di, -dj): out[r + dj, c + di] = a[r, c]."""
    n = a.shape[0]
    out = np.zeros_like(a)
    if abs(di) >= n or abs(dj) >= n:
        return out
    src_r = slice(max(0, -dj), min(n, n - dj))
    src_c = slice(max(0, -di), min(n, n - di))
    dst_r = slice(max(0, dj), min(n, n + dj))
    dst_c = slice(max(0, di), min(n, n + di))
    out[dst_r, dst_c] = a[src_r, src_c]
    return out
