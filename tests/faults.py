"""Test helpers for the daemon over real loopback sockets: a faulty UDP proxy, a flight harness, a link audit.

`FaultyProxy` sits between the daemon (udpout to the proxy) and the emulator
(udpin): each datagram, either way, can be lost, delayed by a random jitter
(which reorders), duplicated, or dropped during an outage window, all on the
flight's scaled clock, so faults are in simulated seconds. It can also copy what
the daemon sends to a ground station's socket, as an autopilot routes it.

`Audit` is the daemon's tap: it sees every frame both ways, in order, and
records each setpoint the daemon sent together with the vehicle mode the
daemon had last heard: "never commands outside GUIDED" is checked on that.
"""

from __future__ import annotations

import asyncio
import math
import random
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.daemon.config import Config, parse_config
from avoidd.daemon.protocol import Autopilot, VehicleType, is_guided
from avoidd.daemon.service import Service
from avoidd.daemon.setpoints import fixed_wing
from avoidd.files.reader import frozen_for_flight
from avoidd.files.scenario import Scenario, load_scenario
from sim_bridge import DEFAULT_ORIGIN, Emulator, ScaledClock

SETPOINTS = {"SET_POSITION_TARGET_LOCAL_NED", "SET_ATTITUDE_TARGET"}
CHANGE_HEADING = mavlink.MAV_CMD_GUIDED_CHANGE_HEADING

ONE_CIRCLE = """
name: one_circle
vehicle: {speed_m_s: 10.0, max_turn_rate_rad_s: 0.25, delay_s: 0.1, step_s: 0.05}
start: [0.0, 0.0, 0.0]
target: [330.0, 0.0]
arrival_radius_m: 15.0
max_time_s: 90.0
obstacles:
  - {type: circle, center: [160.0, 6.0], radius: 35.0}
"""


def write_scenario(tmp: Path, text: str = ONE_CIRCLE) -> Path:
    p = tmp / "scenario.yaml"
    p.write_text(text)
    return p


@dataclass
class Faults:
    loss: float = 0.0
    jitter_s: float = 0.0
    duplicate: float = 0.0
    outage: tuple[float, float] | None = None  # (start, end) in simulated seconds of the flight
    seed: int = 1
    telemetry_outage: tuple[float, float] | None = None  # the vehicle's frames only: the setpoints still go
    drop_stream_requests: bool = False  # the daemon's MAV_CMD_SET_MESSAGE_INTERVAL never reaches the vehicle


class FaultyProxy:
    """udpin for the daemon on one port, udpout to the emulator; faults both ways."""

    def __init__(
        self,
        faults: Faults,
        clock: ScaledClock,
        now_s: Callable[[], float],
        ground_station: tuple[str, int] | None = None,
    ) -> None:
        self.faults = faults
        self.clock = clock
        self.now_s = now_s
        self.rng = random.Random(faults.seed)
        self.vehicle_port = 0
        self.daemon_addr: tuple[str, int] | None = None
        # What the daemon sends also goes here, as an autopilot forwards it to its ground station's link
        # (a link of its own: the faults are the daemon's link's).
        self.ground_station = ground_station
        self.passed = self.lost = self.dropped_requests = 0
        self._tasks: set[asyncio.Task[None]] = set()

    async def start(self, vehicle_port: int) -> int:
        loop = asyncio.get_running_loop()
        self.vehicle_port = vehicle_port
        proxy = self

        class Side(asyncio.DatagramProtocol):
            def __init__(self, to_vehicle: bool) -> None:
                self.to_vehicle = to_vehicle

            def datagram_received(self, data: bytes, addr: tuple[str, int]) -> None:
                proxy._arrive(data, addr, self.to_vehicle)

            def error_received(self, exc: Exception) -> None:
                pass

        self.front, _ = await loop.create_datagram_endpoint(lambda: Side(True), local_addr=("127.0.0.1", 0))
        self.back, _ = await loop.create_datagram_endpoint(lambda: Side(False), local_addr=("127.0.0.1", 0))
        return self.front.get_extra_info("sockname")[1]

    def _arrive(self, data: bytes, addr: tuple[str, int], to_vehicle: bool) -> None:
        if to_vehicle:
            self.daemon_addr = addr
            if self.ground_station is not None:
                self.back.sendto(data, self.ground_station)
        elif addr[1] != self.vehicle_port:
            return  # a vehicle we have unplugged (an emulator restart)
        f = self.faults
        t = self.now_s()
        if (f.outage is not None and f.outage[0] <= t < f.outage[1]) or self.rng.random() < f.loss:
            self.lost += 1
            return
        one_way = f.telemetry_outage
        if not to_vehicle and one_way is not None and one_way[0] <= t < one_way[1]:
            self.lost += 1
            return
        if to_vehicle and f.drop_stream_requests and _is_stream_request(data):
            self.dropped_requests += 1
            return
        copies = 2 if self.rng.random() < f.duplicate else 1
        for _ in range(copies):
            delay = self.rng.uniform(0.0, f.jitter_s) if f.jitter_s > 0 else 0.0
            if delay <= 0.0:
                self._deliver(data, to_vehicle)
            else:
                task = asyncio.get_running_loop().create_task(self._later(delay, data, to_vehicle))
                self._tasks.add(task)
                task.add_done_callback(self._tasks.discard)

    async def _later(self, delay_s: float, data: bytes, to_vehicle: bool) -> None:
        await self.clock.sleep(delay_s)
        self._deliver(data, to_vehicle)

    def _deliver(self, data: bytes, to_vehicle: bool) -> None:
        self.passed += 1
        if to_vehicle:
            self.back.sendto(data, ("127.0.0.1", self.vehicle_port))
        elif self.daemon_addr is not None:
            self.front.sendto(data, self.daemon_addr)

    def close(self) -> None:
        for t in self._tasks:
            t.cancel()
        self.front.close()
        self.back.close()


def _is_stream_request(data: bytes) -> bool:
    msgs = mavlink.MAVLink(None).parse_buffer(data) or []
    return any(m.get_type() == "COMMAND_LONG" and m.command == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL for m in msgs)


@dataclass
class Audit:
    """Every frame of the daemon, in order: setpoints sent outside GUIDED are violations.

    Each setpoint's turn rate, as the autopilot flies it, is recorded too (the largest in
    `max_turn_rate_rad_s`): a velocity setpoint's yaw rate; a bank's eta g tan(roll) / U; a heading
    target's bank as ArduPlane's controller makes it, GUIDED_P x (target - the last yaw heard), within
    atan(param3 / g). `beyond_roll` counts ArduPlane bank setpoints that also force pitch, yaw or
    throttle (any type_mask but 0xC6).
    """

    autopilot: Autopilot = Autopilot.ARDUPILOT
    vtype: VehicleType = VehicleType.COPTER
    speed_m_s: float = 10.0
    turn_efficiency: float = 1.0
    guided_p: float = 5000.0
    last_mode: int | None = None
    last_yaw_rad: float | None = None
    setpoints: int = 0
    outside_guided: int = 0
    max_turn_rate_rad_s: float = 0.0
    beyond_roll: int = 0
    mode_requests: list[int] = field(default_factory=list)
    _parser: mavlink.MAVLink = field(default_factory=lambda: mavlink.MAVLink(None))

    def __call__(self, frame: bytes, outgoing: bool) -> None:
        self._parser.buf, self._parser.buf_index = bytearray(), 0
        for m in self._parser.parse_buffer(frame) or ():
            t = m.get_type()
            if not outgoing and t == "HEARTBEAT" and m.get_srcComponent() == 1:
                self.last_mode = m.custom_mode
            elif not outgoing and t == "ATTITUDE":
                self.last_yaw_rad = m.yaw
            elif outgoing and (t in SETPOINTS or (t == "COMMAND_INT" and m.command == CHANGE_HEADING)):
                self.setpoints += 1
                if self.last_mode is None or not is_guided(self.autopilot, self.vtype, self.last_mode):
                    self.outside_guided += 1
                self.max_turn_rate_rad_s = max(self.max_turn_rate_rad_s, self._turn_rate(t, m))
            elif outgoing and t == "COMMAND_LONG" and m.command == mavlink.MAV_CMD_DO_SET_MODE:
                self.mode_requests.append(int(m.param2))

    def _turn_rate(self, t: str, m: mavlink.MAVLink_message) -> float:
        g = 9.80665
        if t == "SET_POSITION_TARGET_LOCAL_NED":
            return abs(m.yaw_rate)
        if t == "SET_ATTITUDE_TARGET":
            w, x, y, z = m.q
            roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
            if self.autopilot is Autopilot.ARDUPILOT and m.type_mask != 0xC6:
                self.beyond_roll += 1
            return self.turn_efficiency * g * abs(math.tan(roll)) / self.speed_m_s
        limit = math.atan(max(m.param3, 0.05) / g)  # ArduPlane's bank limit from param3
        if self.last_yaw_rad is None:
            bank = limit
        else:
            error = math.remainder(math.radians(m.param2) - self.last_yaw_rad, 2 * math.pi)
            bank = min(limit, math.radians(abs(error) * self.guided_p / 100.0))
        return self.turn_efficiency * g * math.tan(bank) / self.speed_m_s


def daemon_config(scenario_path: Path, port: int, **overrides: object) -> Config:
    o = DEFAULT_ORIGIN
    doc: dict[str, object] = {
        "connection": f"udpout:127.0.0.1:{port}",
        "world": {"scenario": str(scenario_path)},
        "vehicle": "from_scenario",
        "origin": {"lat_deg": o.lat_deg, "lon_deg": o.lon_deg, "alt_m": o.alt_m},
        "arming": {"rule": "auto"},  # armed from the start: these flights test the daemon, not the arming rule
        "mission": "point_and_go",  # the supervisor's avoidance is what these flights test (route goes round)
    }
    doc.update(overrides)
    return parse_config(doc, "test")


@dataclass
class Flight:
    scenario: Scenario
    clock: ScaledClock
    emulator: Emulator
    service: Service
    audit: Audit
    proxy: FaultyProxy | None
    daemon: asyncio.Task[None]
    vehicle_address: str

    def phase(self) -> object:
        r = self.service.last_report
        return None if r is None else r.phase

    def reached(self) -> bool:
        p = self.emulator.pose
        tx, ty = self.scenario.target
        return math.hypot(tx - p.x_m, ty - p.y_m) <= self.scenario.arrival_radius_m

    async def until(self, predicate: Callable[[], bool], limit_s: float) -> bool:
        """Wait (simulated time) until predicate() holds or `limit_s` passed; raise if the daemon died."""
        t_end = self.clock.now_s() + limit_s
        while self.clock.now_s() < t_end:
            if self.daemon.done():
                self.daemon.result()
                raise AssertionError("the daemon stopped")
            if predicate():
                return True
            await self.clock.sleep(0.1)
        return predicate()

    async def fly_to_target(self) -> bool:
        return await self.until(self.reached, self.scenario.max_time_s)


@asynccontextmanager
async def flight(
    scenario_path: Path,
    *,
    speedup: float = 10.0,
    faults: Faults | None = None,
    autopilot: str = "ardupilot",
    vehicle_type: str = "copter",
    emulator_kwargs: dict[str, object] | None = None,
    link: str = "udp",
    ground_station: tuple[str, int] | None = None,
    **config: object,
) -> AsyncIterator[Flight]:
    """The emulator on udpin, (a faulty proxy,) the daemon on udpout: a flight in progress (no pass of the collector
    over the test process meanwhile: `frozen_for_flight`, as `tests.loopback.fly`)."""
    with frozen_for_flight(collect=False):
        async with _flight(scenario_path, speedup, faults, autopilot, vehicle_type, emulator_kwargs, link,
                           ground_station, config) as f:  # fmt: skip
            yield f


@asynccontextmanager
async def _flight(
    scenario_path: Path,
    speedup: float,
    faults: Faults | None,
    autopilot: str,
    vehicle_type: str,
    emulator_kwargs: dict[str, object] | None,
    link: str,
    ground_station: tuple[str, int] | None,
    config: dict[str, object],
) -> AsyncIterator[Flight]:
    sc = load_scenario(scenario_path)
    clock = ScaledClock(speedup)
    emu = Emulator(sc, autopilot=autopilot, vehicle_type=vehicle_type, clock=clock, **(emulator_kwargs or {}))
    listen = "udpin:127.0.0.1:0" if link == "udp" else "tcpin:127.0.0.1:0"
    async with asyncio.timeout(max(30.0, 3.0 * sc.max_time_s / speedup + 10.0)), emu.running(listen):
        _, vport = await emu.wait_ready()
        proxy = None
        port = vport
        if faults is not None or ground_station is not None:
            proxy = FaultyProxy(faults or Faults(), clock, emu.now_s, ground_station)
            port = await proxy.start(vport)
        if link != "udp":
            config = {"connection": f"tcp:127.0.0.1:{port}", **config}
        cfg = daemon_config(scenario_path, port, autopilot={"flavour": autopilot, "type": vehicle_type}, **config)
        audit = audit_for(cfg, cfg.vehicle_config().speed_m_s)
        svc = Service(cfg, clock=clock, tap=audit)
        daemon = asyncio.create_task(svc.run(), name="daemon")
        try:
            yield Flight(sc, clock, emu, svc, audit, proxy, daemon, f"udpin:127.0.0.1:{vport}")
        finally:
            daemon.cancel()
            with suppress(asyncio.CancelledError):
                await daemon
            if proxy is not None:
                proxy.close()
        assert_within_turn_limit(svc, audit)


def audit_for(cfg: Config, speed_m_s: float) -> Audit:
    """The tap that reads every setpoint as the autopilot flies it (a plane's bank at its turn efficiency)."""
    ap = cfg.autopilot
    return Audit(ap.flavour, ap.type, speed_m_s, fixed_wing(cfg).turn_efficiency)


def assert_within_turn_limit(svc: Service, audit: Audit) -> None:
    """No setpoint the daemon sent asks for more than omega_max (the configured one, or the first it learnt)."""
    w = svc.cfg.vehicle_config().max_turn_rate_rad_s
    if w is None and svc.controller is not None:
        w = svc.controller.limits.max_turn_rate_rad_s
    if w is not None:
        assert audit.max_turn_rate_rad_s <= w * (1.0 + 1e-6) + 1e-9, (
            f"a setpoint asked for {audit.max_turn_rate_rad_s:.4f} rad/s, beyond omega_max {w:.4f}"
        )
