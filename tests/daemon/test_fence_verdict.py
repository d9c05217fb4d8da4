"""One verdict policy for the fence (fence_judge.steady_verdict): judged again while the limits change during the
check, at most VERDICT_CHECKS times, on both paths that judge it: the controller's start and a fence built in flight.

The fence: two circular zones of 20 m radius 60 m apart. At 10 m/s and omega_max 0.5 rad/s (r_c 20 m, eps auto
1.4 m at the 50 Hz tick) theorem 3 asks 2 (r_c + eps) = 43 m between them: it keeps the guarantee. At 0.25 rad/s
(r_c 40 m) it asks 83 m: it voids it.
"""

from __future__ import annotations

import asyncio
from dataclasses import replace

import pytest

from avoidd.daemon.config import parse_config
from avoidd.daemon.control import Controller
from avoidd.daemon.fence_judge import VERDICT_CHECKS, Judge, steady_verdict
from avoidd.daemon.service import Service
from avoidd.geometry.obstacles import Circle
from avoidd.vehicle import VehicleLimits
from avoidd.world import KnownWorld

ZONES = (Circle((200.0, 0.0), 20.0), Circle((300.0, 0.0), 20.0))
LIM = VehicleLimits(speed_m_s=10.0, max_turn_rate_rad_s=0.5, delay_s=0.1, step_s=0.05, tolerance_m=3.5)


class Changing:
    """Limits that change after each of the first `changes` reads that follow a check (a parameter, the watch)."""

    def __init__(self, changes: int) -> None:
        self.lim, self.changes = LIM, changes
        self.judged_with: list[VehicleLimits] = []

    def limits(self) -> VehicleLimits:
        return self.lim

    def judge(self, world: KnownWorld, lim: VehicleLimits) -> str | None:
        self.judged_with.append(lim)
        if len(self.judged_with) <= self.changes:  # the limits move while this check runs
            self.lim = replace(self.lim, tolerance_m=self.lim.tolerance_m + 1.0)
        return f"judged at eps {lim.tolerance_m:g}"


@pytest.mark.asyncio
@pytest.mark.parametrize(("changes", "checks"), [(0, 1), (1, 2), (2, 3), (10, VERDICT_CHECKS)])
async def test_a_verdict_is_judged_again_while_the_limits_changed_during_its_check(changes: int, checks: int) -> None:
    ch = Changing(changes)
    lim, why = await steady_verdict(ch.judge, KnownWorld(ZONES), ch.limits)
    assert len(ch.judged_with) == checks == min(changes + 1, VERDICT_CHECKS)
    assert lim == ch.judged_with[-1] and why == f"judged at eps {lim.tolerance_m:g}"  # the last check's, its limits


@pytest.mark.asyncio
async def test_no_limits_no_check() -> None:
    ch = Changing(0)
    assert await steady_verdict(ch.judge, KnownWorld(ZONES), lambda: None) == (None, None)
    assert ch.judged_with == []


def service() -> tuple[Service, Controller]:
    doc = {"connection": "udpin:127.0.0.1:0", "vehicle": {"speed_m_s": 10, "max_turn_rate_rad_s": 0.5},
           "target": [500, 0], "world": {"fence": True, "fence_refresh_s": 30},
           "origin": {"lat_deg": 47.397742, "lon_deg": 8.545594}}  # fmt: skip
    svc = Service(parse_config(doc))
    return svc, Controller(svc.cfg, svc.world, svc.cfg.limits())


def lowered_during_the_check(svc: Service, c: Controller) -> tuple[list[float], Judge]:
    """The service's own verdict, with omega_max lowered to 0.25 rad/s by a parameter read during the first check."""
    seen: list[float] = []
    verdict = svc.judge.verdict

    def judge(world: KnownWorld, lim: VehicleLimits) -> str | None:
        seen.append(lim.max_turn_rate_rad_s)
        why = verdict(world, lim)
        if len(seen) == 1:
            c.set_turn_limit(0.25, "ATC_RATE_Y_MAX read during the check")
        return why

    return seen, judge


@pytest.mark.asyncio
async def test_the_controllers_first_world_is_judged_with_the_turn_limit_it_flies() -> None:
    svc, c = service()
    world = KnownWorld(ZONES)
    c.set_world(world)
    assert c.limits.turn_radius_m == 20.0 and svc.judge.verdict(world, c.limits) is None  # 43 m asked, 60 m there
    assert svc.judge.verdict(world, replace(c.limits, max_turn_rate_rad_s=0.25)) is not None  # 83 m asked
    seen, judge = lowered_during_the_check(svc, c)
    svc.judge.verdict = judge  # type: ignore[method-assign,assignment]
    await svc.judge.first(c, world)
    assert seen == [0.5, 0.25]
    why = c.refusals.external.get("fence")
    assert why is not None and "the fence voids the guarantee" in why


@pytest.mark.asyncio
async def test_a_fence_built_in_flight_is_judged_with_the_turn_limit_it_flies() -> None:
    svc, c = service()
    svc.controller = c
    seen, judge = lowered_during_the_check(svc, c)
    svc.fence_swap.judge = judge
    swapper = asyncio.create_task(svc.fence_swap.run())
    svc.fence_swap.request(ZONES)
    await asyncio.wait_for(svc.fence_swap.settled(), 30.0)
    swapper.cancel()
    assert seen == [0.5, 0.25] and c.world.obstacles == ZONES
    why = c.refusals.external.get("fence")
    assert why is not None and "the fence voids the guarantee" in why


@pytest.mark.asyncio
async def test_a_fence_is_installed_while_the_watch_widens_eps_at_every_check() -> None:
    """A departing vehicle's eps may change at every tick: the fence is judged VERDICT_CHECKS times, then installed
    with the last verdict (it never waits for the limits to hold still)."""
    svc, c = service()
    svc.controller = c
    verdict, seen = svc.judge.verdict, []

    def judge(world: KnownWorld, lim: VehicleLimits) -> str | None:
        seen.append(lim.tolerance_m)
        c._rebuild(replace(c.limits, tolerance_m=c.limits.tolerance_m + 1.0))  # the watch, widening
        return verdict(world, lim)

    svc.fence_swap.judge = judge
    swapper = asyncio.create_task(svc.fence_swap.run())
    svc.fence_swap.request(ZONES)
    await asyncio.wait_for(svc.fence_swap.settled(), 30.0)
    swapper.cancel()
    assert len(seen) == VERDICT_CHECKS and seen == sorted(seen) and svc.fence_swap.installs == 1
    assert c.world.obstacles == ZONES and "fence" not in c.refusals.external  # eps 4.4 m: 49 m asked, 60 m there
