"""The skirt: while a maneuver is active, the turn rate closest to the mission's that keeps it viable.

Step 4 of `avoidd.supervisor.supervisor`: the full turn at omega_max of the
active maneuver (definition 24) keeps x+ on the maneuver circle of x_e, so it
is viable whenever the maneuver is (theorem 1); between it and the mission's
rate the viability boundary is found by regula falsi, and the command slews
towards the mission by at most SKIRT_SLEW omega_max per tick. So the vehicle
turns only as far as it must and then skirts the obstacle at the margin
instead of flying a full circle beside it.
"""

from __future__ import annotations

from avoidd.supervisor.guards import center, side_clearance
from avoidd.supervisor.memory import VIABLE_M, Constants
from avoidd.vehicle import VehicleLimits, VehicleState, arc
from avoidd.wind.margins import TrackMargins
from avoidd.world import KnownWorld, bbox_distance

SKIRT_STEPS = 6  # at most this many trial rates per tick when skirting an obstacle
# While skirting, the command moves towards the mission's by at most this share of omega_max
# per tick (see skirt_command).
SKIRT_SLEW = 0.125


def skirt_command(
    world: KnownWorld,
    lim: VehicleLimits,
    k: Constants,
    eff: VehicleState,
    u_m: float,
    u_m_c: float,
    side: int,
    hood: tuple[int, ...],
    horizon_m: float,
    last: tuple[float, float] | None,
    prev_cmd_rad_s: float,
    wind: TrackMargins | None = None,
    tick_m: tuple[float, float, float] | None = None,
    margin_m: float = 0.0,
) -> tuple[float, float, float]:
    """The turn rate closest to the mission's that keeps the `side` maneuver viable, its clearance, and
    the rate (not viable) that brackets it on the mission's side.

    `u_m_c` is (at most) the clearance the mission's own rate leaves (not
    viable). The full turn omega = side * omega_max keeps x+ on the
    maneuver circle of x_e, so it is viable whenever that maneuver is.
    Between the two, the boundary is found by regula falsi (Illinois
    variant, the clearance is smooth in omega) to within 1/32 of omega_max.
    It moves little from tick to tick, so the search starts from the
    bracket the last tick settled on (`last`: viable rate, rate not viable):
    when both ends still test so, that is the answer, in two measurements.

    Slew: the command moves towards the mission's by at most SKIRT_SLEW
    omega_max per tick from the last one issued (`prev_cmd_rad_s`); towards
    the full turn it moves as far as viability needs. Without it, the
    delay makes the boundary alternate from tick to tick (a command that
    advances the maneuver centre far leaves the next tick little room, and
    the reverse), and the greedy command chatters between left and right. Only a rate
    that was tested viable is ever returned (or the full turn, degraded,
    when nothing is).

    `margin_m`: the daemon's timing allowance (docs/timing.md), less from every trial's clearance.

    Wind: `tick_m` holds this tick's margins (TrackMargins.tick_margins); each
    trial's clearance is less its margin M_k(side, w), linear in w.
    """
    tau, speed = lim.step_s, lim.speed_m_s
    # Every candidate's centre lies within U tau + r_c omega_max tau <= 2 U tau of the full
    # turn's, so the obstacles that can matter are found once for all of them.
    cx, cy = center(eff, k.rc, side)
    reach = k.radius + horizon_m + 2.0 * speed * tau
    bounds_of = world.bounds_of
    hood = tuple(i for i in hood if bbox_distance(bounds_of(i), cx, cy) <= reach)
    full = side * lim.max_turn_rate_rad_s
    tol = lim.max_turn_rate_rad_s / 32.0
    toward = -side  # the direction from the full turn towards the mission's rate

    def viable_at(w: float) -> float:
        return side_clearance(world, hood, arc(eff, w, tau, speed), side, k.rc, k.radius, horizon_m) - margin_m

    if tick_m is not None and wind is not None:  # wind: less lemma 2's margin for the rate w
        margins, calm_viable_at = wind, viable_at

        def viable_at(w: float) -> float:
            return calm_viable_at(w) - margins.margin(*tick_m, side, w)

    bad, bad_c = u_m, u_m_c
    # The slew limit: the command goes no farther towards the mission than `cap`.
    cap = prev_cmd_rad_s + toward * SKIRT_SLEW * lim.max_turn_rate_rad_s
    capped = (u_m - cap) * toward > 0.0
    if capped and (cap - full) * toward < 0.0:
        cap = full
    near_end = cap if capped else u_m
    good: float | None = None
    good_c = 0.0
    if last is not None and (near_end - last[1]) * toward > 0.0 and (last[1] - full) * toward > 0.0:
        # The last bracket as hints: its bad end first; when that still fails, its good end.
        g0, b0 = last
        c = viable_at(b0)
        if c <= VIABLE_M:
            # Fails nearer the full turn than `cap`: the cap cannot be the answer.
            bad, bad_c, capped = b0, c, False
            if (b0 - g0) * toward > 0.0 and (g0 - full) * toward >= 0.0:
                c = viable_at(g0)
                if c > VIABLE_M:
                    good, good_c = g0, c
                else:
                    bad, bad_c = g0, c
        else:
            good, good_c = b0, c
    if capped:
        c = viable_at(cap)
        if c > VIABLE_M:
            return cap, c, cap + toward * tol
        bad, bad_c = cap, c
    if good is None:
        good = full
        good_c = viable_at(full)
    fg, fb = good_c - VIABLE_M, bad_c - VIABLE_M
    turn = 0
    for _ in range(SKIRT_STEPS):
        if abs(good - bad) <= tol:
            break
        if fg > 0.0 >= fb and fg - fb > 0.0:
            w = bad + (good - bad) * (-fb) / (fg - fb)
            # keep the trial inside the bracket, away from its ends
            lo, hi = (bad, good) if bad < good else (good, bad)
            margin = 0.05 * (hi - lo)
            w = min(max(w, lo + margin), hi - margin)
        else:
            w = 0.5 * (good + bad)
        c = viable_at(w)
        if c > VIABLE_M:
            good, good_c, fg = w, c, c - VIABLE_M
            if turn == 1:
                fb *= 0.5  # Illinois: the bad end has stuck twice, halve its weight
            turn = 1
        else:
            bad, fb = w, c - VIABLE_M
            if turn == -1:
                fg *= 0.5
            turn = -1
    return good, good_c, bad
