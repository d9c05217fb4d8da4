"""The range knowledge (docs/range_sensing.md, Lemma 1), checked against the real obstacles with shapely:

* it always contains every point of a real obstacle that was within R - e of the sensor in a sector with
  information, never observed free (occluded parts included: they are in the nearer obstacle's shadow);
* it never asserts free space where a real obstacle is, for noise, heading and position errors within
  their bounds;
* sectors without information assert nothing; the knowledge only gains cells outside what was seen free.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from avoidd.geometry.obstacles import Circle, Obstacle, Polygon
from avoidd.mapping.cell_grid import CellMap
from avoidd.mapping.known_cells import known_cells
from avoidd.mapping.range_update import observe_claims
from avoidd.mapping.sensor import SensorModel
from avoidd.sensing import Pose, RangeScan, ScanFrame, SourceModel, claims_of, sector_minima
from avoidd.sensing.source import Beam

R = 40.0
N = 72
INC = 2.0 * math.pi / N


def star(cx: float, cy: float, r: float, wobble: list[float]) -> Polygon:
    n = 10
    pts = [
        (
            cx + r * (0.5 + 0.5 * wobble[i % len(wobble)]) * math.cos(2 * math.pi * i / n),
            cy + r * (0.5 + 0.5 * wobble[i % len(wobble)]) * math.sin(2 * math.pi * i / n),
        )
        for i in range(n)
    ]
    return Polygon(tuple(pts))


def scan_from(
    model: SensorModel, x: float, y: float, heading: float, noise: np.ndarray, dropped: np.ndarray
) -> RangeScan:
    """A dense-lidar scan from (x, y, heading): each sector the exact minimum, moved by `noise`, some dropped."""
    centres = heading + INC * np.arange(N)
    true = sector_minima(model, x, y, centres, 0.5 * INC)
    out: list[float | None] = []
    for j in range(N):
        rep = max(float(true[j] + noise[j]), 0.0)
        out.append(None if dropped[j] else (math.inf if rep > R or not math.isfinite(true[j]) else rep))
    return RangeScan("lidar", 0.0, ScanFrame.BODY, tuple(INC * j for j in range(N)), (INC,) * N, tuple(out), 0.0, R)


def cell_boxes(grid: CellMap, mask: np.ndarray) -> np.ndarray:
    rows, cols = np.nonzero(mask)
    c = grid.cell_m
    x0, y0 = (cols + grid.i0) * c, (rows + grid.j0) * c
    return shapely.box(x0, y0, x0 + c, y0 + c)


def samples(o: Obstacle, k: int = 7) -> np.ndarray:
    """Points of the obstacle: its vertices and a grid of interior points."""
    shape = o.shape()
    b = shape.bounds
    gx, gy = np.meshgrid(np.linspace(b[0], b[2], k), np.linspace(b[1], b[3], k))
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    inside = shapely.contains_xy(shape, pts[:, 0], pts[:, 1])
    return np.vstack([np.asarray(shape.exterior.coords)[:-1], pts[inside]])


def in_known(grid: CellMap, pts: np.ndarray) -> np.ndarray:
    c = grid.cell_m
    cols = np.floor(pts[:, 0] / c).astype(int) - grid.i0
    rows = np.floor(pts[:, 1] / c).astype(int) - grid.j0
    return grid.known[rows, cols]


def assert_lemma_1(grid: CellMap, obstacles: tuple[Obstacle, ...], owed: list[np.ndarray]) -> None:
    """No seen-free cell meets a real obstacle; every owed point (sensed, in range) is in a known cell."""
    free = cell_boxes(grid, grid.seen_free)
    for o in obstacles:
        hit = shapely.intersects(free, o.shape())
        assert not hit.any(), "a cell seen free meets a real obstacle"
    for pts in owed:
        if len(pts):
            assert in_known(grid, pts).all(), "a sensed point of a real obstacle is not known"


worlds = st.lists(
    st.tuples(
        st.floats(-30, 30), st.floats(-30, 30), st.floats(2.0, 9.0), st.lists(st.floats(0, 1), min_size=2, max_size=5)
    ),
    min_size=1,
    max_size=4,
)
paths = st.lists(st.tuples(st.floats(-25, 25), st.floats(-25, 25), st.floats(-4, 4)), min_size=1, max_size=5)


@settings(max_examples=30, deadline=None)
@given(
    worlds,
    paths,
    st.floats(0.0, 0.5),
    st.sampled_from(["uniform", "high", "low"]),
    st.floats(0.0, 0.3),
    st.integers(0, 10_000),
)
def test_knowledge_contains_every_sensed_point_and_never_asserts_free_on_an_obstacle(
    world, path, e, noise_kind, dropout, seed
) -> None:  # type: ignore[no-untyped-def]
    obs: tuple[Obstacle, ...] = tuple(star(cx, cy, r, w) for cx, cy, r, w in world)
    model = SensorModel(obs, R + 1.0)
    source = SourceModel(beam=Beam.SECTOR, range_error_m=e)
    rng = np.random.default_rng(seed)
    grid = CellMap.empty(R / 64, 2 * R, 0.0, 0.0)
    owed: list[np.ndarray] = []
    pts_all = [samples(o) for o in obs]
    for x, y, heading in path:
        if any(o.distance(x, y) <= 0.6 for o in obs):
            continue
        noise = {"uniform": rng.uniform(-e, e, N), "high": np.full(N, e), "low": np.full(N, -e)}[noise_kind]
        dropped = rng.random(N) < dropout
        scan = scan_from(model, x, y, heading, noise, dropped)
        before = grid
        grid = observe_claims(grid, claims_of(scan, source, Pose(0.0, x, y, heading), 0.0, 0.0))
        # What the knowledge now owes: every sample point within R - e in a sector with information.
        for pts in pts_all:
            rel = np.arctan2(pts[:, 1] - y, pts[:, 0] - x) - heading
            j = np.floor(np.mod(rel + 0.5 * INC, 2 * math.pi) / INC).astype(int) % N
            near = np.hypot(pts[:, 0] - x, pts[:, 1] - y) <= R - e
            informed = np.array([scan.distances_m[k] is not None for k in j])
            owed.append(pts[near & informed])
        assert_lemma_1(grid, obs, owed)
        # Known cells are gained only outside what was seen free; seen free is forever.
        assert not (grid.known & grid.seen_free).any()
        assert (grid.seen_free | ~before.seen_free).all()


@settings(max_examples=20, deadline=None)
@given(worlds, paths, st.floats(0.0, 0.05), st.floats(0.0, 0.4), st.integers(0, 10_000))
def test_heading_and_position_errors_within_their_bounds_assert_nothing_false(world, path, a, p, seed) -> None:  # type: ignore[no-untyped-def]
    """The scan is taken from a pose off the one it is placed at, by at most the configured bounds."""
    obs: tuple[Obstacle, ...] = tuple(star(cx, cy, r, w) for cx, cy, r, w in world)
    model = SensorModel(obs, R + 2.0)
    source = SourceModel(beam=Beam.SECTOR, angle_error_rad=a, position_error_m=p)
    rng = np.random.default_rng(seed)
    grid = CellMap.empty(R / 64, 2 * R, 0.0, 0.0)
    for x, y, heading in path:
        dth = rng.uniform(-a, a)
        ang = rng.uniform(0, 2 * math.pi)
        tx, ty = x + p * math.cos(ang), y + p * math.sin(ang)  # where the sensor really was
        if any(o.distance(tx, ty) <= 0.6 for o in obs):
            continue
        scan = scan_from(model, tx, ty, heading + dth, np.zeros(N), np.zeros(N, dtype=bool))
        grid = observe_claims(grid, claims_of(scan, source, Pose(0.0, x, y, heading), 0.0, 0.0))
        assert_lemma_1(grid, obs, [])


def test_an_occluded_obstacle_is_known_through_the_nearer_ones_shadow() -> None:
    near = Polygon(((10.0, -2.0), (12.0, -2.0), (12.0, 2.0), (10.0, 2.0)))
    far = Circle((30.0, 0.0), 3.0)  # wholly behind `near` as seen from the origin
    model = SensorModel((near, far), R + 1.0)
    scan = scan_from(model, 0.0, 0.0, 0.0, np.zeros(N), np.zeros(N, dtype=bool))
    assert scan.distances_m[0] is not None and scan.distances_m[0] < 11.0  # the far one is not what sector 0 reads
    grid = observe_claims(CellMap.empty(R / 64, 2 * R, 0.0, 0.0), claims_of(scan, SourceModel(beam=Beam.SECTOR),
                          Pose(0.0, 0.0, 0.0, 0.0), 0.0, 0.0))  # fmt: skip
    assert in_known(grid, samples(far)).all()
    cells = known_cells(grid)
    assert cells is not None and cells.contains(30.0, 0.0) and cells.distance(30.0, 0.0) == 0.0
    assert cells.distance(0.0, 0.0) >= 9.9 - grid.cell_m * math.sqrt(2)


def test_sectors_without_information_assert_nothing() -> None:
    """A blind arc (sectors 18 to 53 dropped): no cell there is seen free, no obstacle there is invented."""
    box = Polygon(((-12.0, -2.0), (-10.0, -2.0), (-10.0, 2.0), (-12.0, 2.0)))  # behind, in the blind arc
    model = SensorModel((box,), R + 1.0)
    blind = np.zeros(N, dtype=bool)
    blind[18:54] = True
    scan = scan_from(model, 0.0, 0.0, 0.0, np.zeros(N), blind)
    grid = observe_claims(CellMap.empty(R / 64, 2 * R, 0.0, 0.0), claims_of(scan, SourceModel(beam=Beam.SECTOR),
                          Pose(0.0, 0.0, 0.0, 0.0), 0.0, 0.0))  # fmt: skip
    assert not grid.known.any()  # nothing returned anywhere: no obstacle
    c = grid.cell_m
    rows, cols = np.nonzero(grid.seen_free)
    cx, cy = (cols + grid.i0 + 0.5) * c, (rows + grid.j0 + 0.5) * c
    behind = (cx < -2 * c) & (np.abs(cy) < np.abs(cx) * math.tan(math.radians(80)))
    assert not behind.any(), "a cell in the blind arc was seen free"
    assert len(rows) > 1000  # the rest of the disc was


def test_a_single_ray_source_asserts_only_along_its_wedge() -> None:
    """ArduPilot SITL's proximity: 8 rays. A narrow obstacle between two rays is not seen, and nothing is free there."""
    pole = Circle((20.0 * math.cos(math.radians(22.5)), 20.0 * math.sin(math.radians(22.5))), 0.5)
    model = SensorModel((pole,), R + 1.0)
    inc8 = 2 * math.pi / 8
    centres = inc8 * np.arange(8)
    true = sector_minima(model, 0.0, 0.0, centres, 0.0)
    assert np.isinf(true).all()  # the rays miss it
    scan = RangeScan("prx", 0.0, ScanFrame.BODY, tuple(centres), (inc8,) * 8, (math.inf,) * 8, 0.2, R)
    ray = SourceModel(beam=Beam.RAY, beam_half_width_rad=math.radians(1.0))
    grid = observe_claims(CellMap.empty(R / 64, 2 * R, 0.0, 0.0), claims_of(scan, ray, Pose(0.0, 0.0, 0.0, 0.0), 0, 0))
    assert_lemma_1(grid, (pole,), [])
    as_sector = observe_claims(
        CellMap.empty(R / 64, 2 * R, 0.0, 0.0), claims_of(scan, SourceModel(beam=Beam.SECTOR), Pose(0, 0, 0, 0), 0, 0)
    )
    free = cell_boxes(as_sector, as_sector.seen_free)
    assert shapely.intersects(free, pole.shape()).any(), "read as sectors, the same scan would assert a lie"


@pytest.mark.parametrize("heading", [0.0, 0.1, 1.0, math.pi / 2, 2.0, -2.9])
@pytest.mark.parametrize("sectors", [72, 8, 360])
def test_a_clear_scan_frees_every_cell_within_range(heading: float, sectors: int) -> None:
    """Nothing within range in every sector: every cell wholly within R - e is seen free (no cell along a
    sector boundary left out by the rounding of touching sectors), and nothing is known."""
    inc = 2 * math.pi / sectors
    scan = RangeScan("l", 0.0, ScanFrame.BODY, tuple(inc * j for j in range(sectors)), (inc,) * sectors,
                     (math.inf,) * sectors, 0.0, R)  # fmt: skip
    src = SourceModel(beam=Beam.SECTOR, range_error_m=0.3)
    x, y = 0.37, -0.21
    grid = observe_claims(CellMap.empty(R / 64, 2 * R, x, y), claims_of(scan, src, Pose(0, x, y, heading), 0, 0))
    c = grid.cell_m
    rows, cols = np.indices(grid.known.shape)
    x0, y0 = (cols + grid.i0) * c - x, (rows + grid.j0) * c - y
    far = np.hypot(np.maximum(np.abs(x0), np.abs(x0 + c)), np.maximum(np.abs(y0), np.abs(y0 + c)))
    # Within R - e, less the slack of the tests' conservative spans and whole lookup bins (a cell's width).
    inside = far < R - 0.3 - 1.5 * c
    assert grid.seen_free[inside].all()
    assert not grid.known.any()
