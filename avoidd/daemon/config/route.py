"""``mission: route`` before flight: a target that no flight can reach is a configuration error (#11).

`avoidd.planner.reach.target_proof` (docs/planner.md, P7, "No route", case 1) needs no start: when
no maneuver centre within r_c + a + U tau / 2 of the target clears r_c + eps from the obstacles, the
supervisor never lets the vehicle within the arrival radius, from anywhere. The check runs on the
world the configuration assembles (the scenario's obstacles and the world files' zones) when
omega_max is configured; with ``from_autopilot`` (r_c unknown until the autopilot answers), or
with a fence (the autopilot's world, downloaded in flight), the daemon's first plan proves it and
the vehicle loiters, saying so (`avoidd.daemon.route_mission`). The same holds of a target whose
arrival disc has less than the margin floor beyond eps (`avoidd.planner.goalmargin.floor_proof`,
docs/planner.md, P3 "Below the floor"): no route the vehicle can be kept on reaches it. A target the
search merely finds no route to is no error: the daemon flies point-and-go there and says so.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from avoidd.errors import InputError
from avoidd.planner.goalmargin import floor_proof
from avoidd.planner.planner import Planner
from avoidd.planner.reach import target_proof
from avoidd.world import KnownWorld


def check_route(cfg: Any, fail: Callable[[str, str], InputError]) -> None:
    """Raise `fail("target", why)` when ``mission: route``'s target is proven unreachable, or below the margin floor
    (`cfg`: a Config)."""
    if cfg.mission != "route" or cfg.target is None or cfg.vehicle_config().max_turn_rate_rad_s is None:
        return
    if cfg.wind is not None:  # the ground track's limits are the wind section's: the first plan proves it
        return
    sc = cfg.scenario
    obstacles = (tuple(sc.obstacles) if sc is not None else ()) + tuple(cfg.world.obstacles)
    lim = cfg.limits()
    arrival_m = sc.arrival_radius_m if sc is not None else lim.turn_radius_m
    world = KnownWorld(obstacles)
    why = target_proof(world, lim, cfg.target, arrival_m) or floor_proof(Planner(world, lim), cfg.target, arrival_m)
    if why is not None:
        raise fail("target", f"no feasible route reaches it (mission: route): {why}")
