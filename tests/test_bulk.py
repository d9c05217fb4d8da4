"""avoidd.geometry.bulk: many rings checked at once build exactly the Polygons built one by one.

Everything a Polygon holds is compared (its ring, its convex pieces, its box, its distances), on messy
rings drawn by Hypothesis: repeated vertices, closing repeats, straight corners, clockwise rings,
integer coordinates, convex and non-convex, flat, self-crossing, too short.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from avoidd.errors import GeometryError
from avoidd.geometry.bulk import polygons, polygons_from_arrays
from avoidd.geometry.obstacles import Polygon

Ring = list[tuple[float, float]]


@st.composite
def messy_rings(draw: st.DrawFn) -> Ring:
    """A star-shaped or convex ring, then repeats, a closing vertex, a straight corner or a crossing added."""
    n = draw(st.integers(3, 12))
    convex = draw(st.booleans())
    radii = [50.0] * n if convex else draw(st.lists(st.floats(1.0, 100.0), min_size=n, max_size=n))
    cx, cy = draw(st.floats(-1e4, 1e4)), draw(st.floats(-1e4, 1e4))
    ring: Ring = [
        (cx + r * math.cos(2 * math.pi * i / n), cy + r * math.sin(2 * math.pi * i / n)) for i, r in enumerate(radii)
    ]
    if draw(st.booleans()):
        ring = [(float(round(x)), float(round(y))) for x, y in ring]
    for _ in range(draw(st.integers(0, 2))):  # a repeated vertex
        k = draw(st.integers(0, len(ring) - 1))
        ring.insert(k, ring[k])
    if draw(st.booleans()):  # a straight corner: the midpoint of an edge
        k = draw(st.integers(0, len(ring) - 2))
        (x0, y0), (x1, y1) = ring[k], ring[k + 1]
        ring.insert(k + 1, ((x0 + x1) / 2.0, (y0 + y1) / 2.0))
    if draw(st.booleans()):
        ring.append(ring[0])  # closed, as GeoJSON writes it
    if draw(st.integers(0, 9)) == 0 and len(ring) >= 4:
        ring[0], ring[1] = ring[1], ring[0]  # often a crossing
    if draw(st.integers(0, 9)) == 0:
        ring = ring[:2]  # too short
    if draw(st.booleans()):
        ring.reverse()
    return ring


def one_by_one(rings: list[Ring]) -> list[Polygon | str]:
    out: list[Polygon | str] = []
    for r in rings:
        try:
            out.append(Polygon(tuple(r)))
        except GeometryError as e:
            out.append(str(e))
    return out


def same(a: Polygon, b: Polygon) -> None:
    assert a.points == b.points
    assert a.pieces == b.pieces
    assert a.bounds == b.bounds and a.convex == b.convex
    assert a == b and hash(a) == hash(b)
    x0, y0, x1, y1 = a.bounds
    for x, y in ((x0 - 3.0, y0), ((x0 + x1) / 2, (y0 + y1) / 2), (x1 + 1.0, y1 + 2.0)):
        assert a.distance(x, y) == b.distance(x, y)
        assert a.contains(x, y) == b.contains(x, y)


@settings(max_examples=150, deadline=None)
@given(st.lists(messy_rings(), min_size=1, max_size=10))
def test_bulk_builds_what_polygon_builds(rings: list[Ring]) -> None:
    expected = one_by_one(rings)
    starts = np.concatenate(([0], np.cumsum([len(r) for r in rings]))).astype(np.int64)
    xy = np.array([p for r in rings for p in r], dtype=np.float64).reshape(-1, 2)
    fast = polygons_from_arrays(xy, starts)
    for e, f in zip(expected, fast, strict=True):
        if f is not None:  # what the fast path accepts, Polygon accepts and builds the same
            assert isinstance(e, Polygon)
            same(f, e)
    refused = [e for e in expected if isinstance(e, str)]
    if refused:
        with pytest.raises(GeometryError, match=re.escape(refused[0])):
            polygons(rings)
    else:
        for e, p in zip(expected, polygons(rings), strict=True):
            assert isinstance(e, Polygon)
            same(p, e)


def test_the_fast_path_takes_the_plain_rings() -> None:
    """Squares, triangles and a notched square (non-convex) with a closing repeat, in either orientation."""
    square = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0), (0.0, 0.0)]
    notch = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, 2.0), (0.0, 4.0)]
    rings = [square, square[::-1], [(5.0, 5.0), (6.0, 5.0), (5.0, 6.0)], notch, [(1.0, 1.0), (1.0, 1.0), (2.0, 2.0)]]
    starts = np.concatenate(([0], np.cumsum([len(r) for r in rings]))).astype(np.int64)
    fast = polygons_from_arrays(np.array([p for r in rings for p in r]), starts)
    assert [f is not None for f in fast] == [True, True, True, True, False]  # the last: two distinct vertices
    for f, r in zip(fast[:4], rings[:4], strict=True):
        assert f is not None
        same(f, Polygon(tuple(r)))
    assert fast[3] is not None and not fast[3].convex and len(fast[3].pieces) == 2


def test_empty_and_non_numeric_input() -> None:
    assert polygons([]) == []
    assert polygons_from_arrays(np.zeros((0, 2)), np.zeros(1, dtype=np.int64)) == []
    with pytest.raises(GeometryError):
        polygons([[(0.0, 0.0), (1.0, 0.0)]])
    with pytest.raises((GeometryError, TypeError, ValueError)):
        polygons([[("a", 0.0), (1.0, 0.0), (0.0, 1.0)]])  # type: ignore[list-item]
