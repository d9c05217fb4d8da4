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

import asyncio
import functools
import logging
from collections.abc import Callable, Sequence
from typing import Any

from avoidd.daemon.config import Config
from avoidd.daemon.control import Controller
from avoidd.daemon.guarantee_checks import obstacle_names
from avoidd.daemon.refusals import Refusals
from avoidd.errors import InputError
from avoidd.guarantees import check_world
from avoidd.vehicle import VehicleLimits
from avoidd.world import KnownWorld

__all__ = ["FenceJudge", "Judge", "fence_problem", "judged_here", "set_verdict", "steady_verdict"]

log = logging.getLogger("avoidd.service")

Judge = Callable[[KnownWorld, VehicleLimits], "str | None"]  # why a world voids the guarantee with these limits
VERDICT_CHECKS = 3  # a world is judged at most this many times while the limits change during its checks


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


def judged_here(cfg: Any, fence: bool, world: KnownWorld, sensing: bool) -> bool:
    """Whether the daemon judges its world in flight: the fence's (world.fence), or, with omega_max from the
    autopilot, the configured world's (r_c is known only then); a sensed world is not (its knowledge is no file)."""
    from_autopilot = cfg.vehicle_config().max_turn_rate_rad_s is None
    return (fence or (from_autopilot and bool(world.obstacles))) and not sensing


async def steady_verdict(
    judge: Judge, world: KnownWorld, limits: Callable[[], VehicleLimits | None]
) -> tuple[VehicleLimits | None, str | None]:
    """The one verdict policy, for the controller's first world (`FenceJudge.first`) and for each fence built while
    it flies (`FenceSwap`): `world` judged in a worker thread with the limits `limits()` gives as the check begins,
    and judged again, up to VERDICT_CHECKS checks in all, while they changed during the check. Returns the last
    verdict and the limits it was judged with; (None, None) without limits (no controller yet: it judges the world
    it is made with), and then nothing is awaited.

    Why again: a verdict is theorem 3's separation 2 (r_c + eps) at the limits it was judged with, and the limits
    the controller flies may have grown meanwhile (omega_max lowered by a parameter read during the check, eps
    widened by the conformance watch), which can void a separation that passed. A lowered turn limit comes once,
    so the next check has the limits flown. Why at most VERDICT_CHECKS: the conformance watch may change eps at
    every tick while the vehicle departs from the model, and a check that started over each time (about a second
    beside 200,000 zones) would never end: the fence never installed, the controller never made. Not guaranteed:
    limits that change during the last check, or after it, leave the verdict judged with those of its check.
    """
    lim, why = limits(), None
    for check in range(1, VERDICT_CHECKS + 1):
        if lim is None:
            break
        why = await asyncio.to_thread(judge, world, lim)
        now = limits()
        if now == lim or check == VERDICT_CHECKS:
            break
        lim = now
    return lim, why


def set_verdict(refusals: Refusals, why: str | None) -> None:
    """Do not engage while `why` (a fence_problem) holds; logged when it changes."""
    if why != refusals.external.get("fence"):
        if why is not None:
            log.error("%s: not engaging while it does", why)
        else:
            log.info("the fence keeps the guarantee's separation again")
    refusals.block("fence", why)


class FenceJudge:
    """The daemon's verdict on the world it flies, where it judges one (`judged_here`): `verdict` in a worker
    thread, `first` on the controller's first world, `installed` on each fence installed into it.

    `base_count`: how many obstacles come before the fence's (the configured world's; None without a fence:
    every obstacle is the configured world's).
    """

    def __init__(self, cfg: Config, base_count: int | None, sensing: bool) -> None:
        self.cfg, self.base_count, self.fence, self.sensing = cfg, base_count, base_count is not None, sensing

    def judged(self, world: KnownWorld) -> bool:
        return judged_here(self.cfg, self.fence, world, self.sensing)

    def verdict(self, world: KnownWorld, lim: VehicleLimits) -> str | None:
        """Why `world` voids theorem 3 or holds the target (pure: it runs in a worker thread)."""
        base = self.base_count if self.base_count is not None else len(world.obstacles)
        return fence_problem(world, base, lambda: obstacle_names(self.cfg), lim, self.cfg.target)

    async def first(self, c: Controller, world: KnownWorld) -> None:
        """The verdict on the world the controller `c` was made with (where the daemon judges it)."""
        if not self.judged(world):
            return
        _, why = await steady_verdict(self.verdict, world, lambda: c.limits)
        if c.world is world:  # else a newer fence was installed, and judged, meanwhile
            set_verdict(c.refusals, why)

    def installed(self, c: Controller, world: KnownWorld, lim: VehicleLimits | None, why: str | None) -> None:
        """A fence's `world` installed into `c` with its verdict `why`, judged with `lim` (None: not judged)."""
        if lim is not None and self.judged(world):
            set_verdict(c.refusals, why)
