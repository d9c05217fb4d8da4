"""The emulator's clock: simulated seconds on time.monotonic, optionally K times faster.

Anything with ``now_s()`` and ``async sleep(duration_s)`` will do (`Clock`),
so a test or ``avoidd --sim`` can hand the emulator and the daemon one
shared clock. Sleeps are in simulated seconds.

>>> c = ScaledClock(speedup=10.0)
>>> c.now_s() >= 0.0
True
"""

from __future__ import annotations

import asyncio
import time
from typing import Protocol

from avoidd.errors import InputError


class Clock(Protocol):
    def now_s(self) -> float: ...

    async def sleep(self, duration_s: float) -> None: ...


class ScaledClock:
    """t_sim = K (t_monotonic - t_created): simulated time runs `speedup` times faster than real time."""

    def __init__(self, speedup: float = 1.0) -> None:
        if not (speedup > 0.0 and speedup < float("inf")):
            raise InputError("--speedup", f"must be a positive number, got {speedup!r}")
        self.speedup = float(speedup)
        self._origin_s = time.monotonic()

    def now_s(self) -> float:
        return (time.monotonic() - self._origin_s) * self.speedup

    async def sleep(self, duration_s: float) -> None:
        await asyncio.sleep(max(0.0, duration_s) / self.speedup)
