"""The mapped world of chapter 6: what the vehicle knows of the obstacles it has sensed, updated as it flies.

Knowledge update (eq. 6.1): Obst_i = Obst_hat_i ∩ Obst_(i-1), Obst_0 = Obst_hat_0.

What one observation from x asserts. The sensor is omnidirectional with range
R. Let B be the regular polygon inscribed in the circle of radius R around x
(so B is within range) and S the union of the shadows (algorithm 3, edge form)
of every obstacle that reaches into B, walls included. Then

    F = B \\ S

is free space the vehicle sees: every point of F is in range and joined to x
by a segment that meets no obstacle. No obstacle, seen or not, meets F, so
every known approximation may lose F. For an obstacle seen now (part of it in
B and not wholly inside the shadows of the nearer ones, section 6.3),

    Obst_hat = box(visible part, Delta) \\ F,

where box(V, Delta) is the axis-aligned box of points within Delta of every
point of V on each axis and Delta bounds an obstacle's diameter. That is the
thesis' assumption behind its extrusion distance (at least the largest
vertex distance), here the largest obstacle diameter of the scene: an
obstacle contains a visible point v, so it lies within Delta of v. Beyond
range nothing is known, so the part of the box beyond range stays in the
approximation; as the vehicle flies on, later views carve it away.

So at every update each known approximation contains its real obstacle
(over-approximation), knowledge only shrinks (Obst_i = Obst_(i-1) \\ F_i), and
an obstacle is known only once part of it was in range and visible.

`observe` computes the same kind of observation without shapely overlays
(`observe_reference` keeps the overlay version as the baseline and the test
reference): F' is the visibility fan of `avoidd.geometry.visibility`, a
polygon proved to be seen free space within the disk inscribed in B, so
F' is inside F and everything above holds with F' for F (only less is
carved). An obstacle is seen when a ray's first hit lands on it, and its box
is built from those hit points, which are seen points of it. Each
approximation is carved only by the part of F' over the wedges its bounding
box meets, the only part that can meet it.

The extrusion distance is D = 2 (R + Delta_scene), Delta_scene the largest
distance between two vertices in the scene: at least the thesis' bound, and
large enough that every shadow's back cap (at least D cos(pi/4) from x) lies
beyond range, so within B the shadows are exactly the unseen region.

Walls are half planes: a wall is known as itself once it comes within range
(its line is all there is to it). Circles are sensed as their circumscribed
128-gon. Splines (future work in the thesis, chapter 8) are sensed as
`spline_outer_polygon`: the certified polyline grown by error_m / cos(pi/16),
which contains the curve; its Hausdorff distance to the curve is at most
`spline_outer_error_m(s)` = error_m (1 + 1 / cos(pi/16)), about 0.1 m.

The supervisor gets the approximations as `KnownPolygon`s (one per part,
holes filled, which only over-approximates): the same distance questions as
`Polygon`, without the convex partition, which costs ~0.1 s per 100-vertex
non-convex polygon and cannot be rebuilt at every update.

The package, one idea a module: `sensor` (the sensor model: what the sensor
sees of each obstacle, R, D and Delta), `knowledge` (MapState and the
KnownPolygon parts the supervisor gets), `observation` (what one update saw:
free space, seen boxes, walls in range), `update` (how knowledge shrinks by
an observation, eq. 6.1) and `shadow_mapping` (ShadowMapping, which
composes them for simulate and the daemon). Every name is re-exported here.

Range sensors (docs/range_sensing.md) go through the same seam with their own
observation: `range_observation` (`cell_view`: the cells a placed scan sees
wholly free and those its shadows meet) and `range_update`
(`shrink_by_cells`: eq. 6.1 on returns, over the grid of `cell_grid`), with
`known_cells` (the union of the known cells as one obstacle for the
supervisor), `range_mapping` (RangeMapping: poses and scans in, KnownWorld
out, for the daemon and replay) and `lidar_knowledge` (LidarKnowledge: the
headless simulated lidar). A return does not say which obstacle it came
from, so that knowledge is not per real obstacle.
"""

from avoidd.mapping.cell_grid import CellMap
from avoidd.mapping.knowledge import KnownPolygon, MapState, known_parts
from avoidd.mapping.known_cells import KnownCells, known_cells, rectangles
from avoidd.mapping.lidar_knowledge import LidarKnowledge
from avoidd.mapping.observation import (
    VIEW_MIN_RAYS,
    FastView,
    fast_view,
    free_space,
    free_space_reference,
    reference_view,
)
from avoidd.mapping.range_mapping import RangeMapping
from avoidd.mapping.range_observation import CellView, cell_view
from avoidd.mapping.range_update import observe_claims, shrink_by_cells
from avoidd.mapping.sensor import (
    RANGE_POLYGON_SIDES,
    SPLINE_QUAD_SEGS,
    SensorModel,
    sensed_shape,
    spline_outer_error_m,
    spline_outer_polygon,
)
from avoidd.mapping.shadow_mapping import REPUBLISH_SHARE, ShadowMapping
from avoidd.mapping.update import (
    CARVE_MIN_VIEW_CHANGE_RAD,
    MIN_CARVE_SHARE,
    observe,
    observe_reference,
    shrink_by_fan,
    shrink_by_free,
)

__all__ = [
    "CARVE_MIN_VIEW_CHANGE_RAD",
    "MIN_CARVE_SHARE",
    "RANGE_POLYGON_SIDES",
    "REPUBLISH_SHARE",
    "SPLINE_QUAD_SEGS",
    "VIEW_MIN_RAYS",
    "CellMap",
    "CellView",
    "FastView",
    "KnownCells",
    "KnownPolygon",
    "LidarKnowledge",
    "MapState",
    "RangeMapping",
    "SensorModel",
    "ShadowMapping",
    "cell_view",
    "fast_view",
    "free_space",
    "free_space_reference",
    "known_cells",
    "known_parts",
    "observe",
    "observe_claims",
    "observe_reference",
    "rectangles",
    "reference_view",
    "sensed_shape",
    "shrink_by_cells",
    "shrink_by_fan",
    "shrink_by_free",
    "spline_outer_error_m",
    "spline_outer_polygon",
]
