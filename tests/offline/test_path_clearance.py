"""simulate's clearance of a flown path: the obstacles taken nearest box first, exactly the brute-force minimum."""

from __future__ import annotations

import random

import numpy as np
import pytest

from avoidd.geometry.obstacles import Circle, Obstacle, Polygon, Wall
from avoidd.offline.simulate import path_clearance_m
from avoidd.world import KnownWorld


@pytest.mark.parametrize("seed", range(6))
def test_path_clearance_is_the_minimum_over_every_obstacle_and_sample(seed: int) -> None:
    rng = random.Random(seed)
    obstacles: list[Obstacle] = []
    for _ in range(rng.randint(1, 300)):
        x, y = rng.uniform(-3000, 3000), rng.uniform(-3000, 3000)
        if rng.random() < 0.5:
            obstacles.append(Circle((x, y), rng.uniform(1.0, 80.0)))
        else:
            w, h = rng.uniform(2.0, 90.0), rng.uniform(2.0, 90.0)
            obstacles.append(Polygon(((x, y), (x + w, y), (x + w, y + h), (x + w / 2, y + h / 3), (x, y + h))))
    if seed % 2:
        obstacles.insert(rng.randrange(len(obstacles)), Wall((0.0, -5000.0), (1.0, -5000.0), (0.0, -6000.0)))
    n = rng.choice([1, 50, 3000])
    t = np.linspace(0.0, 1.0, n)
    xs = -3000.0 + 6000.0 * t + 200.0 * np.sin(7.0 * t)
    ys = rng.uniform(-1000, 1000) + 2500.0 * np.sin(3.0 * t)
    world = KnownWorld(tuple(obstacles), cell_m=100.0)
    brute = min(float(np.min(o.distances(xs, ys))) for o in obstacles)
    assert path_clearance_m(world, xs, ys) == brute
    assert path_clearance_m(world, xs[:0], ys[:0]) == float("inf")
