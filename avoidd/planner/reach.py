"""Where no route can go: the proofs behind `NoRoute.proven` (docs/planner.md, P7, "No route").

The supervisor lets the vehicle be only where a maneuver centre is viable: at every tick one of
its two centres lies in F = {c : clr(c) > R}, R = r_c + eps (eq. 5.5-5.6), and the vehicle is
r_c from it. So:

1. **The target's neighbourhood.** A tick's state within the arrival radius a of the target T has
   a viable centre within r_c + a of T. Between ticks the vehicle is within U tau / 2 of a tick's
   state. If F has no point within r_c + a + U tau / 2 of T, no flight arrives, from anywhere
   (`target_proof`): the target inside an obstacle, or in the margin of one so that no maneuver
   centre can be viable near it. This needs no start, so it runs before flight.
2. **Cut off from the start.** A centre moves with the vehicle: in one tick by at most
   U tau (1 + r_c omega_max / U) = 2 U tau. The witness may also change side, but only at a tick
   where both centres are viable, 2 r_c apart. So the centres a flight can ever use lie in the
   components of F linked to the start's by gaps of at most 2 r_c + 2 U tau; if none of those
   comes within r_c + a + U tau / 2 of T, no flight from this start arrives (`cut_off_proof`):
   a target inside a cavity whose mouth no maneuver circle fits through.

Both are computed on an outer approximation of F (so a proof is never wrong, though it may miss
one): each obstacle's shape (which lies inside the obstacle as the supervisor measures it)
grown by R with GEOS's chords, which lie inside the true offset, and walls as their half-planes
clipped to WALL_EXTENT_M (the free space round a clipped end only adds connections).
"""

from __future__ import annotations

import math

import shapely
from shapely.geometry.base import BaseGeometry
from shapely.strtree import STRtree

from avoidd.geometry.obstacles import WALL_EXTENT_M
from avoidd.vehicle import VehicleLimits, VehicleState
from avoidd.world import KnownWorld

QUAD_SEGS = 8  # chords per quarter circle of a grown obstacle (inside the true offset: sound)


def reach_m(limits: VehicleLimits, arrival_radius_m: float) -> float:
    """r_c + a + U tau / 2: how near the target a viable centre must be for a flight to arrive."""
    return limits.turn_radius_m + arrival_radius_m + 0.5 * limits.speed_m_s * limits.step_s


def _grown(world: KnownWorld, indices: tuple[int, ...] | range, limits: VehicleLimits) -> BaseGeometry:
    r = limits.turn_radius_m + limits.tolerance_m
    shapes = [world.obstacles[i].shape() for i in indices]
    return shapely.union_all(shapely.buffer(shapes, r, quad_segs=QUAD_SEGS)) if shapes else shapely.Polygon()


def target_proof(
    world: KnownWorld, limits: VehicleLimits, target: tuple[float, float], arrival_radius_m: float
) -> str | None:
    """Why no flight can arrive from anywhere (case 1 of the module docstring), or None when that is not proven."""
    tx, ty = target
    reach = reach_m(limits, arrival_radius_m)
    r = limits.turn_radius_m + limits.tolerance_m
    near = world.near(tx, ty, reach + r)
    for i in near:
        if world.obstacles[i].distance(tx, ty) <= 0.0:
            return f"the target lies inside obstacles[{i}]"
    if not near:
        return None
    # circumscribed (its chords outside the true disc), so no free point of the disc is missed
    disc = shapely.Point(tx, ty).buffer(reach / math.cos(math.pi / (4 * QUAD_SEGS)), quad_segs=QUAD_SEGS)
    if shapely.difference(disc, _grown(world, near, limits)).area > 0.0:
        return None
    names = ", ".join(f"obstacles[{i}]" for i in near[:3]) + (", ..." if len(near) > 3 else "")
    return (
        f"no maneuver centre within r_c + a + U tau / 2 = {reach:.1f} m of the target clears r_c + eps = {r:.1f} m "
        f"from {names}: the supervisor never lets the vehicle within the arrival radius"
    )


def free_space(world: KnownWorld, limits: VehicleLimits) -> list[BaseGeometry]:
    """The components of the outer approximation of F (the plane within 3 WALL_EXTENT_M less the grown obstacles)."""
    e = 3.0 * WALL_EXTENT_M
    box = shapely.box(-e, -e, e, e)
    free = shapely.difference(box, _grown(world, range(len(world.obstacles)), limits))
    return [g for g in getattr(free, "geoms", [free]) if not g.is_empty]


def cut_off_proof(
    components: list[BaseGeometry],
    limits: VehicleLimits,
    start: VehicleState,
    target: tuple[float, float],
    arrival_radius_m: float,
) -> str | None:
    """Why no flight from `start` (an effect state) can arrive (case 2 of the module docstring), or None."""
    if not components:
        return None
    rc, u_tau = limits.turn_radius_m, limits.speed_m_s * limits.step_s
    tree = STRtree(components)
    sx, sy, th = start
    frontier: set[int] = set()
    for side in (1, -1):
        c = shapely.Point(sx - side * rc * math.sin(th), sy + side * rc * math.cos(th))
        frontier.update(int(j) for j in tree.query(c, predicate="intersects"))
    if not frontier:
        return None  # neither start centre is in F (a degraded state): nothing to reason from
    linked = set(frontier)
    while frontier:
        k = frontier.pop()
        for j in tree.query(components[k], predicate="dwithin", distance=2.0 * rc + 2.0 * u_tau):
            if int(j) not in linked:
                linked.add(int(j))
                frontier.add(int(j))
    reach = reach_m(limits, arrival_radius_m)
    t = shapely.Point(*target)
    if any(shapely.dwithin(components[k], t, reach) for k in linked):
        return None
    return (
        f"every maneuver centre a flight from here can reach lies more than r_c + a + U tau / 2 = {reach:.1f} m "
        "from the target (its free space is cut off: no maneuver circle fits through the way in)"
    )
