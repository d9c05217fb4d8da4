"""Obstacles and their test conditions against analytic truth and shapely (seeded random inputs)."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
import shapely
from shapely.geometry import Point
from shapely.geometry import Polygon as SPolygon

from avoidd.errors import GeometryError
from avoidd.geometry.obstacles import Circle, Polygon, Wall, spline_from_coefficients
from avoidd.geometry.partition import convex_partition, ear_removal, is_convex
from avoidd.geometry.spline import CubicSegment, newton
from tests.common import ARC_CURVE, BEAN, DISC, L_SHAPE, SOUTH_WALL, SQUARE_CW, STAR, THIN_SLAB, U_SHAPE, UNIT_SQUARE

POLYGONS = {"square": UNIT_SQUARE, "square_cw": SQUARE_CW, "L": L_SHAPE, "U": U_SHAPE, "star": STAR, "slab": THIN_SLAB}


@pytest.mark.parametrize("name", sorted(POLYGONS))
def test_polygon_distance_matches_shapely(name: str) -> None:
    poly = POLYGONS[name]
    ref = SPolygon(poly.points)
    rng = random.Random(name)
    x0, y0, x1, y1 = ref.bounds
    w = max(x1 - x0, y1 - y0)
    for _ in range(300):
        x, y = rng.uniform(x0 - w, x1 + w), rng.uniform(y0 - w, y1 + w)
        assert poly.distance(x, y) == pytest.approx(ref.distance(Point(x, y)), abs=1e-9)
        assert poly.contains(x, y) == ref.contains(Point(x, y)) or ref.boundary.distance(Point(x, y)) < 1e-9
    xs = np.array([rng.uniform(x0 - w, x1 + w) for _ in range(200)])
    ys = np.array([rng.uniform(y0 - w, y1 + w) for _ in range(200)])
    want = np.array([ref.distance(Point(a, b)) for a, b in zip(xs, ys, strict=True)])
    assert np.allclose(poly.distances(xs, ys), want, atol=1e-9)


@pytest.mark.parametrize("name", sorted(POLYGONS))
def test_convex_partition_covers_the_polygon_with_convex_pieces(name: str) -> None:
    poly = POLYGONS[name]
    pieces = convex_partition(poly.points)
    assert all(is_convex(p) for p in pieces)
    union = shapely.union_all([SPolygon(p) for p in pieces])
    ref = SPolygon(poly.points)
    assert union.symmetric_difference(ref).area < 1e-9 * ref.area
    assert sum(SPolygon(p).area for p in pieces) == pytest.approx(ref.area)  # no overlap
    assert len(pieces) <= len(ear_removal(list(poly.points)))  # never more than ear removal
    if poly is UNIT_SQUARE:
        assert len(pieces) == 1


def test_merging_beats_plain_ear_removal_on_a_comb() -> None:
    comb = (
        [(0, 0), (10, 0), (10, 1)] + [p for i in range(9, 0, -1) for p in ((i + 0.5, 3), (i, 1))] + [(0.5, 3), (0, 1)]
    )
    pieces = convex_partition(comb)
    assert len(pieces) < len(ear_removal([(float(x), float(y)) for x, y in comb]))


# Condition 1 (wall) and condition 2 (convex and, by remark 1, non-convex polygons) against the distance test.
CONDITION_CASES = [
    ("wall far", SOUTH_WALL, (0.0, 5.0), 4.0, True),
    ("wall touching", SOUTH_WALL, (0.0, 4.0), 4.0, False),
    ("wall inside", SOUTH_WALL, (0.0, -1.0), 0.5, False),
    ("square edge", UNIT_SQUARE, (0.5, 3.0), 1.9, True),
    ("square edge hit", UNIT_SQUARE, (0.5, 3.0), 2.1, False),
    ("square vertex", UNIT_SQUARE, (2.0, 2.0), 1.40, True),
    ("square vertex hit", UNIT_SQUARE, (2.0, 2.0), 1.42, False),
    ("centre inside", UNIT_SQUARE, (0.5, 0.5), 0.1, False),
    ("thin slab pierced", THIN_SLAB, (50.0, 10.0), 30.0, False),  # the test point passes through the slab
    ("U pocket clear", U_SHAPE, (3.0, 4.0), 0.9, True),
    ("U pocket hit", U_SHAPE, (3.0, 4.0), 1.1, False),
    ("L notch", L_SHAPE, (2.5, 2.5), 1.4, True),
    ("L notch hit", L_SHAPE, (2.5, 2.5), 1.6, False),
    ("star tip", STAR, (12.0, 0.0), 1.9, True),
    ("star tip hit", STAR, (12.0, 0.0), 2.1, False),
]


@pytest.mark.parametrize(
    ("name", "obstacle", "centre", "radius", "viable"), CONDITION_CASES, ids=[c[0] for c in CONDITION_CASES]
)
def test_thesis_conditions(name: str, obstacle, centre, radius, viable) -> None:  # type: ignore[no-untyped-def]
    assert (obstacle.distance(*centre) > radius) is viable
    if isinstance(obstacle, Wall):
        assert obstacle.condition_1(*centre, radius) is viable
    else:
        assert obstacle.condition_2(*centre, radius) is viable


def test_condition_2_agrees_with_the_distance_on_random_circles() -> None:
    rng = random.Random(2)
    for poly in POLYGONS.values():
        x0, y0, x1, y1 = poly.bounds
        w = max(x1 - x0, y1 - y0)
        for _ in range(300):
            c = (rng.uniform(x0 - w, x1 + w), rng.uniform(y0 - w, y1 + w))
            r = rng.uniform(0.01, w)
            d = poly.distance(*c)
            if abs(d - r) > 1e-9:
                assert poly.condition_2(*c, r) is (d > r)


def test_wall_normal_follows_inside_and_rejects_degenerate_walls() -> None:
    w = Wall((0.0, 0.0), (0.0, 10.0), (-3.0, 0.2))  # everything west of the y axis
    assert w.contains(-1.0, 5.0) and not w.contains(1.0, 5.0)
    assert w.distance(4.0, 100.0) == pytest.approx(4.0)
    with pytest.raises(GeometryError):
        Wall((0.0, 0.0), (0.0, 0.0), (1.0, 0.0))
    with pytest.raises(GeometryError):
        Wall((0.0, 0.0), (0.0, 1.0), (0.0, 1.0))


@pytest.mark.parametrize(
    ("points", "message"),
    [
        ([(0, 0), (1, 0)], "at least 3"),
        ([(0, 0), (1, 1), (1, 0), (0, 1)], "self-intersecting"),
        ([(0, 0), (1, 0), (2, 0)], "zero area|at least 3"),
        ([(0, 0), (1, 0), (1, 0), (0, 0)], "at least 3"),
    ],
)
def test_polygon_rejects_bad_vertex_lists(points, message) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(GeometryError, match=message):
        Polygon(tuple(points))


def test_circle_distance() -> None:
    assert DISC.distance(3.0, 4.0) == pytest.approx(4.0)
    assert DISC.distance(0.1, 0.1) == 0.0
    assert Circle((1.0, 1.0), 2.0).nearest(4.0, 1.0) == pytest.approx((1.0, 3.0, 1.0))


# Splines: the closest point (section 5.2.1) against dense sampling.


def dense_min(seg_or_spline, x: float, y: float, n: int = 20000) -> float:  # type: ignore[no-untyped-def]
    segs = getattr(seg_or_spline, "segments", (seg_or_spline,))
    best = math.inf
    for seg in segs:
        xs, ys = seg.sample(n)
        best = min(best, float(np.min(np.hypot(xs - x, ys - y))))
    return best


@pytest.mark.parametrize("seed", range(10))
def test_spline_closest_point_matches_dense_sampling(seed: int) -> None:
    rng = random.Random(seed)
    for curve in (ARC_CURVE, BEAN):
        for _ in range(40):
            x, y = rng.uniform(-1500, 2500), rng.uniform(-1500, 2500)
            cp = curve.closest_point(x, y)
            assert cp.distance == pytest.approx(dense_min(curve, x, y), abs=1e-3)
            if not curve.contains(x, y):
                # The test runs on a certified lower bound, never above the truth, within error_m of it.
                assert curve.distance(x, y) <= cp.distance + 1e-9
                assert curve.distance(x, y) >= cp.distance - 2 * curve.error_m - 1e-9


def test_newton_failure_is_caught_and_falls_back() -> None:
    # D''(s) < 0 at the start (figure 5.23): the point sits at the centre of curvature of a tight arc.
    seg = CubicSegment((0.0, 0.0, 2.0, -1.0), (0.0, -4.0, 4.0, 0.0))  # x from -1 to 1, y = 4 s (1 - s)
    s, ok = newton(seg, 0.0, 0.125, 0.5, 0.0, 1.0)
    cp = seg.closest_point(0.0, 0.125)
    assert cp.distance == pytest.approx(dense_min(seg, 0.0, 0.125), abs=1e-9)
    assert not ok or cp.fallback or abs(s - cp.s) < 1e-6  # Newton alone is not trusted


def test_spline_chaining_is_checked() -> None:
    with pytest.raises(GeometryError, match="segment 0 ends"):
        spline_from_coefficients([((0, 0, 1, 0), (0, 0, 1, 0)), ((0, 0, 1, 5), (0, 0, 1, 5))], closed=False)
    with pytest.raises(GeometryError, match="closed spline"):
        spline_from_coefficients([((0, 0, 1, 0), (0, 0, 1, 0))], closed=True)


def test_bean_is_non_convex_and_open_curve_has_no_inside() -> None:
    shape = BEAN.shape()
    assert shape.convex_hull.area > 1.02 * shape.area
    assert not ARC_CURVE.contains(0.0, 100.0)
    assert ARC_CURVE.distance(0.0, 750.0) == pytest.approx(0.0, abs=ARC_CURVE.error_m + 1e-9)
