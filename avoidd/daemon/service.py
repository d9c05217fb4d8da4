"""The asyncio daemon: one TaskGroup of receive, control tick, send and heartbeat.

trio's habits: every task is a child of one `asyncio.TaskGroup`, so a task
that fails cancels its siblings and `run()` raises (the command line exits
non-zero and systemd restarts the service); telemetry goes into latest-value
slots (a slow tick reads the newest sample, never a backlog); the setpoint
goes out from the tick that decided it (no heartbeat heard in between can
make it stale), mode requests and heartbeats through a bounded queue;
deadlines are `asyncio.timeout`; time comes from an injectable clock
(`now_s()` and `async sleep(s)`, `time.monotonic` by default, K times faster
for `--speedup`). The `finally` leaves the vehicle safe: a zero turn-rate
setpoint if it was commanding, and the mode it found handed back.

All decisions are `avoidd.daemon.control.Controller`'s (no I/O); this module only
moves bytes and time, through the parts it composes, each small and testable on a
fake clock: `Metronome` (the tick's grid and which wake-ups tick), `Slots` (the
latest-value slots), `Outbox` (the control queue and every write), `Reporter` and
`SystemdStatus` (latency windows, status lines, systemd's notify state),
`Tuning` (the autopilot's parameters and stream rates), `Heartbeats` (what goes out with
each heartbeat), `setpoint_bytes` (the setpoint's frame), `FenceWatch`, `FenceSwap` and `FenceJudge` (the
fence: downloaded, installed, judged), and `Narrator` and `Announcer` (what it says: the log, STATUSTEXT and
NAMED_VALUE_* for the ground station).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from collections.abc import Callable

from avoidd.clock import Clock, MonotonicClock
from avoidd.daemon.announce import Announcer, Narrator, Say
from avoidd.daemon.arming import answer_command
from avoidd.daemon.config import Config
from avoidd.daemon.control import Command, Controller, Telemetry, TickReport
from avoidd.daemon.errors import ServiceError
from avoidd.daemon.fence import FenceWatch, index_cell_m, world_with
from avoidd.daemon.fence_judge import FenceJudge
from avoidd.daemon.fence_swap import FenceSwap
from avoidd.daemon.heartbeat import Heartbeats
from avoidd.daemon.link_guard import LinkGuard
from avoidd.daemon.mavsdk_backend import MavsdkSetpoints
from avoidd.daemon.metronome import TELEMETRY_LOCK_SLACK, Metronome, missed_periods
from avoidd.daemon.notify import Notifier, watchdog_interval_s
from avoidd.daemon.outbox import Outbox, Tap, both_taps
from avoidd.daemon.protocol import (
    CommandAck,
    CommandRequest,
    Connection,
    Home,
    MissionAck,
    MissionCount,
    MissionItem,
    ParamValue,
)
from avoidd.daemon.recording import Recorder, open_recorder
from avoidd.daemon.reporter import Latency, Reporter, SystemdStatus
from avoidd.daemon.route_mission import route_for
from avoidd.daemon.sensing_tasks import sensing_for
from avoidd.daemon.setpoints import setpoint_bytes
from avoidd.daemon.slots import Slots
from avoidd.daemon.transport import Transport, open_transport, use_guard
from avoidd.daemon.tuning import MAV_CMD_SET_MESSAGE_INTERVAL, Tuning
from avoidd.files.signing import signing_timestamp
from avoidd.frames import GeoOrigin
from avoidd.vehicle import VehicleLimits
from avoidd.world import KnownWorld

__all__ = ["Latency", "Service", "ServiceError", "Tap", "TELEMETRY_LOCK_SLACK", "missed_periods", "run_service"]

log = logging.getLogger("avoidd.service")


class Service:
    """The daemon over one transport; `await run()` until cancelled or failed."""

    def __init__(
        self,
        cfg: Config,
        *,
        clock: Clock | None = None,
        transport: Transport | None = None,
        tap: Tap | None = None,
        on_tick: Callable[[TickReport], None] | None = None,
    ) -> None:
        self.cfg = cfg
        self.clock: Clock = clock or MonotonicClock()
        self.transport = transport
        self.tap = tap
        self.on_tick = on_tick
        ap = cfg.autopilot
        origin = GeoOrigin(*cfg.origin) if cfg.origin is not None else None
        datagrams = cfg.endpoint.kind in ("udpin", "udpout")
        self.conn = Connection(ap.sysid, ap.compid, own_sysid=cfg.own_sysid, origin=origin, datagrams=datagrams)
        if cfg.signing is not None:  # MAVLink 2 signing; its timestamps are wall-clock time, as MAVLink defines them
            s = cfg.signing
            self.conn.enable_signing(s.key, s.link_id, signing_timestamp(time.time()), s.allow_unsigned)
        # link_guard: who the peer of udpin or tcpin is (docs/link.md); use_guard in run() gives it to the transport.
        self.guard = LinkGuard.for_autopilot(
            ap.sysid, ap.compid, cfg.signing, cfg.failsafe.heartbeat_timeout_s, signing_timestamp(time.time())
        )
        self.slots = Slots(cfg.position_source)
        self.metronome = Metronome(self.clock, cfg.tick_s, self.slots.wake_tick)
        self.outbox = Outbox(self.conn, self.clock, cfg.failsafe.send_failure_timeout_s)
        self.reporter = Reporter(f"{ap.sysid}/{ap.compid}", cfg.endpoint.label)
        self.narrator, self.announcer = Narrator(), Announcer(self.conn)
        self.tuning = Tuning(cfg, self.conn, send=self.outbox.queue, say=self._say)
        self.turn_params = self.tuning.params
        self.controller: Controller | None = None
        self.last_report: TickReport | None = None
        self.world = cfg.scenario.world() if cfg.scenario is not None else KnownWorld(())
        self.world = world_with(cfg, self.world, cfg.world.obstacles)  # + the configured world files
        # A shadow-mapped world (chapter 6): the supervisor flies what `sensing` knows, updated off the tick.
        self.sensing = sensing_for(cfg, self.world, self.slots, self.clock, say=self._say)
        base = len(self.world.obstacles) if cfg.world.fence else None  # the fence's zones come after these
        self.judge = FenceJudge(cfg, base, sensing=self.sensing is not None)  # theorem 3 in flight (fence_judge)
        # the fence's worlds, built and judged off the loop (fence_swap), installed between two ticks
        self.fence_swap = FenceSwap(self._cell_m, self._limits_now, self.judge.verdict, self._install_world)
        self.fence = (
            FenceWatch(
                self.conn,
                self.clock,
                self.world.obstacles,
                cfg.world.fence_refresh_s,
                send=self.outbox.queue,
                swap=self.fence_swap.request,
            )
            if cfg.world.fence
            else None
        )
        self.recorder: Recorder | None = None
        # setpoint.backend mavsdk: the setpoints go through MAVSDK on a second link (avoidd.daemon.mavsdk_backend).
        mavsdk = cfg.setpoint.backend == "mavsdk"
        self.backend = MavsdkSetpoints(cfg.setpoint.mavsdk_address, on_sent=self._backend_sent) if mavsdk else None
        self._put_tick_s: float | None = None  # the tick whose command the backend was given last
        self.systemd = SystemdStatus(Notifier.from_env(), watchdog_interval_s())

    # ------------------------------------------------------------------ what others read

    @property
    def telemetry(self) -> Telemetry:
        return self.slots.telemetry

    @property
    def params(self) -> dict[str, float]:
        """The turn-limit parameters received from the autopilot."""
        return self.turn_params.values

    @property
    def overruns(self) -> int:
        """Periods of the tick grid that passed without a tick."""
        return self.metronome.overruns

    @property
    def send_failures(self) -> int:
        return self.outbox.send_failures

    @property
    def position_to_send(self) -> Latency:
        return self.reporter.position_to_send

    @property
    def tick_to_send(self) -> Latency:
        return self.reporter.tick_to_send

    # ------------------------------------------------------------------ lifecycle

    async def run(self) -> None:
        """Open the link and run the tasks; raises when one fails (after leaving the vehicle safe)."""
        if self.transport is None:
            self.transport = await open_transport(self.cfg.endpoint)
        use_guard(self.transport, self.guard, self.clock.now_s)  # link_guard
        self.recorder = open_recorder(self.cfg.recording, self.clock.now_s)
        if self.recorder is not None:  # every frame, both directions, into the session's tlog
            self.tap = both_taps(self.recorder.tap, self.tap)
        self.outbox.attach(self.transport, self.tap)
        log.info(
            "avoidd on %s: autopilot %s/%s sysid %d compid %d, mission %s, tick %g Hz",
            self.cfg.connection,
            self.cfg.autopilot.flavour.value,
            self.cfg.autopilot.type.value,
            self.cfg.autopilot.sysid,
            self.cfg.autopilot.compid,
            self.cfg.mission,
            self.cfg.rates.tick_hz,
        )
        try:
            async with asyncio.TaskGroup() as tg:
                tg.create_task(self._receive(), name="receive")
                tg.create_task(self.metronome.run(), name="metronome")
                tg.create_task(self._tick(), name="tick")
                tg.create_task(self.outbox.run(), name="send")
                tg.create_task(self._heartbeat(), name="heartbeat")
                if self.fence is not None:
                    tg.create_task(self.fence.run(), name="fence")
                    tg.create_task(self.fence_swap.run(), name="fence swap")
                if self.sensing is not None:
                    tg.create_task(self.sensing.run(self.telemetry), name="mapping")
                if self.backend is not None:
                    tg.create_task(self.backend.run(), name="mavsdk")
        finally:
            self._leave_safe()
            if self.recorder is not None:
                self.recorder.close()
            self.transport.close()

    def _leave_safe(self) -> None:
        self.systemd.stopping()
        c = self.controller
        if c is None or not c.phase.commanding:
            return
        heading = c.reckoning.heading_rad(self.clock.now_s(), 0.0)  # the last measured, dead-reckoned: no default
        if heading is not None and c.wind is not None:
            heading = c.wind.nose_heading_rad(self.clock.now_s())  # wind: the nose, not the course
        try:
            if heading is not None:
                self.outbox.write(self._encode(Command(0.0, heading)), may_raise=False)
            if c.cfg.mission == "autopilot" and c.found_mode is not None:
                self.outbox.write(self.conn.set_mode_bytes(self.cfg.autopilot.flavour, c.found_mode), may_raise=False)
            log.info(  # the normal end of a flight it had (a stop, a signal): said, not warned
                "stopping while commanding: sent a zero turn-rate setpoint%s",
                " and handed back the mode it found" if c.cfg.mission == "autopilot" else "",
            )
        except OSError as e:
            log.error("could not leave the vehicle safe on exit: %s", e)

    # ------------------------------------------------------------------ tasks

    async def _receive(self) -> None:
        assert self.transport is not None
        while True:
            data = await self.transport.recv()
            now = self.clock.now_s()
            if self.tap is not None:
                self.tap(data, False)
            for ev in self.conn.receive_data(data):
                self._on_event(ev, now)

    def _on_event(self, ev: object, now: float) -> None:
        if self.sensing is not None:  # poses and scans for the knowledge (avoidd.daemon.range_feed)
            self.sensing.on_event(ev, now)
        if self.slots.put(ev, now):  # telemetry: into its latest-value slot
            return
        if isinstance(ev, Home):
            if self.conn.origin is None:
                self.conn.origin = ev.local_origin()
                log.info(
                    "origin from the vehicle's home: %.7f, %.7f", self.conn.origin.lat_deg, self.conn.origin.lon_deg
                )
        elif isinstance(ev, ParamValue):
            self.tuning.on_param(ev.name, ev.value, self.controller, now)
        elif isinstance(ev, (MissionCount, MissionItem, MissionAck)):
            if self.fence is not None:
                self.fence.on_event(ev, now)
        elif isinstance(ev, CommandAck) and ev.command == MAV_CMD_SET_MESSAGE_INTERVAL:
            self.tuning.on_ack(ev.result, now)
        elif isinstance(ev, CommandAck) and ev.result != 0:
            self.reporter.refused(ev.command, ev.result)
        elif isinstance(ev, CommandRequest):  # to avoidd itself: the arming rule's (avoidd.daemon.arming)
            ack, told = answer_command(self.conn, self.cfg.arming, self.controller, ev)
            self.outbox.queue(ack)
            if told is not None:
                self._say(Say(told[0], "arming", told[1]))

    def _say(self, s: Say) -> None:
        """A message for the ground station outside the tick (the tick's own go through the narrator)."""
        for frame in self.announcer.frames(self.clock.now_s(), [s]):
            self.outbox.queue(frame)

    def _cell_m(self) -> float:
        return self.world.cell_m if self.world.obstacles else index_cell_m(self.cfg)

    def _limits_now(self) -> VehicleLimits | None:
        return self.controller.limits if self.controller is not None else None

    def _install_world(self, world: KnownWorld, lim: VehicleLimits | None, why: str | None) -> None:
        """The fence's new world in place of the supervisor's (on the loop, between two ticks), with its verdict."""
        self.world = world
        if self.controller is not None:
            self.controller.set_world(world)
            self.judge.installed(self.controller, world, lim, why)

    async def _make_controller(self) -> Controller:
        """The controller, once the turn-rate limit is known (from the configuration or the autopilot)."""
        if self.fence is not None:
            await self.fence.wait_first()  # never fly without the autopilot's fence
        if self.backend is not None:  # never engage before the setpoint link is up
            await self.backend.connected.wait()
        limits = await self.tuning.limits(self.clock)
        await self.fence_swap.settled()  # its world installed (and one refreshed while the limits were awaited)
        world = self.world
        if self.sensing is not None:  # the first knowledge (Obst_0): the first position's, or the first scan's
            world = await self.sensing.initial_world(self.telemetry, limits)
        self.controller = c = Controller(self.cfg, world, limits)  # a fence swap from now on installs into it
        self.tuning.apply(c)
        await self.judge.first(c, world)
        self.reporter.budget(c.limits, self.cfg.failsafe.latency_budget_s)
        return c

    async def _tick(self) -> None:
        """The control tick: on each new position, and on the metronome's grid when none came for a period.

        Which wake-ups tick is `Metronome.take`'s rule: a position received within half a period of
        the last one a tick used waits; the metronome makes the rate at least tick_hz whatever the
        telemetry's rate.
        """
        self.controller = c = await self._make_controller()
        # mission: route, its plans off the tick (route_mission.py); the object-level mapping gives it the optimistic
        # world, a range sensor's knowledge is planned on as it is (and proves no absence of a route)
        self.route = route = route_for(c, getattr(self.sensing, "mapping", self.sensing), self.tuning.turn_limit)
        self.reporter.start(self.clock.now_s())
        while True:
            await self.slots.tick_woken()
            now = self.clock.now_s()
            if not self.metronome.take(now, self.slots.pending_position_rx_s()):
                continue
            self.slots.position_pending = False
            world = self.slots.take_world()
            if world is not None:  # a knowledge update finished since the last tick: swap it in
                c.set_world(world)
            cmd, report = c.tick(now, self.telemetry)
            self._put_tick_s = None  # (a command the backend sends late is reissued only if it is still the latest)
            self.last_report = report
            if cmd.set_mode is not None:
                self.outbox.queue(self.conn.set_mode_bytes(self.cfg.autopilot.flavour, cmd.set_mode))
            if cmd.turn_rate_rad_s is not None:
                pos = self.telemetry.position
                if self.backend is not None:
                    self.backend.put(c.limits.speed_m_s, cmd.turn_rate_rad_s, now, pos.rx_s if pos else now)
                    self._put_tick_s = now
                else:
                    # Sent here, not handed to the send task: a heartbeat received in between (the
                    # pilot's switch out of guided) would have found it decided and still going out.
                    self.outbox.flush()  # this tick's mode request first
                    if self.outbox.write(self._encode(cmd)):
                        c.sent(now, self.clock.now_s())
                        self._sent(now, pos.rx_s if pos is not None else now)
            for say in route.after_tick(now, c, report) if route is not None else ():  # the next tick's mission
                self._say(say)
            for frame in self.announcer.frames(now, self.narrator.observe(now, report)):
                self.outbox.queue(frame)
            for frame in self.announcer.values(now, report):
                self.outbox.queue(frame)
            if self.on_tick is not None:
                self.on_tick(report)
            self.systemd.tick(now, report, heard=self.telemetry.heartbeat is not None)
            self.reporter.tick(
                now, report, self.conn.stats, self.send_failures, self.overruns, self.guard.refused, self.telemetry
            )

    def _encode(self, cmd: Command) -> bytes:
        limits = self.controller.limits if self.controller is not None else None
        return setpoint_bytes(self.conn, self.cfg, limits, cmd, self.tuning.plane)

    def _backend_sent(self, tick_s: float, rx_s: float) -> None:
        """MAVSDK sent the command of the tick at `tick_s`: it acts from now + T_d if it is still the latest."""
        if self.controller is not None and tick_s == self._put_tick_s:
            self.controller.sent(tick_s, self.clock.now_s())
        self._sent(tick_s, rx_s)

    def _sent(self, tick_s: float, rx_s: float) -> None:
        """A setpoint went out: its latency from the tick and from the position it answers."""
        self.reporter.sent(self.clock.now_s(), tick_s, rx_s, self.last_report)

    async def _heartbeat(self) -> None:
        period = 1.0 / self.cfg.rates.heartbeat_hz
        heartbeats = Heartbeats(self.conn, self.tuning.streams)
        while True:
            c = self.controller
            mode = c.last_decision.mode.value if c and c.last_decision else None
            heard = self.telemetry.heartbeat is not None
            for frame in heartbeats.frames(mode, heard, self.turn_params.missing(), self.clock.now_s()):
                self.outbox.queue(frame)
            await self.clock.sleep(period)


async def run_service(cfg: Config, **kwargs: object) -> None:
    """Run the daemon until cancelled (Ctrl-C, SIGTERM) or a task fails."""
    svc = Service(cfg, **kwargs)  # type: ignore[arg-type]
    with contextlib.suppress(asyncio.CancelledError):
        await svc.run()
