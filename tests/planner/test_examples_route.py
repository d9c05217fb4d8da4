"""The thesis' known-world examples (figures 7.1-7.14) flown with ``mission: route`` arrive, with no collision.

The files say ``mission: point_and_go`` (they are the thesis' figures); here each is flown with the
route mission instead. Arrival is the trajectory's, and the collision check is the independent swept
one against the real obstacles (tests/swept.py). Each must fly a route from the start (no fallback to
point-and-go): figure 7.1's target lies 199 m in front of an infinite wall, which the route reaches
along the wall on an arrival circle (docs/planner.md, P3).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from avoidd.files.scenario import load_scenario
from avoidd.offline.simulate import simulate
from tests.common import EXAMPLES
from tests.swept import assert_no_collision

KNOWN = [p for p in sorted(EXAMPLES.glob("fig7_*.yaml")) if int(p.name.split("_")[1]) <= 14]


def test_the_fourteen_known_world_examples_are_here() -> None:
    assert len(KNOWN) == 14


@pytest.mark.parametrize("path", KNOWN, ids=lambda p: p.stem)
def test_example_flown_with_the_route_mission_arrives_without_collision(path: Path) -> None:
    sc = dataclasses.replace(load_scenario(path), mission="route")
    result = simulate(sc)
    assert result.mission == "route" and result.plans[0].outcome.value == "planned", result.plans[:1]
    assert result.reached, f"{path.name}: {result.status} after {result.time_s:.1f} s; plans {result.plans[-2:]}"
    assert assert_no_collision(sc, result.trajectory) > 0.0 and not result.collided
    assert result.degraded_ticks == 0
