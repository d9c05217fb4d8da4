"""The simulated lidar: each sector's reading is the exact least distance over the sector (checked with shapely),
a ray source sees along its centre line only, noise stays within its bound, dropout and determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point
from shapely.geometry import Polygon as SPoly

from avoidd.errors import InputError
from avoidd.geometry.obstacles import Circle, Obstacle, Polygon, Wall
from avoidd.mapping.sensor import SensorModel
from avoidd.sensing import LidarModel, Pose, sector_minima, simulated_scan
from avoidd.sensing.source import Beam
from tests.common import STAR, circle_spline

R = 60.0


def reference_minima(model: SensorModel, x: float, y: float, centres: np.ndarray, half: float) -> np.ndarray:
    """The least distance over each wedge by shapely: the sensed shapes (walls as half planes) clipped to it."""
    out = np.full(len(centres), np.inf)
    p = Point(x, y)
    for j, c in enumerate(centres):
        t = np.linspace(c - half, c + half, 64)
        far = 3.0 * R
        wedge = SPoly([(x, y)] + [(x + far * math.cos(a), y + far * math.sin(a)) for a in t])
        for i, o in enumerate(model.obstacles):
            shape = o.shape(10 * R) if isinstance(o, Wall) else model.shapes[i]
            part = shape.intersection(wedge)
            if not part.is_empty:
                out[j] = min(out[j], part.distance(p))
    return out


def world(kind: str) -> tuple[Obstacle, ...]:
    if kind == "polygons":
        return (
            Polygon(tuple((20.0 + px, 5.0 + py) for px, py in STAR.points)),
            Polygon(((-30.0, -10.0), (-20.0, -12.0), (-22.0, 3.0))),
        )
    if kind == "circle and wall":
        return (Circle((0.0, 25.0), 6.0), Wall((0.0, -15.0), (1.0, -15.0), (0.0, -1.0)))
    return (circle_spline(-25.0, 20.0, 8.0), circle_spline(25.0, -20.0, 5.0, n=5))


@pytest.mark.parametrize("kind", ["polygons", "circle and wall", "splines"])
@pytest.mark.parametrize("where", [(0.0, 0.0, 0.0), (5.0, -3.0, 1.0), (-8.0, 9.0, -2.5)])
def test_each_sector_reads_the_exact_least_distance_over_it(kind: str, where: tuple[float, float, float]) -> None:
    obs = world(kind)
    model = SensorModel(obs, R)
    x, y, th = where
    assert all(o.distance(x, y) > 1.0 for o in obs)
    n = 72
    centres = th + 2 * math.pi / n * np.arange(n)
    got = sector_minima(model, x, y, centres, math.pi / n)
    ref = reference_minima(model, x, y, centres, math.pi / n)
    ref[ref > R] = np.inf  # beyond the sensed edges' reach the lidar reports nothing
    finite = np.isfinite(ref)
    assert np.array_equal(np.isfinite(got) & (got <= R), finite)
    assert np.allclose(got[finite], ref[finite], atol=1e-6)


@settings(max_examples=25, deadline=None)
@given(
    st.floats(-30, 30),
    st.floats(-30, 30),
    st.floats(1.0, 12.0),
    st.floats(-math.pi, math.pi),
    st.integers(8, 180),
)
def test_a_random_polygon_is_read_exactly(cx, cy, r, th, n) -> None:  # type: ignore[no-untyped-def]
    obs = (Polygon(tuple((cx + px * r / 10, cy + py * r / 10) for px, py in STAR.points)),)
    model = SensorModel(obs, R)
    if obs[0].distance(0.0, 0.0) <= 1e-3:
        return
    centres = th + 2 * math.pi / n * np.arange(n)
    got = sector_minima(model, 0.0, 0.0, centres, math.pi / n)
    ref = reference_minima(model, 0.0, 0.0, centres, math.pi / n)
    ref[ref > R] = np.inf
    both = np.isfinite(ref)
    assert np.allclose(got[both], ref[both], atol=1e-6)


def test_a_ray_lidar_misses_what_lies_between_its_rays() -> None:
    pole = Circle((20.0 * math.cos(math.radians(22.5)), 20.0 * math.sin(math.radians(22.5))), 1.0)
    model = SensorModel((pole,), R)
    rays = LidarModel(sectors=8, range_m=50.0, noise_m=0.0, dropout=0.0, beam=Beam.RAY)
    dense = LidarModel(sectors=8, range_m=50.0, noise_m=0.0, dropout=0.0, beam=Beam.SECTOR)
    pose = Pose(0.0, 0.0, 0.0, 0.0)
    assert all(d == math.inf for d in simulated_scan(model, rays, pose, 0).distances_m)
    d = simulated_scan(model, dense, pose, 0).distances_m
    assert d[0] == pytest.approx(19.0, abs=1e-3)  # the pole's nearest point, in sector 0 (-22.5 to 22.5 deg)


def test_noise_stays_within_its_bound_dropout_is_seeded() -> None:
    box = Polygon(((10.0, -50.0), (12.0, -50.0), (12.0, 50.0), (10.0, 50.0)))
    model = SensorModel((box,), R)
    lidar = LidarModel(range_m=50.0, noise_m=0.3, dropout=0.2, seed=7)
    pose = Pose(0.0, 0.0, 0.0, 0.0)
    centres = lidar.centres_rad(0.0)
    true = sector_minima(model, 0.0, 0.0, centres, 0.5 * lidar.increment_rad)
    drops = 0
    for k in range(40):
        s = simulated_scan(model, lidar, pose, k)
        assert s == simulated_scan(model, lidar, pose, k)  # pure
        for j, d in enumerate(s.distances_m):
            if d is None:
                drops += 1
            elif math.isfinite(d):
                assert abs(d - true[j]) <= 0.3 + 1e-12
            else:
                assert not math.isfinite(true[j]) or true[j] > 50.0 - 0.3
    assert 0.15 < drops / (40 * 72) < 0.25
    assert simulated_scan(model, lidar, pose, 0) != simulated_scan(model, LidarModel(range_m=50.0, seed=8), pose, 0)


def test_inside_an_obstacle_every_sector_reads_zero() -> None:
    box = Polygon(((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)))
    s = simulated_scan(
        SensorModel((box,), R), LidarModel(noise_m=0.0, dropout=0.0, min_range_m=0.2), Pose(0, 0, 0, 0), 0
    )
    assert all(d == 0.0 for d in s.distances_m) and set(s.readings()) == {"none"}  # below min range: ignored


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        (dict(sectors=2), "sensing.sectors"),
        (dict(rate_hz=0.0), "sensing.rate_hz"),
        (dict(dropout=1.0), "sensing.dropout"),
        (dict(noise_m=-1.0), "sensing.noise_m"),
        (dict(min_range_m=50.0, range_m=40.0), "sensing.min_range_m"),
    ],
)
def test_bad_lidar_settings_are_refused(kw: dict, field: str) -> None:
    with pytest.raises(InputError, match=field):
        LidarModel(**kw)


def test_the_sensed_shapes_contain_the_real_ones() -> None:
    """Circles and splines are read through polygons that contain them: a reading is never beyond the truth."""
    for o in (Circle((30.0, 0.0), 5.0), circle_spline(30.0, 0.0, 5.0)):
        model = SensorModel((o,), R)
        shape = model.shapes[0]
        assert shape is not None and shape.buffer(1e-9).contains(shapely.Point(30.0, 0.0).buffer(4.99, 64))
