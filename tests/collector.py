"""The cyclic garbage collector during an in-process flight (emulator and daemon on one scaled clock).

A full pass of the collector over the test process (every module, every earlier test's leftovers)
took 35-170 ms in `python -m pytest tests/daemon`: at speedup 4-8 that stalls the emulator and the
daemon for 0.15-1.4 simulated seconds at once, which the emulator then flies with the command it
had, beyond the latency the daemon's epsilon covers (the load-induced collisions of earlier stops).
The flight freezes what is alive when it starts (`gc.freeze`, a move of the collector's lists,
no pass) and unfreezes it after: meanwhile a pass walks only what the flight made, and afterwards
the frozen objects are collected as before (nothing is kept).
"""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator


@contextlib.contextmanager
def flight_collector() -> Iterator[None]:
    """Freeze the collector's view of the process for the flight; unfreeze after."""
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()
