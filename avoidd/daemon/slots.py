"""The latest-value slots between the service's tasks (trio's habit): a slow reader takes the newest value.

The receive task puts each telemetry event into its slot (`avoidd.daemon.control.Telemetry`: the newest
position, attitude, heartbeat and wind estimate, each with its reception time, and the receptions' times
for the streams' measured rates), so that a tick that runs late reads the newest sample, never a backlog. A
new position also wakes the tick (the metronome wakes it too) and stays *pending* until a tick uses it.
The mapping task's newest known world waits in its own slot until the next tick swaps it in (a newer
one replaces one not yet taken).
"""

from __future__ import annotations

import asyncio

from avoidd.daemon.control import Sample, Telemetry
from avoidd.daemon.protocol import Attitude, Heartbeat, Position, WindEstimate
from avoidd.world import KnownWorld


class Slots:
    """Telemetry, the pending-position flag, the known-world slot and the tick's wake-up."""

    def __init__(self, position_source: str) -> None:
        self.position_source = position_source  # "global" or "local": the positions that count
        self.telemetry = Telemetry()
        self.position_pending = False  # a position arrived that no tick has used yet
        self.world: KnownWorld | None = None  # the latest known world, not yet given to the controller
        self._tick_wake = asyncio.Event()

    def put(self, ev: object, now_s: float) -> bool:
        """A telemetry event received at `now_s` into its slot: True if `ev` is telemetry, False if not."""
        tel = self.telemetry
        if isinstance(ev, Position):
            if ev.source == self.position_source:
                tel.position = Sample(ev, now_s)
                tel.arrivals.add("position", now_s)
                self.position_pending = True
                self._tick_wake.set()
        elif isinstance(ev, Attitude):
            tel.attitude = Sample(ev, now_s)
            tel.arrivals.add("attitude", now_s)
        elif isinstance(ev, Heartbeat):
            tel.heartbeat = Sample(ev, now_s)
        elif isinstance(ev, WindEstimate):  # wind (avoidd.daemon.wind_source judges it, the refused ones too)
            tel.wind = Sample(ev, now_s)
        else:
            return False
        return True

    def pending_position_rx_s(self) -> float | None:
        """The reception time of the position no tick has used yet, or None."""
        pos = self.telemetry.position
        return pos.rx_s if self.position_pending and pos is not None else None

    def wake_tick(self) -> None:
        self._tick_wake.set()

    async def tick_woken(self) -> None:
        """Until the tick is woken (by a position or the metronome); each wake-up is seen once."""
        await self._tick_wake.wait()
        self._tick_wake.clear()

    def take_world(self) -> KnownWorld | None:
        """The world a knowledge update left since the last call, or None; the slot is empty after."""
        world, self.world = self.world, None
        return world
