"""The margin a goal near an obstacle allows (docs/planner.md, P3 "A goal nearer than the margin").

A route ends on a goal (the target, or a point of its arrival disc at GOAL_DISC_SHARE of its radius)
where a witness still keeps r_c + eps + m: the best a state at a goal g can do is to fly past g
tangentially to the nearest obstacle, turning away from it, with the witness r_c beyond g on the
far side, at clearance clr(g) + r_c (for a disc or a straight edge; less round a corner). The
planner's arrival circles ask their centre to clear R + m + mu + rho_p - r_c, with mu = m / 2 and
the chord tolerance tol / 2 = m / 8 inside that, so a goal can end a route with margin m only if

    clr(g) >= eps + NEED m,        NEED = 1 + 1/2 + 1/8 + 1/8 (the last eighth to spare),

and where the freest goal g* (the target, or the disc point away from the nearest obstacle) has
clr(g*) < eps + NEED m, the margin it allows is m' = (clr(g*) - eps) / NEED. It is used only where
it is at least the floor (`PlannerParams.margin_floor_m`, eps / 10 unless chosen): the follower's
tracking budget is e + r_c delta < m' (P1, P7), and below the floor a route would promise a
following the vehicle cannot keep; the supervisor stays the safety filter either way.

Below the floor no route is promised at all (P3 "Below the floor", P7): every state of a route certified
with margin m' is at clr >= eps + m' (its witness, r_c away, clears R + m'), its goal in the arrival disc
too, and clr is 1-Lipschitz, so no point of the disc is farther than clr(T) + a from the obstacles. Where

    clr(T) + a < eps + min(m, m_floor),

no route with a margin of at least the floor ends in the disc, in any graph of routes (`floor_proof`).
"""

from __future__ import annotations

import math
from typing import Protocol

from avoidd.planner.params import PlannerConstants
from avoidd.world import KnownWorld


class Planner(Protocol):
    """What is measured here of a planner (`avoidd.planner.planner.Planner`)."""

    @property
    def constants(self) -> PlannerConstants: ...

    @property
    def world(self) -> KnownWorld: ...

    def point_clearance(self, x: float, y: float, reach_m: float) -> tuple[float, int]: ...


NEED = 1.75  # clr(g) >= eps + NEED m for a goal to end a route with margin m (above)


def freest_goal(
    planner: Planner, target: tuple[float, float], arrival_radius_m: float, share: float
) -> tuple[float, float]:
    """The disc point at `share` of the arrival radius farthest from the obstacle nearest the target (or the target)."""
    k = planner.constants
    _, which = planner.point_clearance(target[0], target[1], k.free_m + k.rho + arrival_radius_m)
    if which < 0 or arrival_radius_m <= 0.0:
        return target
    _, qx, qy = planner.world.obstacles[which].nearest(*target)
    dx, dy = target[0] - qx, target[1] - qy
    dn = math.hypot(dx, dy)
    if dn == 0.0:
        return target
    r = share * arrival_radius_m
    return (target[0] + r * dx / dn, target[1] + r * dy / dn)


def no_goal_holds(planner: Planner, goals: list[tuple[float, float]]) -> bool:
    """No goal can end a route certified with the planner's margin m: each is nearer an obstacle than eps + m + tol / 2.

    Necessary for any route, whatever its last move: the certificate asks the witness at the goal for R + m + tol / 2
    (P4's outer copies), and the witness lies r_c from the goal, so at most clr(g) + r_c from the obstacles.
    """
    k = planner.constants
    need = k.eps + k.margin_m + 0.5 * k.tol
    return all(planner.point_clearance(x, y, need + 1.0)[0] < need for x, y in goals)


def margin_floor_m(k: PlannerConstants) -> float:
    """m_floor: the least margin a route is planned with (`PlannerParams.margin_floor_m`; None: eps / 10), at most m."""
    floor = 0.1 * k.eps if k.params.margin_floor_m is None else k.params.margin_floor_m
    return min(floor, k.margin_m)


def floor_proof(planner: Planner, target: tuple[float, float], arrival_radius_m: float) -> str | None:
    """Why no route with at least the margin floor ends in the arrival disc: clr(T) + a < eps + m_floor; else None.

    Sound for every route, whatever the planner's graph (module docstring): a proof that no feasible route reaches
    the target (`NoRoute.proven`), though a flight that promises nothing (point-and-go) may still graze the disc.
    """
    k = planner.constants
    floor = margin_floor_m(k)
    need = k.eps + floor
    clr, which = planner.point_clearance(target[0], target[1], need + 1.0)
    room = clr + arrival_radius_m - k.eps
    if which < 0 or room >= floor:
        return None
    return (
        f"the arrival disc (a = {arrival_radius_m:.1f} m round a target {clr:.2f} m from obstacles[{which}]) has "
        f"at most {room:.2f} m beyond eps = {k.eps:.2f} m, below the margin floor {floor:.2f} m a route keeps"
    )


def goal_margin(
    planner: Planner, target: tuple[float, float], arrival_radius_m: float, share: float
) -> tuple[float | None, str]:
    """(m', "") where m' = (clr(g*) - eps) / NEED is below the planner's margin and not below the floor; else
    (None, why not: "" where the goal is not what stops the search)."""
    k = planner.constants
    reach = k.eps + NEED * k.margin_m + 1.0
    g = freest_goal(planner, target, arrival_radius_m, share)
    clr = max(planner.point_clearance(target[0], target[1], reach)[0], planner.point_clearance(*g, reach)[0])
    if clr >= k.eps + NEED * k.margin_m:
        return None, ""  # the goal is not what stops the search
    m2 = (clr - k.eps) / NEED
    floor = margin_floor_m(k)
    if m2 >= floor:
        return m2, ""
    return None, (
        f"the freest goal ({share:g} of the arrival radius from the target, away from the obstacle) is {clr:.1f} m "
        f"from it: a margin beyond eps = {k.eps:.1f} m of {max(m2, 0.0):.2f} m at most, below the floor {floor:.2f} m"
    )
