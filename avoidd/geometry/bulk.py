"""Many polygons at once: the checks `Polygon` makes of one ring, vectorised over a whole world file.

A file of building footprints holds 200,000 small rings. One by one, each pays
for a GEOS call (is the ring simple?), a few NumPy ones (its orientation, its
area) and Python loops over its vertices (repeats, straight corners,
convexity), about 0.1 ms each: 20 s for the file. Here the rings are checked
together, as flat coordinate arrays: repeats dropped by comparing each vertex
with the one before it, one `shapely.is_simple` over all the rings, shoelace
sums, corner cross products and boxes by `np.add.reduceat` and its kin. Each
ring that passes becomes a `Polygon` told what was found (a convex one with
nothing left to compute, `Polygon.checked_convex`; a non-convex one is
partitioned as usual). A ring that fails any check is built the ordinary way,
so it is refused with exactly the message `Polygon` gives, or accepted as
`Polygon` accepts it (a ring with straight corners, which `Polygon` drops).

The arithmetic is `Polygon`'s own, operation for operation (NumPy's float64
operations round as Python's floats do), so a ring is accepted, turned and
found convex here exactly when it is there (tests/test_partition.py compares).

>>> ps = polygons([[(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)], [(5.0, 5.0), (6.0, 5.0), (5.0, 6.0)]])
>>> ps[0].points == Polygon(((0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0))).points  # turned counter-clockwise
True
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely
from numpy.typing import NDArray

from avoidd.geometry.measurement import FloatArray
from avoidd.geometry.obstacles import Polygon
from avoidd.geometry.partition import Point

IntArray = NDArray[np.int64]


def _without_repeats(xy: FloatArray, starts: IntArray) -> tuple[FloatArray, IntArray]:
    """Each ring without consecutive repeats and without its closing repeat (as `Polygon` cleans it)."""
    m = len(starts) - 1
    sizes = np.diff(starts)
    ring_of = np.repeat(np.arange(m), sizes)
    keep = np.ones(len(xy), dtype=bool)
    if len(xy) > 1:
        keep[1:] = (xy[1:] != xy[:-1]).any(axis=1)  # NaN != NaN: kept (and refused below as not finite)
    keep[starts[:-1][sizes > 0]] = True  # a ring's first vertex is never a repeat of the previous ring's
    counts = np.bincount(ring_of[keep], minlength=m)
    kept = np.flatnonzero(keep)
    kstarts = np.concatenate(([0], np.cumsum(counts)))
    two = np.flatnonzero(counts > 1)
    first, last = kept[kstarts[two]], kept[kstarts[two + 1] - 1]
    closing = (xy[first] == xy[last]).all(axis=1)
    keep[last[closing]] = False
    counts[two[closing]] -= 1
    return xy[keep], np.concatenate(([0], np.cumsum(counts))).astype(np.int64)


def polygons_from_arrays(xy: FloatArray, starts: IntArray) -> list[Polygon | None]:
    """The Polygon of every ring k = xy[starts[k]:starts[k + 1]] that passes `Polygon`'s checks; None for the rest.

    A None is a ring the caller builds (or refuses) the ordinary way, `Polygon(ring)`.
    """
    m = len(starts) - 1
    out: list[Polygon | None] = [None] * m
    if m == 0:
        return out
    flat, starts = _without_repeats(np.asarray(xy, dtype=np.float64).reshape(-1, 2), starts)
    sizes = np.diff(starts)
    idx = np.flatnonzero(sizes >= 3)
    if not len(idx):
        return out
    sel = np.repeat(sizes >= 3, sizes)
    flat = flat[sel]
    n = sizes[idx]
    beg = np.concatenate(([0], np.cumsum(n)[:-1]))
    ring_ok, twice, scale = _ring_checks(flat, beg, n)
    # Counter-clockwise: a clockwise ring reversed as a whole (`Polygon` does ring[::-1]).
    cw = np.repeat(twice < 0.0, n)
    pos = np.arange(len(flat))
    local = pos - np.repeat(beg, n)
    order = np.where(cw, np.repeat(beg + n - 1, n) - local, pos)
    ccw = flat[order]
    xs, ys = ccw[:, 0], ccw[:, 1]
    nxt, prv = _neighbours(beg, n)
    # is_convex's corner test on the counter-clockwise ring: no corner turns right by more than 1e-12 scale^2.
    turn = (xs - xs[prv]) * (ys[nxt] - ys[prv]) - (ys - ys[prv]) * (xs[nxt] - xs[prv])
    eps = np.repeat(1e-12 * scale * scale, n)
    convex = np.add.reduceat((turn < -eps).astype(np.int64), beg) == 0
    pts = list(zip(xs.tolist(), ys.tolist(), strict=True))
    ends = (beg + n).tolist()
    fast = np.flatnonzero(ring_ok & convex)  # most of a world file: nothing left to compute
    low, high = np.minimum.reduceat(ccw, beg)[fast], np.maximum.reduceat(ccw, beg)[fast]
    boxes = zip(low[:, 0].tolist(), low[:, 1].tolist(), high[:, 0].tolist(), high[:, 1].tolist(), strict=True)
    begs = beg.tolist()
    rings = [tuple(pts[begs[k] : ends[k]]) for k in fast.tolist()]
    for i, p in zip(idx[fast].tolist(), map(Polygon.checked_convex, rings, boxes), strict=True):
        out[i] = p
    for k in np.flatnonzero(ring_ok & ~convex).tolist():  # partitioned into convex pieces as usual
        out[int(idx[k])] = Polygon(tuple(pts[begs[k] : ends[k]]), _clean=True)
    return out


def _neighbours(beg: IntArray, n: IntArray) -> tuple[IntArray, IntArray]:
    """Each vertex's successor and predecessor in its own ring (flat indices)."""
    total = int(n.sum())
    nxt = np.arange(total) + 1
    nxt[beg + n - 1] = beg
    prv = np.empty_like(nxt)
    prv[nxt] = np.arange(total)
    return nxt, prv


def _ring_checks(flat: FloatArray, beg: IntArray, n: IntArray) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    """Per ring (of >= 3 vertices, no repeats): passes `Polygon`'s checks; twice its signed area; its scale.

    The checks: finite vertices, no straight corner (|cross| <= 1e-12 scale^2, scale the largest coordinate
    magnitude, at least 1), an area above 1e-12 scale^2, a simple ring (GEOS).
    """
    xs, ys = flat[:, 0], flat[:, 1]
    nxt, prv = _neighbours(beg, n)
    finite = np.asarray(np.isfinite(flat).all(axis=1))
    with np.errstate(invalid="ignore", over="ignore"):
        twice = np.add.reduceat(xs * ys[nxt] - xs[nxt] * ys, beg)
        cr = (xs - xs[prv]) * (ys[nxt] - ys[prv]) - (ys - ys[prv]) * (xs[nxt] - xs[prv])
        scale = np.maximum(1.0, np.maximum.reduceat(np.abs(flat).max(axis=1), beg))
        straight = np.abs(cr) <= 1e-12 * np.repeat(scale * scale, n)
    any_straight = np.add.reduceat(straight.astype(np.int64), beg) > 0
    ring_ok = np.add.reduceat((~finite).astype(np.int64), beg) == 0
    ring_ok &= ~any_straight & (np.abs(twice) > 2e-12 * scale * scale)
    lines = shapely.linearrings(np.where(finite[:, None], flat, 0.0), indices=np.repeat(np.arange(len(beg)), n))
    ring_ok &= shapely.is_simple(lines)
    return ring_ok, twice, scale


def polygons(rings: Sequence[Sequence[Point]]) -> list[Polygon]:
    """`Polygon(ring)` of every ring, in order, with the per-ring checks vectorised (GeometryError as there)."""
    sizes = [len(r) for r in rings]
    try:
        xy = np.array([c for r in rings for p in r for c in (p[0], p[1])], dtype=np.float64).reshape(-1, 2)
    except (TypeError, ValueError, OverflowError):  # something that is no number: `Polygon` says what
        xy = np.zeros((0, 2))
        sizes = [0] * len(rings)
    starts = np.concatenate(([0], np.cumsum(sizes, dtype=np.int64))).astype(np.int64)
    built = polygons_from_arrays(xy, starts)
    # Whatever the fast path did not accept goes the ordinary way: built as usual, or refused as usual.
    return [p if p is not None else Polygon(tuple((q[0], q[1]) for q in rings[i])) for i, p in enumerate(built)]
