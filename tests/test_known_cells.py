"""The range knowledge as the supervisor's obstacle: exact distances to the union of the known cells (checked
with shapely), the merged rectangles cover exactly the known cells, and a new world only when they changed."""

from __future__ import annotations

import math

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from avoidd.mapping.cell_grid import CellMap
from avoidd.mapping.known_cells import known_cells, rectangles
from avoidd.mapping.range_mapping import RangeMapping
from avoidd.sensing import DENSE_LIDAR, Pose, RangeScan, ScanFrame
from tests.common import COPTER


def random_grid(seed: int, density: float) -> CellMap:
    g = CellMap.empty(2.0, 20.0, 3.0, -7.0)
    rng = np.random.default_rng(seed)
    known = rng.random(g.known.shape) < density
    return g.with_cells(g.seen_free, known)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.01, 0.6))
def test_rectangles_cover_exactly_the_known_cells(seed: int, density: float) -> None:
    g = random_grid(seed, density)
    r = rectangles(g)
    assert len(r) <= int(g.known.sum())
    c = g.cell_m
    cover = np.zeros_like(g.known, dtype=int)
    for x0, y0, x1, y1 in r:
        i0, j0 = round(x0 / c) - g.i0, round(y0 / c) - g.j0
        i1, j1 = round(x1 / c) - g.i0, round(y1 / c) - g.j0
        cover[j0:j1, i0:i1] += 1
    assert (cover == g.known).all()  # every known cell once, nothing else


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.005, 0.3), st.lists(st.tuples(st.floats(-40, 40), st.floats(-50, 40)),
       min_size=1, max_size=20))  # fmt: skip
def test_distances_are_exact_for_the_union_of_the_cells(seed: int, density: float, pts: list) -> None:
    g = random_grid(seed, density)
    cells = known_cells(g)
    if cells is None:
        assert not g.known.any()
        return
    union = cells.shape()
    assert math.isclose(union.area, g.known.sum() * g.cell_m**2, rel_tol=1e-9)
    xs = np.array([p[0] for p in pts])
    ys = np.array([p[1] for p in pts])
    ref = shapely.distance(union, shapely.points(xs, ys))
    assert np.allclose(cells.distances(xs, ys), ref, atol=1e-9)
    for x, y, d in zip(xs, ys, ref, strict=True):
        assert math.isclose(cells.distance(x, y), d, abs_tol=1e-9)
        dd, qx, qy = cells.nearest(x, y)
        assert math.isclose(dd, d, abs_tol=1e-9) and math.isclose(math.hypot(x - qx, y - qy), d, abs_tol=1e-9)
        assert cells.contains(x, y) == (d <= 0.0) or d < 1e-100  # (squares of 1e-160 underflow to 0)


def test_a_new_world_only_when_the_known_cells_change() -> None:
    inc = 2 * math.pi / 72
    scan = RangeScan("l", 0.0, ScanFrame.BODY, tuple(inc * j for j in range(72)), (inc,) * 72, (10.0,) * 72, 0.2, 40.0)
    m = RangeMapping({"l": DENSE_LIDAR}, COPTER, 40.0)
    m.add_pose(Pose(0.0, 0.0, 0.0, 0.0))
    first = m.world()  # nothing applied yet: an empty world
    assert first is not None and not first.obstacles
    m.add_scan(scan, 0.0)
    w = m.world()
    assert w is not None and len(w.obstacles) == 1 and w.distance(0.0, 0.0) > 9.0
    m.add_scan(scan, 0.0)  # the same scan again: nothing changes
    assert m.world() is None
    m.add_pose(Pose(0.1, 0.5, 0.0, 0.0))
    m.add_scan(RangeScan("l", 0.1, ScanFrame.BODY, scan.angles_rad, scan.widths_rad, (math.inf,) * 72, 0.2, 40.0), 0.1)
    w2 = m.world()
    # Seen free from 0.5 m east out to 40 m: the first scan's shadows are gone but for what lies beyond that.
    assert w2 is not None and w2.distance(0.5, 0.0) >= 40.0 - m.cell_m * math.sqrt(2)
