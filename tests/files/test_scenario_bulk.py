"""A scenario's obstacles read with the plain polygons checked together (parse_obstacles) are what reading them one by
one (parse_obstacle) gives: the same obstacles, and the same first error."""

from __future__ import annotations

from typing import Any

import pytest

from avoidd.errors import ScenarioError
from avoidd.files.scenario_reader import ScenarioReader, parse_obstacle, parse_obstacles

SQUARE = [[0, 0], [10, 0], [10, 10], [0, 10]]
GOOD: list[Any] = [
    {"type": "polygon", "points": SQUARE},
    {"type": "circle", "center": [50.0, 50.0], "radius": 5.0},
    {"type": "polygon", "points": [[100.0, 0.0], [110.0, 0.0], [105.0, 5.0], [110.0, 10.0], [100.0, 10.0]]},  # notch
    {"type": "polygon", "points": [[200.0, 0.0], [200.0, 10.0], [210.0, 10.0], [210.0, 0.0], [200.0, 0.0]]},  # cw
    {"type": "polygon", "points": [[300.0, 0.0], [305.0, 0.0], [310.0, 0.0], [310.0, 10.0]]},  # a straight corner
    {"type": "wall", "points": [[0.0, -100.0], [1.0, -100.0]], "inside": [0.0, -200.0]},
]
BAD: list[Any] = [
    {"type": "polygon", "points": [[0, 0], [10, 10], [10, 0], [0, 10]]},  # self-intersecting
    {"type": "polygon", "points": [[0, 0], [1, 1]]},  # too few
    {"type": "polygon", "points": [[0, 0], [1, True], [0, 1]]},  # a boolean
    {"type": "polygon", "points": SQUARE, "radius": 3},  # an unknown key
    {"type": "circle", "center": [0, 0], "radius": -1},
]


def one_by_one(raw: list[Any]) -> tuple[Any, ...]:
    r = ScenarioReader("s.yaml")
    return tuple(parse_obstacle(r, o, f"obstacles[{i}]") for i, o in enumerate(raw))


def test_good_obstacles_are_the_same() -> None:
    got = parse_obstacles(ScenarioReader("s.yaml"), GOOD * 3)
    want = one_by_one(GOOD * 3)
    assert got == want
    assert [getattr(o, "pieces", None) for o in got] == [getattr(o, "pieces", None) for o in want]


@pytest.mark.parametrize("bad", BAD)
@pytest.mark.parametrize("at", [0, 3, 6])
def test_the_first_bad_obstacle_is_named_as_before(bad: Any, at: int) -> None:
    raw = [*GOOD[:at], bad, *GOOD, BAD[0]]
    with pytest.raises(ScenarioError) as want:
        one_by_one(raw)
    with pytest.raises(ScenarioError) as got:
        parse_obstacles(ScenarioReader("s.yaml"), raw)
    assert str(got.value) == str(want.value) and f"obstacles[{at}]" in str(got.value)
