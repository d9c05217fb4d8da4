"""The known world's spatial index: the same answers as a brute-force scan, whatever the obstacles' sizes."""

from __future__ import annotations

import math
import random

import pytest

from avoidd.geometry.obstacles import Circle, Obstacle, Polygon, Wall
from avoidd.world import KnownWorld, bbox_distance


@pytest.mark.parametrize("seed", range(5))
def test_near_matches_brute_force(seed: int) -> None:
    rng = random.Random(seed)
    obstacles = [Circle((rng.uniform(-5e4, 5e4), rng.uniform(-5e4, 5e4)), rng.uniform(10, 3000)) for _ in range(300)]
    obstacles.append(Wall((0.0, 0.0), (1.0, 0.0), (0.0, -1.0)))
    # A huge polygon (a half plane drawn 10,000 km wide) must not fill the grid, and must still be found.
    obstacles.append(Polygon(((-1e7, 6e4), (1e7, 6e4), (1e7, 2e7), (-1e7, 2e7))))
    world = KnownWorld(tuple(obstacles), cell_m=2000.0)
    assert len(world._grid) < 100_000
    for _ in range(200):
        x, y, r = rng.uniform(-6e4, 6e4), rng.uniform(-6e4, 6e4), rng.uniform(0, 2e4)
        got = set(world.near(x, y, r))
        want = {i for i, o in enumerate(obstacles) if bbox_distance(o.bounds, x, y) <= r}
        assert want <= got  # never misses one; may return the always-examined ones beyond r
        assert got - want <= {len(obstacles) - 2, len(obstacles) - 1}


def reference_grid(world: KnownWorld) -> dict[tuple[int, int], tuple[int, ...]]:
    """The grid as it is defined: each bounded obstacle in every cell its box touches (the huge ones aside)."""
    c = world.cell_m
    grid: dict[tuple[int, int], list[int]] = {}
    for i, o in enumerate(world.obstacles):
        if i in world._unbounded:
            continue
        x0, y0, x1, y1 = o.bounds
        for gx in range(math.floor(x0 / c), math.floor(x1 / c) + 1):
            for gy in range(math.floor(y0 / c), math.floor(y1 / c) + 1):
                grid.setdefault((gx, gy), []).append(i)
    return {k: tuple(v) for k, v in grid.items()}


@pytest.mark.parametrize("seed", range(5))
def test_the_grid_is_built_as_defined(seed: int) -> None:
    """The vectorised grid (every (cell, obstacle) pair sorted and cut) holds what the double loop puts there."""
    rng = random.Random(seed)
    obstacles: list[Obstacle] = [
        Circle((rng.uniform(-5e3, 5e3), rng.uniform(-5e3, 5e3)), rng.choice([1.0, 50.0, 900.0, 4000.0]))
        for _ in range(400)
    ]
    obstacles.insert(7, Wall((0.0, 0.0), (1.0, 0.0), (0.0, -1.0)))
    obstacles.append(Polygon(((-1e7, 6e4), (1e7, 6e4), (1e7, 2e7), (-1e7, 2e7))))
    obstacles.append(Polygon(((2000.0, 0.0), (4000.0, 0.0), (4000.0, 2000.0))))  # on cell boundaries
    world = KnownWorld(tuple(obstacles), cell_m=1000.0)
    assert world._unbounded == (7, len(obstacles) - 2)
    assert world._grid == reference_grid(world)
    assert world.boxes.tolist() == [list(o.bounds) for o in obstacles]
    assert KnownWorld((), cell_m=10.0)._grid == {}
