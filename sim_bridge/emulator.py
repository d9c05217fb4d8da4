"""The emulator's shell: a `SimulatedVehicle` and its `VehicleLink` on a transport, paced by a clock.

One task: each tick it integrates the vehicle up to the clock's time, sends
the telemetry due and sleeps; received bytes are handled as they arrive (the
vehicle is brought up to their arrival time first, so a setpoint takes effect
when it was received).
"""

from __future__ import annotations

import asyncio
import functools
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.files.scenario import Scenario
from avoidd.frames import GeoOrigin
from avoidd.vehicle import VehicleState
from sim_bridge.clock import Clock, ScaledClock
from sim_bridge.lidar import LidarPublisher
from sim_bridge.modes import Autopilot, Flavour, Mode, VehicleType, parse_mode
from sim_bridge.realism import Realism
from sim_bridge.routing import Router
from sim_bridge.simulated_vehicle import DEFAULT_PHYSICS_HZ, SimulatedVehicle, TrajectoryRow
from sim_bridge.transport import Address, Endpoint, open_endpoint, parse_address
from sim_bridge.vehicle_link import LinkConfig, VehicleLink
from sim_bridge.vehicle_model import Effects

DEFAULT_ORIGIN = GeoOrigin(47.397742, 8.545594, 488.0)  # PX4 SITL's default home, Zurich
MAX_TICK_S = 0.02


class Emulator:
    """A MAVLink vehicle (system 1, component 1) flying `scenario`; see the package docstring."""

    def __init__(
        self,
        scenario: Scenario,
        *,
        autopilot: Autopilot | str = Autopilot.PX4,
        vehicle_type: VehicleType | str = VehicleType.COPTER,
        origin: GeoOrigin = DEFAULT_ORIGIN,
        clock: Clock | None = None,
        rate_hz: float = 50.0,
        mode: Mode | str = Mode.GUIDED,
        armed: bool = True,
        effects: Effects | None = None,
        physics_hz: float = DEFAULT_PHYSICS_HZ,
        delay_s: float | None = None,
        realism: Realism | str | None = None,  # None: ArduPlane for an ArduPilot plane, else ideal
        altitude_m: float | None = None,
        lidar: LidarPublisher
        | None = None,  # --lidar: the scenario's obstacles as OBSTACLE_DISTANCE (sim_bridge.lidar)
    ) -> None:
        self.flavour = Flavour(Autopilot(autopilot), VehicleType(vehicle_type))
        mode = mode if isinstance(mode, Mode) else parse_mode(self.flavour, mode)
        self.vehicle = SimulatedVehicle(
            scenario, self.flavour, mode=mode, armed=armed, effects=effects, physics_hz=physics_hz, delay_s=delay_s,
            realism=realism, altitude_m=altitude_m,
        )  # fmt: skip
        self.link = VehicleLink(self.vehicle, LinkConfig(origin, rate_hz))
        self.router = Router(self.link.config.system_id, self.link.config.component_id)
        self.origin = origin
        self.lidar = lidar
        self.clock: Clock = clock or ScaledClock()
        self.local_address: tuple[str, int] | None = None
        self._endpoints: list[Endpoint] = []
        self._t0_s: float | None = None
        self._ready = asyncio.Event()
        self._datagram: list[bool] = []
        self._frames = mavlink.MAVLink(None)  # no key: tells a well-formed frame from junk (_well_formed)
        self._frames.robust_parsing = True

    # -- what the daemon's --sim and the tests read ---------------------------------------------------
    @property
    def trajectory(self) -> tuple[TrajectoryRow, ...]:
        """The vehicle's trajectory as integrated, one row per scenario step_s."""
        return self.vehicle.trajectory

    @property
    def last_command_rad_s(self) -> float | None:
        """The last turn-rate command received (core frame, CCW positive), None before the first."""
        return self.vehicle.last_command_rad_s

    @property
    def pose(self) -> VehicleState:
        return self.vehicle.kinematics.pose

    @property
    def realism(self) -> Realism:
        return self.vehicle.realism

    @property
    def mode(self) -> Mode:
        return self.vehicle.mode

    @property
    def armed(self) -> bool:
        return self.vehicle.armed

    @property
    def counters(self) -> dict[str, Any]:
        """Messages handled by type, and what was dropped: bad_data, not_for_us, unhandled, ignored_setpoints."""
        return {**self.link.counters, "ignored_setpoints": self.vehicle.ignored_setpoints}

    def now_s(self) -> float:
        """Simulated seconds since `serve` started (0 before)."""
        return 0.0 if self._t0_s is None else self.clock.now_s() - self._t0_s

    @property
    def local_addresses(self) -> list[tuple[str, int]]:
        """Each link's local (host, port), in the order given to `serve`."""
        return [e.local_address for e in self._endpoints]

    async def wait_ready(self) -> tuple[str, int]:
        """Wait until the transport is open; its local (host, port)."""
        await self._ready.wait()
        assert self.local_address is not None
        return self.local_address

    # -- running ----------------------------------------------------------------------------------------
    async def serve(self, address: str | Address, *more: str | Address) -> None:
        """Open `address` (a MAVProxy connection string), and any `more`, and fly until cancelled.

        Each connection is a link of its own (a GCS and a companion, say): telemetry goes to all of
        them, a reply to the one its request came on, and what one link sends for another is routed to
        it as an autopilot routes (`sim_bridge.routing`). `local_address` is the first one's.
        """
        addrs = [parse_address(a) if isinstance(a, str) else a for a in (address, *more)]
        try:
            for i, addr in enumerate(addrs):
                self._datagram.append(addr.scheme.startswith("udp"))
                self._endpoints.append(await open_endpoint(addr, functools.partial(self._on_endpoint, i)))
            self.local_address = self._endpoints[0].local_address
            self._t0_s = self.clock.now_s()
            self._ready.set()
            wake_s = self.now_s()
            while True:
                now = self.now_s()
                self.vehicle.advance_to(now)
                frames = self.link.poll(now)
                if self.lidar is not None:  # its own component's frames, on the same links
                    self.lidar.observe(now, self.vehicle.kinematics.pose)
                    frames += self.lidar.poll(now)
                for buf in frames:
                    for endpoint in self._endpoints:
                        endpoint.send(buf)
                if now >= wake_s:
                    wake_s = next_wake_s(wake_s, self._tick_s(), now)
                # Woken when a message is due, too: a pass a little early for it would send it a whole
                # pass late (a 40 ms gap in a 50 Hz stream).
                due = (
                    self.link.next_due_s(now)
                    if self.lidar is None
                    else min(self.link.next_due_s(now), self.lidar.next_due_s())
                )
                await self.clock.sleep(min(wake_s, due) - self.now_s())
        finally:
            for endpoint in self._endpoints:
                endpoint.close()
            self._endpoints, self._datagram = [], []

    run = serve

    async def start(self, address: str | Address, *more: str | Address) -> asyncio.Task[None]:
        """Serve `address` (and `more`) in a task, returned once open; raises what `serve` raised if it failed."""
        task = asyncio.create_task(self.serve(address, *more))
        ready = asyncio.create_task(self._ready.wait())
        try:
            await asyncio.wait({task, ready}, return_when=asyncio.FIRST_COMPLETED)
        finally:
            ready.cancel()
        if task.done():
            task.result()  # e.g. InputError: the port is taken
        return task

    @asynccontextmanager
    async def running(self, address: str | Address, *more: str | Address) -> AsyncIterator[Emulator]:
        """``async with emu.running("udpout:127.0.0.1:14550"):`` serve in a task, stop it on exit."""
        task = await self.start(address, *more)
        try:
            yield self
        finally:
            task.cancel()
            try:
                await task
            except asyncio.CancelledError:
                current = asyncio.current_task()
                if current is not None and current.cancelling():
                    raise  # we are being cancelled ourselves: pass it on

    def _tick_s(self) -> float:
        active = [i for i in self.link.intervals_s.values() if i is not None]
        return min([MAX_TICK_S, *active])

    def _on_endpoint(self, index: int, data: bytes, source: object) -> bool:
        return self._on_receive(data, source, index)

    def _on_receive(self, data: bytes, source: object, index: int = 0) -> bool:
        """Act on `data`; whether it held a whole MAVLink frame with a right CRC (signed or not: a signed vehicle
        answers an unsigned ground station with its signed telemetry, and ignores its commands)."""
        now = self.now_s()
        self.vehicle.advance_to(now)
        c = self.link.counters
        good = c.total() - c["bad_data"]
        replies = self.link.receive(data, (index, source), now, datagram=self._datagram[index])
        if len(self._endpoints) > 1:  # the autopilot routes between its links (sim_bridge.routing)
            for to, frame in self.router.route(index, source, data, datagram=self._datagram[index]):  # type: ignore[arg-type]
                self._endpoints[to].send(frame)
        if index < len(self._endpoints):
            for buf in replies:
                self._endpoints[index].send(buf)
        return c.total() - c["bad_data"] > good or _well_formed(self._frames, data)


def _well_formed(parser: mavlink.MAVLink, data: bytes) -> bool:
    """Does `data` hold a whole MAVLink frame with a right CRC (its signature, if any, not checked)?"""
    try:
        found = any(m.get_type() != "BAD_DATA" for m in parser.parse_buffer(data) or ())
    except mavlink.MAVError:
        found = False
    parser.buf, parser.buf_index = bytearray(), 0  # one datagram at a time: nothing carried to the next
    parser.expected_length = mavlink.HEADER_LEN_V1 + 2
    return found


def next_wake_s(last_wake_s: float, period_s: float, now_s: float) -> float:
    """The next wake-up on an absolute grid: the last one plus a period, or one period from `now_s` once behind.

    Sleeping a period after each pass (the work and the timer's lateness added to every period) made
    the telemetry stream slower than its configured rate: 47 Hz for 50 at 1x, 40 Hz under --speedup 5,
    where asyncio's timers are rounded up to whole milliseconds. On the grid, lateness does not add up;
    a pass more than a period late (the loop was blocked) starts a new grid instead of bursting to catch up.
    """
    nxt = last_wake_s + period_s
    return nxt if nxt > now_s else now_s + period_s
