"""Seeded world families where arriving is the hard part: the planner's liveness tests and benchmark (#11).

Every family builds scenario documents (as `worldgen` does) that satisfy the thesis' assumptions
(theorem 3's separation, viable start maneuvers, the target clear of every obstacle), for the
vehicles of `worldgen.VEHICLES` or any other `VehicleLimits` (every length in r_c and eps of the vehicle given):

* ``u_trap``: a U whose opening faces the vehicle, across the track, the target behind it (where
  point-and-go and the supervisor fly figure-eights for ever);
* ``maze``: bars across the track, each passable only round one end, the ends alternating;
* ``close_target``: the target beside an obstacle, from twice r_c down to a fraction of eps + m
  (then only the arrival disc can be reached with the margin). Its arrival disc (0.1 r_c) keeps at
  least 0.1 r_c - 0.7 eps beyond eps, not below the margin floor eps / 10 where eps <= 0.125 r_c
  (the vehicles of `worldgen`), so every such draw has a feasible route (docs/planner.md, P3 "Below
  the floor"); with a larger eps, or scaled to another vehicle's, it may not, and
  tests/daemon/test_route_families.py says which (`feasible`);
* ``passage``: two long blocks with a gap just wider than 2 (r_c + eps) on the track;
* ``mapped_u``: a U trap in a partially known world whose sensing range is short, so the trap is
  seen only from inside or near its mouth.

`family(name, seed, vehicle)` returns (document, scenario); the same seed gives the same world.
`family(name, seed, label, limits=...)` draws it for other limits (a flown vehicle's own r_c and eps), `label`
naming them in the seed and the world's name.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable

from avoidd.errors import ScenarioError
from avoidd.files.scenario import Scenario, parse_scenario
from avoidd.offline.worldgen import VEHICLES
from avoidd.vehicle import VehicleLimits

FAMILIES = ("u_trap", "maze", "close_target", "passage", "mapped_u")
Point = tuple[float, float]


def _place(points: list[Point], angle: float, dx: float, dy: float) -> list[list[float]]:
    c, s = math.cos(angle), math.sin(angle)
    return [[dx + c * x - s * y, dy + s * x + c * y] for x, y in points]


def _box(x0: float, y0: float, x1: float, y1: float) -> list[Point]:
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def _doc(
    lim: VehicleLimits, name: str, start: list[float], target: Point, obstacles: list[dict], time_rc: float
) -> dict:
    rc = lim.turn_radius_m
    return {
        "name": name,
        "mission": "route",
        "vehicle": {
            "speed_m_s": lim.speed_m_s,
            "max_turn_rate_rad_s": lim.max_turn_rate_rad_s,
            "delay_s": lim.delay_s,
            "step_s": lim.step_s,
            "tolerance_m": lim.tolerance_m,
        },
        "start": start,
        "target": [target[0], target[1]],
        "arrival_radius_m": 0.1 * rc,
        "max_time_s": time_rc * rc / lim.speed_m_s,
        "obstacles": obstacles,
    }


def u_polygon(width: float, depth: float, wall: float) -> list[Point]:
    """A U in its own frame: the mouth at x = 0 facing -x, the cavity width x depth, walls `wall` thick."""
    w, big = 0.5 * width, 0.5 * width + wall
    outer = [(0.0, -big), (depth + wall, -big), (depth + wall, big), (0.0, big)]
    return outer + [(0.0, w), (depth, w), (depth, -w), (0.0, -w)]


def u_trap(rng: random.Random, lim: VehicleLimits) -> dict:
    rc = lim.turn_radius_m
    width, depth, wall = rng.uniform(2.6, 4.0) * rc, rng.uniform(1.5, 3.5) * rc, rng.uniform(0.3, 0.8) * rc
    gap, behind = rng.uniform(3.0, 6.0) * rc, rng.uniform(2.0, 4.0) * rc
    tilt, offset = rng.uniform(-0.3, 0.3), rng.uniform(-0.25, 0.25) * width
    u = _place(u_polygon(width, depth, wall), tilt, gap, offset)
    back = gap + (depth + wall) * math.cos(tilt)
    target = (back + behind, offset + rng.uniform(-0.5, 0.5) * rc)
    heading = math.atan2(target[1], target[0]) + rng.uniform(-0.15, 0.15)
    return _doc(lim, "u_trap", [0.0, 0.0, heading], target, [{"type": "polygon", "points": u}], 80.0)


def maze(rng: random.Random, lim: VehicleLimits) -> dict:
    rc, sep = lim.turn_radius_m, 2.0 * (lim.turn_radius_m + lim.tolerance_m)
    x = rng.uniform(3.0, 5.0) * rc
    side = rng.choice((-1.0, 1.0))
    obstacles = []
    for _ in range(rng.randint(2, 4)):
        thick, length, past = rng.uniform(0.2, 0.6) * rc, rng.uniform(3.0, 6.0) * rc, rng.uniform(0.5, 1.5) * rc
        y0, y1 = sorted((-side * past, side * (length - past)))
        obstacles.append({"type": "polygon", "points": [list(p) for p in _box(x, y0, x + thick, y1)]})
        x += thick + sep + rng.uniform(0.3, 1.5) * rc
        side = -side
    target = (x + rng.uniform(1.5, 3.0) * rc, rng.uniform(-1.0, 1.0) * rc)
    heading = math.atan2(target[1], target[0]) + rng.uniform(-0.3, 0.3)
    return _doc(lim, "maze", [0.0, 0.0, heading], target, obstacles, 80.0)


def close_target(rng: random.Random, lim: VehicleLimits) -> dict:
    rc, eps = lim.turn_radius_m, lim.tolerance_m
    a = rng.uniform(0.5, 1.5) * rc
    cx = rng.uniform(5.0, 8.0) * rc
    clear = eps * 1.5 * rng.uniform(0.2, 1.0) if rng.random() < 0.4 else rng.uniform(1.5 * eps, 2.0 * rc)
    phi = rng.uniform(-math.pi, math.pi)
    if rng.random() < 0.5:
        obstacle = {"type": "circle", "center": [cx, 0.0], "radius": a}
        target = (cx + (a + clear) * math.cos(phi), (a + clear) * math.sin(phi))
    else:
        n = rng.randint(4, 7)
        rot = rng.uniform(0.0, math.pi)
        pts = [(a * math.cos(rot + 2 * math.pi * j / n), a * math.sin(rot + 2 * math.pi * j / n)) for j in range(n)]
        j = rng.randrange(n)
        (x0, y0), (x1, y1) = pts[j], pts[(j + 1) % n]
        ln = math.hypot(x1 - x0, y1 - y0)
        nx, ny = (y1 - y0) / ln, -(x1 - x0) / ln  # outward for a counter-clockwise ring
        f = rng.uniform(0.2, 0.8)
        target = (cx + x0 + f * (x1 - x0) + clear * nx, y0 + f * (y1 - y0) + clear * ny)
        obstacle = {"type": "polygon", "points": [[cx + x, y] for x, y in pts]}
    heading = math.atan2(target[1], target[0]) + rng.uniform(-0.5, 0.5)
    return _doc(lim, "close_target", [0.0, 0.0, heading], target, [obstacle], 60.0)


def passage(rng: random.Random, lim: VehicleLimits) -> dict:
    rc, eps = lim.turn_radius_m, lim.tolerance_m
    width = 2.0 * (rc + eps) + rng.uniform(1.5, 3.0) * eps
    x0, length = rng.uniform(4.0, 6.0) * rc, rng.uniform(3.0, 6.0) * rc
    tall = rng.uniform(4.0, 7.0) * rc
    lo, hi = -0.5 * width, 0.5 * width
    blocks = [_box(x0, lo - tall, x0 + length, lo), _box(x0, hi, x0 + length, hi + tall)]
    tilt = rng.uniform(-0.3, 0.3)
    obstacles = [{"type": "polygon", "points": _place(b, tilt, 0.0, 0.0)} for b in blocks]
    end = x0 + length + rng.uniform(2.0, 4.0) * rc
    target = (end * math.cos(tilt), end * math.sin(tilt))
    heading = tilt + rng.uniform(-0.3, 0.3)
    doc = _doc(lim, "passage", [0.0, 0.0, heading], target, obstacles, 60.0)
    doc["passage"] = {"x0": x0, "x1": x0 + length, "width": width, "tilt": tilt}  # for the test: where it is
    return doc


def mapped_u(rng: random.Random, lim: VehicleLimits) -> dict:
    doc = u_trap(rng, lim)
    doc["name"] = "mapped_u"
    doc["sensing"] = {"range_m": round(rng.uniform(2.2, 3.0) * lim.turn_radius_m, 1)}
    return doc


BUILDERS: dict[str, Callable[[random.Random, VehicleLimits], dict]] = {
    "u_trap": u_trap,
    "maze": maze,
    "close_target": close_target,
    "passage": passage,
    "mapped_u": mapped_u,
}


def family(name: str, seed: int, vehicle: str, limits: VehicleLimits | None = None) -> tuple[dict, Scenario]:
    """(document, scenario) of the first valid draw from seed, seed + 1000003, ... of one family.

    `vehicle` names a vehicle of `worldgen.VEHICLES`, or, with `limits`, labels those limits (in the seed and
    the world's name): the world is then drawn in the limits' own r_c and eps.
    """
    lim = VEHICLES[vehicle] if limits is None else limits
    for k in range(100):
        rng = random.Random(f"{name}-{vehicle}-{seed + k * 1_000_003}")
        doc = BUILDERS[name](rng, lim)
        doc["name"] = f"{doc['name']}-{vehicle}-{seed}"
        extra = doc.pop("passage", None)
        try:
            sc = parse_scenario(doc, doc["name"])
        except ScenarioError:
            continue
        if extra is not None:
            doc["passage"] = extra
        return doc, sc
    raise RuntimeError(f"no valid {name} world near seed {seed}")
