"""The planner's parameters and the constants it derives from the vehicle (docs/planner.md, P0-P4).

>>> from avoidd.vehicle import VehicleLimits
>>> k = PlannerParams().constants(VehicleLimits(300.0, 0.3, 0.02, 0.01, 27.0))
>>> round(k.rc, 6), k.witness_m, k.margin_m
(1000.0, 1040.5, 13.5)
"""

from __future__ import annotations

from dataclasses import dataclass

from avoidd.errors import InputError
from avoidd.vehicle import VehicleLimits

TURN_HEADROOM = 0.1  # the share of the vehicle's own turn-rate limit a route's tightest arc leaves the follower (P6)


def turn_radius_factor_for(omega_max_rad_s: float, vehicle_limit_rad_s: float | None) -> float:
    """rho_p / r_c for a real vehicle (docs/planner.md, P6 "Headroom"): the follower is clamped at omega_max, and the
    vehicle's own turn-rate limit (its autopilot's: WPNAV_ACCEL / U on ArduCopter) may be lower; the route's
    tightest arcs ask U / rho_p <= (1 - h) min(omega_max, omega_vehicle), h = TURN_HEADROOM, so
    f = omega_max / ((1 - h) min(omega_max, omega_vehicle)) (omega_vehicle unknown: omega_max).

    >>> f = turn_radius_factor_for
    >>> round(f(0.25, 0.25), 4), round(f(0.25, 0.956), 4), round(f(0.25, None), 4), round(f(0.25, 0.2), 4)
    (1.1111, 1.1111, 1.1111, 1.3889)
    """
    limit = omega_max_rad_s
    if vehicle_limit_rad_s is not None and 0.0 < vehicle_limit_rad_s < limit:
        limit = vehicle_limit_rad_s
    return omega_max_rad_s / ((1.0 - TURN_HEADROOM) * limit)


@dataclass(frozen=True, slots=True)
class PlannerParams:
    """What a user may choose; everything is in units of the vehicle's own figures unless named in metres.

    margin_m: m of P1, the witness clearance beyond r_c + eps (None: eps / 2).
    turn_radius_factor: rho_p / r_c for the circles the route turns on (P3), >= 1.
    split_depth: how many times a piece whose witness changes side is halved (P4).
    max_expansions: the search's budget of expanded states per plan (P5).
    corridor_rc: the start-target corridor's half width, in r_c, whose obstacles seed the graph (P5).
    margin_floor_m: the least margin a route may be planned with where its goal allows less than m (P3,
    `goalmargin.py`; None: eps / 10).
    repair_slack: a repair after a local change is a weighted search, f = g + (1 + slack) h, so its route is
    within (1 + slack) of the shortest chain through its graph (P5 "Repair").
    """

    margin_m: float | None = None
    turn_radius_factor: float = 1.0
    split_depth: int = 4
    max_expansions: int = 4000
    corridor_rc: float = 3.0
    margin_floor_m: float | None = None
    repair_slack: float = 0.05

    def __post_init__(self) -> None:
        if self.margin_m is not None and not self.margin_m > 0.0:
            raise InputError("planner.margin_m", f"must be positive, got {self.margin_m!r}")
        if not self.turn_radius_factor >= 1.0:
            raise InputError("planner.turn_radius_factor", f"must be at least 1, got {self.turn_radius_factor!r}")
        if not self.repair_slack >= 0.0:
            raise InputError("planner.repair_slack", f"must be zero or positive, got {self.repair_slack!r}")

    def constants(self, limits: VehicleLimits) -> PlannerConstants:
        rc = limits.turn_radius_m
        eps = limits.tolerance_m
        m = 0.5 * eps if self.margin_m is None else self.margin_m
        mu = 0.5 * m
        rho = self.turn_radius_factor * rc
        return PlannerConstants(
            rc=rc,
            eps=eps,
            rho=rho,
            margin_m=m,
            mu=mu,
            tol=0.25 * m,
            witness_m=rc + eps + m,
            tight_m=eps + m + mu,
            free_m=rc + eps + m + mu + (rho - rc),
            speed=limits.speed_m_s,
            params=self,
        )


@dataclass(frozen=True, slots=True)
class PlannerConstants:
    """Derived once per plan: r_c, eps, rho_p, m, mu, the chord tolerance, and the distances of P3-P4.

    witness_m = R + m = r_c + eps + m: the clearance every witness keeps (P1).
    tight_m = eps + m + mu: how close a tight vertex circle passes a vertex (P3).
    free_m = R + m + mu + rho_p - r_c: how far a free circle's centre lies from its edge (P3).
    """

    rc: float
    eps: float
    rho: float
    margin_m: float
    mu: float
    tol: float

    @property
    def grown_m(self) -> float:
        """How far the fast certificate grows obstacles: R + m plus the arcs' chord sagitta (at most tol / 2)."""
        return self.witness_m + 0.5 * self.tol

    witness_m: float
    tight_m: float
    free_m: float
    speed: float
    params: PlannerParams
