"""One range observation (docs/range_sensing.md, section 3): the cells a placed scan sees wholly free, and those
its shadows meet.

This is the range sensors' counterpart of `avoidd.mapping.observation`
(what one update saw, before any knowledge changes by it): `cell_view` turns
a scan's `ScanClaims` into a `CellView` over the grid of a `CellMap`, and
`avoidd.mapping.range_update.shrink_by_cells` applies it (eq. 6.1).

Both tests are conservative, so that the cells only ever stand for more than
they should (outer approximations). For a cell grown by the position error
p, with rho_max its farthest and rho_min its nearest point from the sensor
and Theta the angular span of its bounding circle:

    wholly free   iff  rho_max < min over Theta (widened by a) of f,
    meets S        if  rho_max >= min over Theta (widened by a) of s  and  rho_min <= R.

Only cells not yet seen free and within R of the sensor are looked at: the
others cannot change (seen free is forever, within the window).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from avoidd.mapping.cell_grid import CellMap
from avoidd.sensing.claims import ScanClaims


@dataclass(frozen=True)
class CellView:
    """The cells (flat indices into the window whose lower-left cell is (i0, j0)) seen wholly free and met by shadow."""

    i0: int
    j0: int
    free: np.ndarray
    shadow: np.ndarray
    looked: int  # how many cells were tested


@lru_cache(maxsize=8)
def _disc(rows: int, cols: int, row_c: int, col_c: int, radius_cells: float) -> np.ndarray:
    """The cells of a rows x cols box whose centre is within radius_cells of cell (row_c, col_c) (cached)."""
    r = np.arange(rows)[:, None] - row_c
    c = np.arange(cols)[None, :] - col_c
    return np.asarray(r * r + c * c <= radius_cells * radius_cells)


BLOCK = 4  # cells a side (4 flags: one uint32): blocks are tested first, their cells only where they cannot decide


def _spans(dx: np.ndarray, dy: np.ndarray, grow: float) -> tuple[np.ndarray, np.ndarray]:
    """The direction of each square's centre and a half-angle that covers the square of half-side `grow`.

    The square's bounding circle (radius sqrt(2) grow) subtends asin(s) each side, s = radius / distance,
    bounded above by s / sqrt(1 - s^2) = tan(asin s): a cheaper and wider span, only more conservative.
    Squares within twice the circle's radius take the whole turn.
    """
    d2 = dx * dx + dy * dy
    circle2 = 2.0 * grow * grow
    with np.errstate(invalid="ignore", divide="ignore"):
        half = np.where(d2 > 2.0 * circle2, np.sqrt(circle2 / (d2 - circle2)), math.pi)
    return np.arctan2(dy, dx), half


def _radii(dx: np.ndarray, dy: np.ndarray, grow: float) -> tuple[np.ndarray, np.ndarray]:
    """(nearest, farthest) distance from the sensor to each square of half-side `grow` centred at (dx, dy)."""
    ax, ay = np.abs(dx), np.abs(dy)
    gx, gy = np.maximum(ax - grow, 0.0), np.maximum(ay - grow, 0.0)
    return np.sqrt(gx * gx + gy * gy), np.hypot(ax + grow, ay + grow)


def cell_view(grid: CellMap, claims: ScanClaims) -> CellView:
    """What the scan of `claims` asserts about the cells of `grid` (see the module's docstring).

    Blocks of BLOCK x BLOCK cells are tested first, with the same tests on the block grown by p: a block
    wholly free makes each of its cells so (every cell is nearer and its span inside the block's); a block
    whose nearest point is beyond the greatest f over its span holds no free cell (its known cells stay
    known), and when it does not reach the least s either, no shadow meets it. Only the cells these tests
    leave open are tested one by one, so that the result is that of testing every cell.
    """
    c = grid.cell_m
    n = grid.size
    p = claims.position_error_m
    grow = 0.5 * c + p
    rng = claims.max_range_m
    x, y = claims.x_m, claims.y_m
    k = math.ceil((rng + grow) / c) + 1  # the box of cells around the sensor's that can come within range
    sc, sr = math.floor(x / c) - grid.i0, math.floor(y / c) - grid.j0
    # The box, whole blocks of it, clipped to the window.
    row0, col0 = max(sr - k, 0), max(sc - k, 0)
    bh, bw = -(-(min(sr + k + 1, n) - row0) // BLOCK), -(-(min(sc + k + 1, n) - col0) // BLOCK)
    empty = np.zeros(0, dtype=np.intp)
    if bh <= 0 or bw <= 0:
        return CellView(grid.i0, grid.j0, empty, empty, 0)
    h, w = bh * BLOCK, bw * BLOCK
    todo = np.zeros((h, w), dtype=bool)
    fresh = np.zeros((h, w), dtype=bool)
    hh, ww = min(h, n - row0), min(w, n - col0)
    # Cells whose centre is farther than range + their half-diagonal (+ one cell for the sensor's offset in
    # its own cell) from the sensor's cell cannot come within range: a cached disc leaves them out.
    disc = _disc(hh, ww, sr - row0, sc - col0, (rng + grow * math.sqrt(2.0)) / c + 1.5)
    todo[:hh, :ww] = disc & ~grid.seen_free[row0 : row0 + hh, col0 : col0 + ww]
    fresh[:hh, :ww] = todo[:hh, :ww] & ~grid.known[row0 : row0 + hh, col0 : col0 + ww]
    # The blocks, and what each can decide.
    busy = _blocks_any(todo, bh, bw)
    br, bc = np.nonzero(busy)
    bgrow = 0.5 * BLOCK * c + p
    bdx = ((bc * BLOCK + col0 + grid.i0) + 0.5 * BLOCK) * c - x
    bdy = ((br * BLOCK + row0 + grid.j0) + 0.5 * BLOCK) * c - y
    brmin, brmax = _radii(bdx, bdy, bgrow)
    ext = claims.extremes_over(*_spans(bdx, bdy, bgrow))
    all_free = brmax < ext[:, 0]
    no_free = brmin >= -ext[:, 2]
    no_shadow = (brmax < ext[:, 1]) | (brmin > rng)
    # Cells wholly free by their block; cells to test one by one: all of the undecided blocks' and, of the
    # blocks that hold no free cell but may meet a shadow, those not known yet.
    free_rows, free_cols = _cells_of(todo, bh, bw, br[all_free], bc[all_free])
    mixed = ~all_free & ~no_free
    hit = ~all_free & no_free & ~no_shadow
    r1, c1 = _cells_of(todo, bh, bw, br[mixed], bc[mixed])
    r2, c2 = _cells_of(fresh, bh, bw, br[hit], bc[hit])
    rows, cols = np.concatenate([r1, r2]), np.concatenate([c1, c2])
    frees = [(free_rows + row0) * n + (free_cols + col0)]
    shadows = [empty]
    if len(rows):
        dx = (cols + (col0 + grid.i0) + 0.5) * c - x
        dy = (rows + (row0 + grid.j0) + 0.5) * c - y
        rmin, rmax = _radii(dx, dy, grow)
        least = claims.extremes_over(*_spans(dx, dy, grow))
        free = rmax < least[:, 0]
        shadow = ~free & (rmax >= least[:, 1]) & (rmin <= rng) & fresh[rows, cols]
        flat = (rows + row0) * n + (cols + col0)
        frees.append(flat[free])
        shadows.append(flat[shadow])
    return CellView(grid.i0, grid.j0, np.concatenate(frees), np.concatenate(shadows), int(len(rows)))


def _blocks_any(cells: np.ndarray, bh: int, bw: int) -> np.ndarray:
    """Per block of BLOCK x BLOCK cells (BLOCK = 4), whether any is set: each block row's 4 flags as one uint32."""
    words = cells.view(np.uint32).reshape(bh, BLOCK, bw)
    return np.asarray(words.any(axis=1))


def _cells_of(cells: np.ndarray, bh: int, bw: int, br: np.ndarray, bc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rows, columns) of the set cells within blocks (br, bc) of the box."""
    if len(br) == 0:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    blocks = cells.reshape(bh, BLOCK, bw, BLOCK)[br, :, bc, :]  # (blocks, BLOCK, BLOCK)
    kk, rr, cc = np.nonzero(blocks)
    return br[kk] * BLOCK + rr, bc[kk] * BLOCK + cc
