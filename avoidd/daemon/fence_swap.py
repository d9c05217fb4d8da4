"""The autopilot's fence put in place of the supervisor's world: built and judged off the loop, installed between ticks.

A changed fence makes a new `KnownWorld` (the configured obstacles, then the fence's zones: its spatial index) and
theorem 3's check of it (`fence_judge.fence_problem`). Beside a world file of 200,000 zones both together take
about a second of CPU; in the receive task they held the whole loop that long, the tick included, so a vehicle flew
a second on its last command at each fence refresh. Here they run in a worker thread (`asyncio.to_thread`), as the
range and mapping knowledge updates do, and the result is installed on the loop, where no tick is running: the
supervisor flies the fence it had until the new one is ready, as it did while the download itself was in flight.

The latest fence wins: one asked for while another is being built is built next; the one in between is never
installed. `settled()` waits until the newest asked for is installed: the daemon makes its controller only then,
from the autopilot's fence; one refreshed later is installed into the controller as it flies. The worker shares
the GIL: the loop is not held for the whole build, but its ticks may run a switch interval (5 ms) late while
Python code builds the index.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable

from avoidd.daemon.fence_judge import Judge, steady_verdict
from avoidd.geometry.obstacles import Obstacle
from avoidd.vehicle import VehicleLimits
from avoidd.world import KnownWorld

__all__ = ["FenceSwap"]

log = logging.getLogger("avoidd.service")


class FenceSwap:
    """The newest fence's world, built and judged in a worker thread, handed to `install` on the loop.

    `limits()` is the controller's limits when there is one (None before: nothing to judge yet), `judge(world,
    limits)` why that world voids the guarantee (or None), judged by `steady_verdict`'s policy, and
    `install(world, limits, why)` puts it in place.
    """

    def __init__(
        self,
        cell_m: Callable[[], float],
        limits: Callable[[], VehicleLimits | None],
        judge: Judge,
        install: Callable[[KnownWorld, VehicleLimits | None, str | None], None],
    ) -> None:
        self.cell_m = cell_m
        self.limits = limits
        self.judge = judge
        self.install = install
        self.installs = 0  # worlds installed
        self._next: tuple[Obstacle, ...] | None = None
        self._asked = asyncio.Event()
        self._settled = asyncio.Event()
        self._settled.set()

    def request(self, obstacles: tuple[Obstacle, ...]) -> None:
        """The world to fly from now on: `obstacles` (FenceWatch's `swap`). Replaces one asked for and not begun."""
        self._next = obstacles
        self._settled.clear()
        self._asked.set()

    async def settled(self) -> None:
        """Until the newest world asked for is installed."""
        await self._settled.wait()

    async def run(self) -> None:
        """Build, judge and install each world asked for, the newest first: a task of the service's TaskGroup."""
        while True:
            await self._asked.wait()
            self._asked.clear()
            obstacles, self._next = self._next, None
            if obstacles is None:
                continue
            world = await asyncio.to_thread(KnownWorld, obstacles, cell_m=self.cell_m())
            # Judged with the controller's limits as the build ends, again if they change during the check, at most
            # VERDICT_CHECKS times (fence_judge.steady_verdict, the controller's start judges by it too).
            lim, why = await steady_verdict(self.judge, world, self.limits)
            self.install(world, lim, why)
            self.installs += 1
            if self._next is None:
                self._settled.set()
