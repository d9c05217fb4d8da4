"""The emulator's clock: simulated seconds on time.monotonic, optionally K times faster.

Anything with ``now_s()`` and ``async sleep(duration_s)`` will do (`Clock`),
so a test or ``avoidd --sim`` can hand the emulator and the daemon one
shared clock. Sleeps are in simulated seconds. Both are avoidd's own
(`avoidd.clock`), so that the daemon and the emulator keep one time.
"""

from __future__ import annotations

from avoidd.clock import Clock, ScaledClock

__all__ = ["Clock", "ScaledClock"]
