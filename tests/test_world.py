"""The known world's spatial index: the same answers as a brute-force scan, whatever the obstacles' sizes."""

from __future__ import annotations

import random

import pytest

from avoidd.geometry.obstacles import Circle, Polygon, Wall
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
