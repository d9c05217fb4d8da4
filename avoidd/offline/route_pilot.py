"""The headless closed loop's route mission: the shared `avoidd.planner.pilot.RoutePilot`, from a scenario.

A known world whose target no feasible route reaches is bad input (a one-line ScenarioError naming
the target), but only when that is true (`NoRoute.proven`, docs/planner.md, P7; its arrival disc below the
margin floor a route keeps is one such target, P3 "Below the floor"). When the search
merely found none, the flight goes on with point-and-go, the supervisor keeping it safe, and says so
(a warning here, `summary.json`'s `last_plan` and `point_and_go_fallback`).
"""

from __future__ import annotations

import logging
from typing import Any

from avoidd.errors import ScenarioError
from avoidd.files.scenario import Scenario
from avoidd.planner.pilot import RoutePilot
from avoidd.planner.replan import Outcome
from avoidd.vehicle import arc
from avoidd.world import KnownWorld

log = logging.getLogger("avoidd.route")


def scenario_pilot(scenario: Scenario, world: KnownWorld, strict: bool, mapping: Any = None) -> RoutePilot:
    """The route mission of the scenario, planned from the state the first command acts from (the start flown
    straight for T_d).

    `strict`: the world is known, so a target no route can reach is bad input; otherwise (a mapped world)
    the flight starts pointing and plans again as it learns. `mapping`: the shadow mapping whose sensor the
    optimistic world is built from (None: plan against `world` as it is).
    """
    lim = scenario.track_limits  # in wind the ground track's (R_w), as the supervisor flies it
    pilot = RoutePilot(lim, scenario.target, scenario.arrival_radius_m, world, mapping)
    pilot.start(arc(scenario.start, 0.0, lim.delay_s, lim.speed_m_s), 0.0, scenario.start)
    first = pilot.log[-1]
    where = f"{scenario.source}: target" if scenario.source else "target"
    if strict and first.outcome is Outcome.CLOSED:
        raise ScenarioError(where, f"no feasible route reaches it: {first.message}")
    if first.outcome is Outcome.NO_ROUTE:
        log.warning(
            "%s: the planner found no certified route (%s): flying point_and_go instead, the supervisor keeps it "
            "safe; planning again as the world changes and every %g s",
            where,
            first.message,
            pilot.controller.rules.retry_period_s,
        )
    return pilot
