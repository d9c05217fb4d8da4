"""The shadow-area method (thesis sections 6.1-6.3) on the geometry of figures 6.2-6.3 and 6.5-6.9."""

from __future__ import annotations

import math

import pytest
import shapely
from shapely.geometry import Point, Polygon

from avoidd.geometry.obstacles import Polygon as AvoiddPolygon
from avoidd.geometry.shadows import (
    Occlusion,
    convex_shadow,
    edge_shadow,
    extrusion_distance,
    polygon_shadow,
    scene_shadows,
    visible_edges,
)

# Figure 6.2/6.3: a square V1..V4, the vehicle below it: only e1 (V1 -> V2) is visible.
SQUARE = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)]
BELOW = (1.0, -3.0)
# Figure 6.5/6.6: a non-convex polygon whose edge e2 is partly hidden by e1 and e3 (a U open to the vehicle).
U_SHAPE = [(0, 0), (6, 0), (6, 4), (4, 4), (4, 1), (2, 1), (2, 4), (0, 4)]


@pytest.mark.parametrize(
    ("x", "y", "expected"),
    [
        (1.0, -3.0, [True, False, False, False]),  # figure 6.2: only e1 faces the vehicle
        (5.0, 1.0, [False, True, False, False]),
        (5.0, -3.0, [True, True, False, False]),  # a corner: two edges
        (-1.0, 5.0, [False, False, True, True]),
        (3.0, 0.0, [True, True, False, False]),  # on e1's line: (M - x)^T R = 0 counts as visible
    ],
)
def test_visible_edges_of_a_square(x: float, y: float, expected: list[bool]) -> None:
    assert visible_edges(SQUARE, x, y) == expected


def test_figure_6_3_shadow_polygon_steps() -> None:
    """Algorithm 3 from below: e1 copied, V1 and V2 extruded, the back cap from e3 (V3, V4 extruded)."""
    d = 10.0
    sh = convex_shadow(SQUARE, *BELOW, d)
    assert sh[:2] == [(0.0, 0.0), (2.0, 0.0)]  # the visible chain as it is
    assert len(sh) == 6  # V1, V2, then V2', V3', V4', V1'
    for p, q in zip([(2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (0.0, 0.0)], sh[2:], strict=True):
        r0 = math.hypot(p[0] - BELOW[0], p[1] - BELOW[1])
        r1 = math.hypot(q[0] - BELOW[0], q[1] - BELOW[1])
        assert r1 == pytest.approx(r0 + d)
        # on the ray from the vehicle through the vertex
        cr = (p[0] - BELOW[0]) * (q[1] - BELOW[1]) - (p[1] - BELOW[1]) * (q[0] - BELOW[0])
        assert cr == pytest.approx(0.0, abs=1e-9)
    poly = Polygon(sh)
    assert poly.is_valid and poly.contains(Polygon(SQUARE))


@pytest.mark.parametrize("d", [0.01, 0.5, 2.0, 100.0])
def test_any_extrusion_contains_a_convex_polygon(d: float) -> None:
    for x, y in [(1.0, -3.0), (5.0, 1.0), (-2.0, -2.0), (1.0, 2.5)]:
        poly = Polygon(convex_shadow(SQUARE, x, y, d))
        assert poly.buffer(1e-9).contains(Polygon(SQUARE))


def test_extrusion_distance_is_the_largest_vertex_distance() -> None:
    assert extrusion_distance([SQUARE]) == pytest.approx(math.hypot(2.0, 2.0))
    far = [(10.0, 0.0), (11.0, 0.0), (10.0, 1.0)]
    assert extrusion_distance([SQUARE, far]) == pytest.approx(math.hypot(11.0, 2.0))


def test_figure_6_6_partition_shadows_union_is_a_shadow_of_the_non_convex_polygon() -> None:
    """Section 6.2: the union of the partitions' shadows; equal (within range) to the edge form."""
    poly = AvoiddPolygon(tuple(map(tuple, U_SHAPE)))  # type: ignore[arg-type]
    assert len(poly.pieces) >= 3
    x, y = 3.0, 8.0  # above the notch, looking into it (figure 6.5)
    d = 4.0 * extrusion_distance([poly.points])
    by_pieces = polygon_shadow(poly.pieces, x, y, d)
    by_edges = edge_shadow(poly.points, x, y, d)
    real = Polygon(poly.points)
    assert by_pieces.buffer(1e-9).contains(real) and by_edges.buffer(1e-9).contains(real)
    near = Point(x, y).buffer(d * 0.5)
    assert by_pieces.intersection(near).symmetric_difference(by_edges.intersection(near)).area < 1e-6
    # The notch floor (e2) is seen from above, so the notch above it is not shadow.
    assert not by_pieces.contains(Point(3.0, 3.0))


# Figure 6.7: O1 nearest, then O4, O3, O2, all partly in O1's shadow.
O1 = Polygon([(-1, 3), (1, 3), (1, 4), (-1, 4)])
O4 = Polygon([(1.5, 6), (3, 6), (3, 7), (1.5, 7)])
O3 = Polygon([(-3.5, 8), (-1.5, 8), (-1.5, 9), (-3.5, 9)])
O2 = Polygon([(4.5, 11), (6.0, 11), (6.0, 12), (4.5, 12)])
HIDDEN = Polygon([(-0.4, 6.0), (0.4, 6.0), (0.4, 6.5), (-0.4, 6.5)])  # wholly behind O1


def test_figures_6_7_to_6_9_occlusion_order() -> None:
    obs = [O1, O2, O3, O4, HIDDEN]
    d = extrusion_distance([list(o.exterior.coords) for o in obs])
    recs, union = scene_shadows(obs, 0.0, 0.0, d)
    assert [r.index for r in recs] == [0, 4, 3, 2, 1]  # by increasing distance: O1, (hidden), O4, O3, O2
    occ = {r.index: r.occlusion for r in recs}
    assert occ[0] is Occlusion.VISIBLE
    assert occ[4] is Occlusion.OCCLUDED  # wholly in O1's shadow: skipped
    assert recs[1].shadow is None
    assert occ[1] is Occlusion.PARTIAL and occ[3] is Occlusion.PARTIAL
    for o in obs:  # figure 6.9: the union is the avoidance obstacle, containing every obstacle
        assert union.buffer(1e-9).contains(o)
    # A partly occluded obstacle is shadowed from its visible part only: O2's shadow starts beyond O1's.
    o2 = next(r for r in recs if r.index == 1)
    assert o2.shadow is not None and not o2.shadow.contains(Point(4.7, 11.5))


def test_shadow_from_inside_is_everything_around() -> None:
    sh = edge_shadow(SQUARE, 1.0, 1.0, 5.0)
    assert sh.contains(shapely.box(-4, -4, 6, 6).buffer(-0.5)) or sh.area > 50.0
