"""Clocks: anything with ``now_s()`` and ``async sleep(duration_s)``, in seconds.

The daemon takes one (`MonotonicClock` by default); ``avoidd --sim``, the
emulator and the tests share a `ScaledClock`, on which simulated time runs K
times faster than real time.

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


class MonotonicClock:
    """time.monotonic, in seconds; the default clock."""

    def now_s(self) -> float:
        return time.monotonic()

    async def sleep(self, duration_s: float) -> None:
        await asyncio.sleep(max(0.0, duration_s))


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
