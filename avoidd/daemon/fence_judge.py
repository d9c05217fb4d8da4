"""Theorem 3 and the target on the autopilot's fence, as on every other world (docs/inputs.md, one validation).

The configured world is checked when the configuration is loaded (`avoidd.daemon.guarantee_checks`); the fence
arrives later, over MAVLink, and again at each refresh. Two zones closer than 2 (r_c + eps), or a target inside a
zone, void the guarantee as they would in a world file. The fence is what the vehicle must not enter, so it is
never ignored: the supervisor flies it, and the daemon refuses to engage (one of `Refusals`' reasons, logged and
sent as STATUSTEXT) while the check fails; a vehicle already commanded is not dropped mid-maneuver. The same
judgement covers the configured world when omega_max comes from the autopilot (`from_autopilot`): r_c is known
only once the daemon has read the autopilot's parameters.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence

from avoidd.errors import InputError
from avoidd.guarantees import check_world
from avoidd.vehicle import VehicleLimits
from avoidd.world import KnownWorld

__all__ = ["fence_problem"]


def fence_problem(
    world: KnownWorld,
    base_count: int,
    names: Callable[[], Sequence[str]],
    lim: VehicleLimits,
    target: Sequence[float] | None,
) -> str | None:
    """Why the world with the fence's zones (those after the first `base_count` obstacles) voids the guarantee, or
    None. `names()` names the base obstacles (their file and place), asked for only when a message needs them (a
    world file may hold 200,000); the fence's are `fence zone k`."""
    base_names = functools.cache(names)

    def name(i: int) -> str:
        if i < base_count and i < len(base_names()):
            return base_names()[i]
        return f"the autopilot's fence zone {i - base_count}"

    try:
        check_world(world.obstacles, lim, target=target, name=name, world=world)
    except InputError as e:
        return f"the {'fence' if base_count < len(world.obstacles) else 'world'} voids the guarantee: {e}"
    return None
