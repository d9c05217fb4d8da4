"""The circles a route may turn on round an obstacle (docs/planner.md, P3).

From the obstacle's planning outline (a counter-clockwise polygon containing it), at each convex
vertex v with outward edge normals n_1, n_2 and bisector b:

* tight vertex circles, centre v - (rho_p - c) b, c = eps + m + mu: the vehicle passes v at c,
  its outer witness at r_c + c >= r_c + eps + m + mu;
* free circles, centres v + (R + m + mu + rho_p - r_c) n_j: their inner witness is clear of edge j.

At each reflex vertex a free circle on the bisector, at that distance from both edges' lines.
Discs get the same around their centre in eight directions, and the concentric circle of
radius a + c when it is at least rho_p. Every circle comes in both directions. Free circles whose
centre is too near their own obstacle to ever witness are left out.

*Arrival circles* (`arrival_circles`) end a route at a goal with a heading of its own: circles
through the goal, centres g + rho_p u for directions u, kept where the centre clears every
obstacle by R + m + mu + rho_p - r_c (their inner witness then clears them all along the circle).
A goal near an obstacle can only be approached along it (the target 199 m in front of figure
7.1's wall: its heading must be within about 33 degrees of the wall's), and walls, which give no
vertex circles, give no other way to turn onto that heading.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import shapely
from shapely.geometry import Polygon as ShapelyPolygon

from avoidd.geometry.measurement import signed_area
from avoidd.geometry.obstacles import Circle, Obstacle, Polygon, Spline, Wall
from avoidd.planner.clearance import Clearance
from avoidd.planner.params import PlannerConstants

OUTLINE_MAX_VERTICES = 24  # an outline with more vertices is simplified (and grown to keep containing it)
DISC_DIRECTIONS = 8
ARRIVAL_DIRECTIONS = 16  # directions sampled round a goal for its arrival circles
ARRIVAL_KEEP = 8  # ... the best kept (the freest centres) for a single goal, both senses each
ARRIVAL_KEEP_RING = 2  # ... and for each point of an arrival disc
CircleSpec = tuple[float, float, float, int]  # centre x, centre y, radius, direction
InnerRing = tuple[tuple[float, float, float, float], list[tuple[float, float]]]  # its box, its vertices
INNER_RING_MAX_VERTICES = 48


def outline(o: Obstacle, k: PlannerConstants) -> list[tuple[float, float]]:
    """A counter-clockwise polygon containing the obstacle, with at most OUTLINE_MAX_VERTICES vertices."""
    if isinstance(o, Polygon) and len(o.points) <= OUTLINE_MAX_VERTICES:
        ring = list(o.points)
    else:
        g = o.outer_shape() if isinstance(o, Spline) else o.shape()
        if not isinstance(g, ShapelyPolygon) or g.area <= 0.0:
            g = shapely.buffer(o.shape(), 0.01 * k.rc)  # an open curve: a thin polygon round it
        tol = 0.05 * k.rc
        ring = []
        for _ in range(12):
            s = shapely.buffer(shapely.simplify(g, tol), tol, join_style="mitre", mitre_limit=2.0)
            if isinstance(s, ShapelyPolygon):
                ring = [tuple(p) for p in shapely.get_coordinates(s.exterior)[:-1].tolist()]
                if len(ring) <= OUTLINE_MAX_VERTICES:
                    break
            tol *= 1.6
    xs = np.array([p[0] for p in ring])
    ys = np.array([p[1] for p in ring])
    if len(ring) >= 3 and signed_area(xs, ys) < 0.0:
        ring.reverse()
    return ring  # type: ignore[return-value]


def circles_for(o: Obstacle, k: PlannerConstants) -> list[CircleSpec]:
    """Every candidate circle of one obstacle (none for a wall)."""
    if isinstance(o, Wall):
        return []
    if isinstance(o, Circle):
        return _disc(o, k)
    return _ring(outline(o, k), o, k)


def lineups(o: Obstacle, k: PlannerConstants) -> list[tuple[float, float, float, float]]:
    """The free circles' centres beside the obstacle, each with the direction of its edge (x, y, ux, uy).

    A free circle lies at the free distance from the edge beside a convex vertex (or, round a disc,
    from the disc in eight directions; u = 0 there). u is the unit vector along the edge from the vertex
    towards the edge: the line through the centre along u is where a witness runs beside that edge.
    They matter where another obstacle is near (a passage: the witness must run along that line, and
    enter it along it); the search adds them, and circles on the line before the vertex, only there
    (`passage_circles`, when an obstacle joins the search's graph).
    """
    if isinstance(o, Wall):
        return []
    if isinstance(o, Circle):
        (ox, oy), a = o.center, o.radius
        d = a + k.free_m
        return [
            (
                ox + d * math.cos(2 * math.pi * j / DISC_DIRECTIONS),
                oy + d * math.sin(2 * math.pi * j / DISC_DIRECTIONS),
                0.0,
                0.0,
            )
            for j in range(DISC_DIRECTIONS)
        ]
    ring = outline(o, k)
    out = []
    n = len(ring)
    for i in range(n):
        (x0, y0), (x1, y1), (x2, y2) = ring[i - 1], ring[i], ring[(i + 1) % n]
        l1, l2 = math.hypot(x1 - x0, y1 - y0), math.hypot(x2 - x1, y2 - y1)
        if l1 == 0.0 or l2 == 0.0 or (x1 - x0) * (y2 - y1) - (y1 - y0) * (x2 - x1) <= 0.0:
            continue
        for (ux, uy), (nx, ny) in (
            (((x0 - x1) / l1, (y0 - y1) / l1), ((y1 - y0) / l1, -(x1 - x0) / l1)),
            (((x2 - x1) / l2, (y2 - y1) / l2), ((y2 - y1) / l2, -(x2 - x1) / l2)),
        ):
            fx, fy = x1 + k.free_m * nx, y1 + k.free_m * ny
            if _free_ok(o, fx, fy, k):
                out.append((fx, fy, ux, uy))
    return out


def _both(cx: float, cy: float, r: float) -> list[CircleSpec]:
    return [(cx, cy, r, 1), (cx, cy, r, -1)]


def _free_ok(o: Obstacle, x: float, y: float, k: PlannerConstants) -> bool:
    """A free circle's centre must itself clear its obstacle by the witness distance (else it never witnesses)."""
    return o.distance(x, y, k.witness_m) >= k.witness_m + (k.rho - k.rc) - 1e-6 * k.rc


def _disc(o: Circle, k: PlannerConstants) -> list[CircleSpec]:
    (ox, oy), a = o.center, o.radius
    out: list[CircleSpec] = []
    if a + k.tight_m >= k.rho:
        out += _both(ox, oy, a + k.tight_m)
    for j in range(DISC_DIRECTIONS):
        ux, uy = math.cos(2 * math.pi * j / DISC_DIRECTIONS), math.sin(2 * math.pi * j / DISC_DIRECTIONS)
        if a + k.tight_m < k.rho:
            d = a + k.tight_m - k.rho
            out += _both(ox + d * ux, oy + d * uy, k.rho)
    return out


def _ring(ring: list[tuple[float, float]], o: Obstacle, k: PlannerConstants) -> list[CircleSpec]:
    out: list[CircleSpec] = []
    n = len(ring)
    for i in range(n):
        (x0, y0), (x1, y1), (x2, y2) = ring[i - 1], ring[i], ring[(i + 1) % n]
        l1, l2 = math.hypot(x1 - x0, y1 - y0), math.hypot(x2 - x1, y2 - y1)
        if l1 == 0.0 or l2 == 0.0:
            continue
        # outward normals of a counter-clockwise ring's edges into and out of the vertex
        n1 = ((y1 - y0) / l1, -(x1 - x0) / l1)
        n2 = ((y2 - y1) / l2, -(x2 - x1) / l2)
        bx, by = n1[0] + n2[0], n1[1] + n2[1]
        bl = math.hypot(bx, by)
        if bl < 1e-9:
            continue  # a spike folded back on itself
        bx, by = bx / bl, by / bl
        cross = (x1 - x0) * (y2 - y1) - (y1 - y0) * (x2 - x1)
        if cross > 0.0:  # convex vertex
            d = k.rho - k.tight_m
            out += _both(x1 - d * bx, y1 - d * by, k.rho)
        elif cross < 0.0:  # reflex vertex: the free wedge's bisector
            cos_half = bx * n1[0] + by * n1[1]
            if cos_half > 1e-3:
                d = k.free_m / cos_half
                fx, fy = x1 + d * bx, y1 + d * by
                if _free_ok(o, fx, fy, k):
                    out += _both(fx, fy, k.rho)
    return out


def inner_ring(o: Obstacle, k: PlannerConstants) -> InnerRing:
    """A polygon inside the obstacle (or within its error bound), and its box: a segment that crosses it meets
    the obstacle, so a route through it can be refused without measuring. Empty for walls."""
    ring: list[tuple[float, float]] = []
    if isinstance(o, Circle):
        (cx, cy), a = o.center, o.radius
        ring = [(cx + a * math.cos(2 * math.pi * q / 8), cy + a * math.sin(2 * math.pi * q / 8)) for q in range(8)]
    elif isinstance(o, Polygon) and len(o.points) <= INNER_RING_MAX_VERTICES:
        ring = list(o.points)
    elif not isinstance(o, Wall):
        g = o.shape()
        tol = 0.02 * k.rc
        for _ in range(8):
            s = shapely.simplify(shapely.buffer(g, -tol), 0.5 * tol)
            parts = [p for p in getattr(s, "geoms", [s]) if isinstance(p, ShapelyPolygon) and not p.is_empty]
            if not parts:
                break
            big = max(parts, key=lambda p: p.area)
            ring = [tuple(q) for q in shapely.get_coordinates(big.exterior)[:-1].tolist()]  # type: ignore[misc]
            if len(ring) <= INNER_RING_MAX_VERTICES:
                break
            tol *= 1.6
        else:
            ring = []
    if len(ring) < 3:
        return ((0.0, 0.0, 0.0, 0.0), [])
    xs, ys = [p[0] for p in ring], [p[1] for p in ring]
    return ((min(xs), min(ys), max(xs), max(ys)), ring)


def passage_circles(
    clearance: Clearance, i: int, o: Obstacle, k: PlannerConstants, target: tuple[float, float]
) -> list[CircleSpec]:
    """Free circles beside obstacle i where another obstacle makes a passage, and circles to line up with it.

    A witness enters the strip of a passage only along it (the strip is as narrow as the passage is
    wider than 2 (R + m)), so a route needs the free circles at the passage's corners and circles
    on the strip's line outside it (P3): at r_c and 2 r_c before the vertex. Where no other
    obstacle comes within free_m + R of a free circle's centre, neither is needed; nor where the
    target is not within r_c of the obstacle (a route must end beside it there).
    """
    world = clearance.world
    reach = k.free_m + k.witness_m
    tx, ty = target
    # the target beside the obstacle is a narrow place too: a route must end beside the obstacle there
    by_target = o.distance(tx, ty, k.rc) < k.rc
    b = world.bounds_of(i)
    if all(math.isfinite(v) for v in b) and not by_target:
        others = [j for j in clearance.near(b, k.free_m + reach) if j != i]
        if not others:
            return []  # alone: no passage beside it
    out: list[CircleSpec] = []
    # Where routes turn on rho_p > r_c (the daemon's headroom, P6), a free circle's inner witness is a circle of
    # radius rho_p - r_c, which a passage's strip (w - 2 (R + m) wide) may not hold: the passage's circles of radius
    # r_c (a stationary inner witness) are offered too, so a passage open to the vehicle stays open to the route.
    ks = [k] if k.rho <= k.rc else [k, dataclasses.replace(k, rho=k.rc, free_m=k.free_m - (k.rho - k.rc))]
    for kk in ks:
        for fx, fy, ux, uy in lineups(o, kk):
            near = [j for j in world.near(fx, fy, reach) if j != i]
            passage = any(world.obstacles[j].distance(fx, fy) < reach for j in near)
            # (the r_c circles for a passage only: beside the target the rho_p circles keep the headroom, P6)
            if not (passage or kk is k and by_target and math.hypot(fx - tx, fy - ty) < reach):
                continue
            out += [(fx, fy, kk.rho, 1), (fx, fy, kk.rho, -1)]
            if ux == 0.0 and uy == 0.0:
                continue
            for d in (kk.rc, 2.0 * kk.rc):
                cx, cy = fx - d * ux, fy - d * uy
                if all(world.obstacles[j].distance(cx, cy) >= kk.free_m for j in world.near(cx, cy, kk.free_m)):
                    out += [(cx, cy, kk.rho, 1), (cx, cy, kk.rho, -1)]
    return out


def arrival_circles(
    goal: tuple[float, float],
    k: PlannerConstants,
    clearance: Callable[[float, float], float],
    keep: int = ARRIVAL_KEEP,
    away: tuple[float, float] | None = None,
) -> list[CircleSpec]:
    """Circles through `goal` whose whole circle is witnessed by its centre (P3's arrival circles).

    `clearance(x, y)` is a point's distance to the obstacles (capped at any value beyond the need);
    `away`, when given, is the unit direction from the nearest obstacle to the goal, sampled first (the
    freest centre). The `keep` freest centres that clear R + m + mu + rho_p - r_c are kept.
    """
    need = k.free_m
    dirs = [(math.cos(2 * math.pi * j / ARRIVAL_DIRECTIONS), math.sin(2 * math.pi * j / ARRIVAL_DIRECTIONS))
            for j in range(ARRIVAL_DIRECTIONS)]  # fmt: skip
    if away is not None:
        dirs.insert(0, away)
    scored = []
    for ux, uy in dirs:
        cx, cy = goal[0] + k.rho * ux, goal[1] + k.rho * uy
        d = clearance(cx, cy)
        if d >= need:
            scored.append((-d, cx, cy))
    scored.sort()
    out: list[CircleSpec] = []
    for _, cx, cy in scored[:keep]:
        out += _both(cx, cy, k.rho)
    return out


def segment_crosses_ring(line: tuple[float, float, float, float], ring: list[tuple[float, float]]) -> bool:
    """Does the segment properly cross an edge of the ring (a closed polygon)?"""
    ax, ay, bx, by = line
    dx, dy = bx - ax, by - ay
    lo_x, hi_x = (ax, bx) if ax < bx else (bx, ax)
    lo_y, hi_y = (ay, by) if ay < by else (by, ay)
    n = len(ring)
    px, py = ring[-1]
    for q in range(n):
        qx, qy = ring[q]
        if not (max(px, qx) < lo_x or min(px, qx) > hi_x or max(py, qy) < lo_y or min(py, qy) > hi_y):
            d1 = dx * (py - ay) - dy * (px - ax)
            d2 = dx * (qy - ay) - dy * (qx - ax)
            if (d1 > 0.0) != (d2 > 0.0) and d1 != 0.0 and d2 != 0.0:
                ex, ey = qx - px, qy - py
                d3 = ex * (ay - py) - ey * (ax - px)
                d4 = ex * (by - py) - ey * (bx - px)
                if (d3 > 0.0) != (d4 > 0.0) and d3 != 0.0 and d4 != 0.0:
                    return True
        px, py = qx, qy
    return False
