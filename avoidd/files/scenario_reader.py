"""Field-level reading of a scenario document: typed access with errors naming the file and the field, and
one entry of `obstacles:` as an Obstacle. `avoidd.files.scenario` composes them."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from avoidd.errors import GeometryError, ScenarioError, key_name, short_repr
from avoidd.geometry.bulk import polygons_from_arrays
from avoidd.geometry.obstacles import Circle, Obstacle, Polygon, Wall, spline_from_coefficients
from avoidd.guarantees import MAX_COORDINATE_M as MAX_M
from avoidd.guarantees import plain_number

OBSTACLE_KEYS = {
    "wall": {"type", "points", "inside"},
    "polygon": {"type", "points"},
    "spline": {"type", "closed", "segments"},
    "circle": {"type", "center", "radius"},
}


_PLAIN = frozenset((int, float))  # not bool


class ScenarioReader:
    """Typed access to a parsed YAML document with errors that name the file and field."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, field: str, message: str) -> ScenarioError:
        return ScenarioError(f"{self.source}: {field}" if field else self.source, message)

    def mapping(self, value: Any, field: str, allowed: set[str]) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(field, f"must be a mapping, got {type(value).__name__}")
        unknown = sorted(key_name(k) for k in value if k not in allowed)
        if unknown:
            raise self.fail(
                f"{field}.{unknown[0]}" if field else unknown[0],
                f"unknown key (expected one of: {', '.join(sorted(allowed))})",
            )
        return value

    def number(
        self, value: Any, field: str, *, positive: bool = False, non_negative: bool = False, bound: float = MAX_M
    ) -> float:
        """A finite number of magnitude at most `bound` (avoidd.guarantees: coordinates and lengths by default)."""
        v = plain_number(value)
        if v is None:
            raise self.fail(field, f"must be a finite number, got {short_repr(value)}")
        if positive and v <= 0.0:
            raise self.fail(field, f"must be positive, got {v:g}")
        if non_negative and v < 0.0:
            raise self.fail(field, f"must not be negative, got {v:g}")
        if abs(v) > bound:
            raise self.fail(field, f"{v:g} is beyond the plausible bound of {bound:g} in magnitude")
        return v

    def numbers(self, value: Any, field: str, n: int) -> tuple[float, ...]:
        if not isinstance(value, Sequence) or isinstance(value, (str, bytes)) or len(value) != n:
            raise self.fail(field, f"must be a list of {n} numbers, got {value!r}")
        return tuple(self.number(v, f"{field}[{i}]") for i, v in enumerate(value))

    def points(self, value: Any, field: str, minimum: int) -> list[tuple[float, float]]:
        if not isinstance(value, Sequence) or isinstance(value, (str, bytes)):
            raise self.fail(field, f"must be a list of [x, y] points, got {value!r}")
        if len(value) < minimum:
            raise self.fail(field, f"needs at least {minimum} points, got {len(value)}")
        num = _PLAIN
        fast = [
            (p[0], p[1]) for p in value if type(p) is list and len(p) == 2 and type(p[0]) in num and type(p[1]) in num
        ]
        if len(fast) == len(value) and all(abs(x) <= MAX_M and abs(y) <= MAX_M for x, y in fast):  # NaN fails
            return [(float(x), float(y)) for x, y in fast]  # a 100,000-vertex polygon in one pass
        return [self.numbers(p, f"{field}[{i}]", 2) for i, p in enumerate(value)]  # type: ignore[misc]


def parse_obstacles(r: ScenarioReader, raw: Sequence[Any]) -> tuple[Obstacle, ...]:
    """Every entry of `obstacles:`, in order, as `parse_obstacle` reads it, the plain polygons' checks vectorised.

    A world of 10,000 polygons: each ``{type: polygon, points: ...}`` with good points is checked and built
    with the others at once (`avoidd.geometry.bulk`, which builds exactly what `Polygon` builds); every other
    entry, and every polygon the bulk checks decline, is read alone, so the first bad entry is named as before.
    """
    rings: dict[int, list[tuple[float, float]]] = {}
    for i, o in enumerate(raw):
        if type(o) is dict and len(o) == 2 and o.get("type") == "polygon" and "points" in o:
            try:
                rings[i] = r.points(o["points"], f"obstacles[{i}].points", 3)
            except ScenarioError:
                continue  # parse_obstacle names it, in its turn
    xy = np.array([c for ring in rings.values() for p in ring for c in p], dtype=np.float64).reshape(-1, 2)
    starts = np.concatenate(([0], np.cumsum([len(ring) for ring in rings.values()]))).astype(np.int64)
    built = dict(zip(rings, polygons_from_arrays(xy, starts), strict=True))
    out: list[Obstacle] = []
    for i, o in enumerate(raw):
        b = built.get(i)
        out.append(b if b is not None else parse_obstacle(r, o, f"obstacles[{i}]"))
    return tuple(out)


def parse_obstacle(r: ScenarioReader, raw: Any, field: str) -> Obstacle:
    """One entry of `obstacles:` as an Obstacle."""
    if not isinstance(raw, Mapping):
        raise r.fail(field, f"must be a mapping with a type, got {raw!r}")
    kind = raw.get("type")
    if not isinstance(kind, str) or kind not in OBSTACLE_KEYS:
        raise r.fail(f"{field}.type", f"must be one of {', '.join(sorted(OBSTACLE_KEYS))}, got {kind!r}")
    r.mapping(raw, field, OBSTACLE_KEYS[kind])
    for key in sorted(OBSTACLE_KEYS[kind] - {"type"}):
        if key not in raw:
            raise r.fail(f"{field}.{key}", f"is required for a {kind}")
    try:
        if kind == "wall":
            pts = r.points(raw["points"], f"{field}.points", 2)
            if len(pts) != 2:
                raise r.fail(f"{field}.points", f"a wall has exactly 2 points, got {len(pts)}")
            inside = r.numbers(raw["inside"], f"{field}.inside", 2)
            return Wall(pts[0], pts[1], (inside[0], inside[1]))
        if kind == "polygon":
            return Polygon(tuple(r.points(raw["points"], f"{field}.points", 3)))
        if kind == "circle":
            c = r.numbers(raw["center"], f"{field}.center", 2)
            return Circle((c[0], c[1]), r.number(raw["radius"], f"{field}.radius", positive=True))
        closed = raw["closed"]
        if not isinstance(closed, bool):
            raise r.fail(f"{field}.closed", f"must be true or false, got {closed!r}")
        segs = raw["segments"]
        if not isinstance(segs, Sequence) or isinstance(segs, (str, bytes)) or not segs:
            raise r.fail(f"{field}.segments", "must be a non-empty list of [[a1, b1, c1, d1], [a2, b2, c2, d2]]")
        parsed = []
        for i, seg in enumerate(segs):
            f = f"{field}.segments[{i}]"
            if not isinstance(seg, Sequence) or len(seg) != 2:
                raise r.fail(f, f"must be [[a1, b1, c1, d1], [a2, b2, c2, d2]], got {seg!r}")
            parsed.append((r.numbers(seg[0], f"{f}[0]", 4), r.numbers(seg[1], f"{f}[1]", 4)))
        return spline_from_coefficients(parsed, closed)
    except GeometryError as e:
        raise r.fail(field, str(e)) from None
