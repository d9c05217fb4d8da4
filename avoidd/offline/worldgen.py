"""Random worlds that satisfy the thesis' assumptions, as scenario documents (tests, benchmarks, campaigns).

Obstacles: circles, convex polygons, non-convex polygons (stars, notched
boxes), closed spline sets and walls, placed so that theorem 3's separation
holds, the start's maneuvers are viable, and the target lies clear of every
obstacle's convex hull (so it can be reached at all). Sometimes the start
heads straight at an obstacle with the target right behind it.

With a wind bound (campaigns' ``--wind MAX_M_S``) each world gets a steady wind of up to
min(MAX, WIND_SHARE U) from any direction and gusts of up to min(GUST_SHARE U, MAX / 4), drawn from
their own generator; the world is then laid out with the wind's radius R_w and separation
(docs/wind.md). Without it a seed draws exactly the world it always did.
"""

from __future__ import annotations

import math
import random

from shapely.geometry import LineString, Point

from avoidd.errors import ScenarioError
from avoidd.files.scenario import Scenario, parse_scenario
from avoidd.sensing.guarantee import required_range_m
from avoidd.vehicle import VehicleLimits
from avoidd.wind.margins import derive
from avoidd.wind.model import Wind

VEHICLES = {
    "aircraft": VehicleLimits(300.0, 0.3, 0.02, 0.01, 27.0),
    "fast_uav": VehicleLimits(60.0, 0.4, 0.05, 0.01, VehicleLimits.default_tolerance_m(60.0, 0.05, 0.01)),
    "copter": VehicleLimits(15.0, 0.5, 0.1, 0.02, VehicleLimits.default_tolerance_m(15.0, 0.1, 0.02)),
}


def _bezier_to_power(p0: float, p1: float, p2: float, p3: float) -> list[float]:
    return [-p0 + 3 * p1 - 3 * p2 + p3, 3 * p0 - 6 * p1 + 3 * p2, -3 * p0 + 3 * p1, p0]


def spline_blob(rng: random.Random, cx: float, cy: float, r: float) -> dict:
    """A closed spline through n points at random radii (non-convex when the radii vary enough)."""
    n = rng.randint(5, 8)
    radii = [r * rng.uniform(0.55, 1.0) for _ in range(n)]
    pts = [
        (cx + radii[i] * math.cos(2 * math.pi * i / n), cy + radii[i] * math.sin(2 * math.pi * i / n)) for i in range(n)
    ]
    segs = []
    for i in range(n):  # Catmull-Rom through the points, as cubic Bezier segments
        p0, p1, p2, p3 = pts[i - 1], pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
        b1 = (p1[0] + (p2[0] - p0[0]) / 6, p1[1] + (p2[1] - p0[1]) / 6)
        b2 = (p2[0] - (p3[0] - p1[0]) / 6, p2[1] - (p3[1] - p1[1]) / 6)
        segs.append([_bezier_to_power(p1[0], b1[0], b2[0], p2[0]), _bezier_to_power(p1[1], b1[1], b2[1], p2[1])])
    return {"type": "spline", "closed": True, "segments": segs}


def random_obstacle(rng: random.Random, cx: float, cy: float, r: float, kinds: tuple[str, ...]) -> dict:
    kind = rng.choice(kinds)
    rot = rng.uniform(0, 2 * math.pi)
    if kind == "circle":
        return {"type": "circle", "center": [cx, cy], "radius": r * rng.uniform(0.4, 1.0)}
    if kind == "convex":
        n = rng.randint(3, 8)
        angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(n))
        pts = [[cx + r * math.cos(a), cy + r * math.sin(a)] for a in angles]
        return {"type": "polygon", "points": pts}
    if kind == "star":
        n = rng.randint(4, 7)
        inner = rng.uniform(0.4, 0.7)
        radius = [r if i % 2 == 0 else inner * r for i in range(2 * n)]
        pts = [
            [cx + radius[i] * math.cos(rot + math.pi * i / n), cy + radius[i] * math.sin(rot + math.pi * i / n)]
            for i in range(2 * n)
        ]
        return {"type": "polygon", "points": pts}
    if kind == "notched":
        w, h = r, r * rng.uniform(0.5, 1.0)
        local = [
            (-w, -h),
            (w, -h),
            (w, h),
            (0.2 * w, h),
            (0.2 * w, -0.2 * h),
            (-0.2 * w, -0.2 * h),
            (-0.2 * w, h),
            (-w, h),
        ]
        c, s = math.cos(rot), math.sin(rot)
        return {"type": "polygon", "points": [[cx + c * x - s * y, cy + s * x + c * y] for x, y in local]}
    return spline_blob(rng, cx, cy, r)


WIND_SHARE = 0.4  # the steady wind is at most this share of the airspeed
GUST_SHARE = 0.1  # the gusts at most this share


def random_wind(seed: int, vehicle: str, max_m_s: float) -> dict:
    """The scenario's `wind:` block for this seed: steady up to min(MAX, 0.4 U), gusts up to min(0.1 U, MAX / 4)."""
    rng = random.Random(f"wind-{seed}")
    u = VEHICLES[vehicle].speed_m_s
    return {
        "speed_m_s": round(rng.uniform(0.0, min(max_m_s, WIND_SHARE * u)), 3),
        "from_deg": round(rng.uniform(0.0, 359.9), 1),
        "gust_m_s": round(rng.uniform(0.0, min(GUST_SHARE * u, 0.25 * max_m_s)), 3),
        "seed": rng.randrange(2**31),
    }


KINDS = ("circle", "convex", "star", "notched", "spline")
HEAD_ON_KINDS = ("circle", "convex", "star", "spline")  # shapes that cover their centre, so the line is blocked


def _draw(
    seed: int,
    vehicle: str,
    n_obstacles: int | None,
    head_on: bool | None,
    wall: bool,
    sensing: bool,
    wind_max_m_s: float | None = None,
    model: str = "objects",
) -> tuple[dict, Scenario] | None:
    """(the scenario document, the parsed scenario) for one seed's draw, or None if it breaks an assumption.

    The wall and the sensing block are drawn after everything else, so
    without them a seed draws exactly the world it always did.
    """
    rng = random.Random(seed)
    lim = VEHICLES[vehicle]
    rc, eps = lim.turn_radius_m, lim.tolerance_m
    sep = 2.0 * (rc + eps)
    speed = lim.speed_m_s  # the slowest ground speed, for the time allowed
    wind = None if wind_max_m_s is None else random_wind(seed, vehicle, wind_max_m_s)
    if wind is not None:  # laid out with the wind's radius and separation (docs/wind.md, section 7)
        wl = derive(lim, Wind.from_meteorological(wind["speed_m_s"], wind["from_deg"], wind["gust_m_s"]))
        rc, eps, sep = wl.turn_radius_m, wl.tolerance_m, wl.separation_m
        speed = wl.ground_speed_min_m_s
    n = rng.randint(1, 6) if n_obstacles is None else n_obstacles
    span = 14.0 * rc
    start = (0.0, 0.0)
    target = (span, rng.uniform(-0.3, 0.3) * span)
    heading = math.atan2(target[1], target[0]) + rng.uniform(-1.0, 1.0)
    obstacles: list[dict] = []
    placed: list[tuple[float, float, float]] = []
    head_on_drawn = head_on if head_on is not None else rng.random() < 0.3
    if head_on_drawn:
        # Straight at an obstacle, the target right behind it.
        d = rng.uniform(3.0, 6.0) * rc
        r = rng.uniform(0.3, 1.2) * rc
        cx, cy = d * math.cos(heading), d * math.sin(heading)
        behind_x = r + rng.uniform(1.5, 3.0) * rc
        behind_y = r + rng.uniform(1.5, 3.0) * rc
        target = (cx + behind_x * math.cos(heading), cy + behind_y * math.sin(heading))
        obstacles.append(random_obstacle(rng, cx, cy, r, HEAD_ON_KINDS))
        placed.append((cx, cy, r))
    tries = 0
    while len(obstacles) < n and tries < 200:
        tries += 1
        r = rng.uniform(0.2, 1.5) * rc
        cx = rng.uniform(0.15, 0.9) * target[0] + rng.uniform(-2, 2) * rc
        cy = rng.uniform(0.15, 0.9) * target[1] + rng.uniform(-3, 3) * rc
        if any(math.hypot(cx - x, cy - y) < r + rr + sep for x, y, rr in placed):
            continue
        near_start = math.hypot(cx - start[0], cy - start[1]) < r + 2.2 * rc
        if near_start or math.hypot(cx - target[0], cy - target[1]) < r + 2.2 * rc:
            continue
        obstacles.append(random_obstacle(rng, cx, cy, r, KINDS))
        placed.append((cx, cy, r))
    name = f"random-{vehicle}-{seed}"
    if wall:
        obstacles.append(random_wall(rng, start, target, placed, rc, sep))
        name += "-wall"
    doc = {
        "name": name,
        "vehicle": {
            "speed_m_s": lim.speed_m_s,
            "max_turn_rate_rad_s": lim.max_turn_rate_rad_s,
            "delay_s": lim.delay_s,
            "step_s": lim.step_s,
            "tolerance_m": "auto" if vehicle != "aircraft" or wind is not None else lim.tolerance_m,
        },
        "start": [start[0], start[1], heading],
        "target": list(target),
        "arrival_radius_m": 0.1 * rc,
        "max_time_s": 8.0 * span / speed,
        "obstacles": obstacles,
    }
    if wind is not None:
        doc["wind"] = wind
        doc["name"] = name = name + "-wind"
    if sensing and model == "ranges":
        doc["sensing"] = ranges_block(rng.uniform(0.0, 1.0), lim, seed)
        doc["name"] = name + "-ranges"
    elif sensing:
        # Section 6.4's guarantee needs a range of at least 2 r_c.
        doc["sensing"] = {"range_m": round(rng.uniform(2.2, 6.0) * rc, 1)}
        doc["name"] = name + "-sensing"
    try:
        sc = parse_scenario(doc, str(doc["name"]))
    except ScenarioError:
        return None
    if head_on_drawn and not LineString([start, sc.target]).intersects(sc.obstacles[0].shape()):
        return None  # the "head-on" obstacle does not block the straight line after all
    # The target must lie clear of every obstacle's hull, by a maneuver's width.
    t = Point(*sc.target)
    if any(o.shape().convex_hull.distance(t) < 2.0 * rc for o in sc.obstacles):
        return None
    return doc, sc


RANGES_NOISE_M = {"aircraft": 1.0, "fast_uav": 0.2, "copter": 0.05}  # a lidar's noise bound, by vehicle scale


def ranges_block(u: float, lim: VehicleLimits, seed: int) -> dict:
    """A `sensing: {model: ranges}` block: the campaign's 72-sector 10 Hz lidar, 2 % dropout, 50 ms latency,
    its range drawn from (R1)'s least (docs/range_sensing.md) to 1.6 times it by u in [0, 1]."""
    noise = next((v for k, v in RANGES_NOISE_M.items() if VEHICLES[k] == lim), 0.05)
    need = required_range_m(lim, 0.1, 0.05, noise)
    return {
        "model": "ranges",
        "sectors": 72,
        "rate_hz": 10.0,
        "range_m": math.ceil(need * (1.0 + 0.6 * u) * 10.0) / 10.0,
        "noise_m": noise,
        "dropout": 0.02,
        "latency_s": 0.05,
        "seed": seed,
    }


def random_wall(
    rng: random.Random,
    start: tuple[float, float],
    target: tuple[float, float],
    placed: list[tuple[float, float, float]],
    rc: float,
    sep: float,
) -> dict:
    """A half plane along the start-target line, beyond every placed obstacle by theorem 3's separation."""
    dx, dy = target[0] - start[0], target[1] - start[1]
    ln = math.hypot(dx, dy)
    ux, uy = dx / ln, dy / ln
    side = rng.choice((-1.0, 1.0))
    nx, ny = -uy * side, ux * side  # from the path towards the wall
    # 1.5 r bounds every drawn shape's reach from its centre (a notched box's corners reach sqrt(2) r).
    reach = max((cx * nx + cy * ny + 1.5 * r + 1.1 * sep for cx, cy, r in placed), default=0.0)
    clear = max(start[0] * nx + start[1] * ny, target[0] * nx + target[1] * ny) + 2.6 * rc
    offset = max(reach, clear) + rng.uniform(0.0, 2.0) * rc
    px, py = offset * nx, offset * ny
    tilt = rng.uniform(-0.1, 0.1)  # not quite parallel
    c, s = math.cos(tilt), math.sin(tilt)
    wx, wy = c * ux - s * uy, s * ux + c * uy
    return {
        "type": "wall",
        "points": [[px, py], [px + ln * wx, py + ln * wy]],
        "inside": [nx, ny],
    }


def random_scenario_doc(
    seed: int,
    vehicle: str = "aircraft",
    n_obstacles: int | None = None,
    head_on: bool | None = None,
    *,
    wall: bool = False,
    sensing: bool = False,
    wind_max_m_s: float | None = None,
    model: str = "objects",
) -> dict | None:
    """The scenario document of random_scenario's world (for writing a scenario file), or None."""
    drawn = _draw(seed, vehicle, n_obstacles, head_on, wall, sensing, wind_max_m_s, model)
    return None if drawn is None else drawn[0]


def random_scenario(
    seed: int, vehicle: str = "aircraft", n_obstacles: int | None = None, head_on: bool | None = None
) -> Scenario | None:
    """A valid random scenario, or None when this seed's draw breaks an assumption."""
    drawn = _draw(seed, vehicle, n_obstacles, head_on, False, False)
    return None if drawn is None else drawn[1]


def random_valid_doc(
    seed: int,
    vehicle: str = "aircraft",
    n_obstacles: int | None = None,
    head_on: bool | None = None,
    *,
    wall: bool = False,
    sensing: bool = False,
    wind_max_m_s: float | None = None,
    model: str = "objects",
) -> tuple[dict, Scenario]:
    """(document, scenario) of the first valid world from seed, seed + 1000003, ... (as random_valid_scenario)."""
    for k in range(100):
        drawn = _draw(seed + k * 1_000_003, vehicle, n_obstacles, head_on, wall, sensing, wind_max_m_s, model)
        if drawn is not None:
            return drawn
    raise RuntimeError(f"no valid world near seed {seed}")


def random_valid_scenario(seed: int, vehicle: str = "aircraft", **kw: object) -> Scenario:
    """The first valid scenario from seed, seed + 10^6, ..."""
    for k in range(100):
        sc = random_scenario(seed + k * 1_000_003, vehicle, **kw)  # type: ignore[arg-type]
        if sc is not None:
            return sc
    raise RuntimeError(f"no valid world near seed {seed}")
