"""The daemon (`avoidd.daemon.service.Service`) against sim_bridge's emulator on 127.0.0.1, on one scaled clock.

`fly(scenario_path, config)` flies until the vehicle reaches the scenario's
target (or its time is up) and returns what both sides saw: the emulator's
trajectory, the daemon's mode transitions (service-clock seconds) and the
service itself (its counters, its recorder). `config` is the daemon's YAML
document minus the connection, which is filled in with the emulator's port.
With ``link="udpin"`` or ``"tcpin"`` the daemon listens (on 127.0.0.1, a free
port) and the emulator connects to it (udpout or tcp), as an autopilot or a
router does.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from avoidd.daemon.config import parse_config
from avoidd.daemon.control import TickReport
from avoidd.daemon.engage import Phase
from avoidd.daemon.service import Service
from avoidd.files.reader import frozen_for_flight
from avoidd.files.scenario import load_scenario
from avoidd.supervisor import Mode
from sim_bridge import DEFAULT_ORIGIN, Emulator, ScaledClock
from tests.faults import Audit, assert_within_turn_limit, audit_for

SMALL = """
name: one_circle_ahead
vehicle: {speed_m_s: 10.0, max_turn_rate_rad_s: 0.5, delay_s: 0.05, step_s: 0.05}
start: [0.0, 0.0, 0.0]
target: [300.0, 10.0]
arrival_radius_m: 10.0
max_time_s: 60.0
obstacles:
  - {type: circle, center: [150.0, 0.0], radius: 30.0}
  - {type: polygon, points: [[220.0, 40.0], [260.0, 40.0], [260.0, 90.0], [220.0, 90.0]]}
"""

ORIGIN = {"lat_deg": DEFAULT_ORIGIN.lat_deg, "lon_deg": DEFAULT_ORIGIN.lon_deg, "alt_m": DEFAULT_ORIGIN.alt_m}


def write_small(tmp_path: Path) -> Path:
    p = tmp_path / "world.yaml"
    p.write_text(SMALL)
    return p


def base_config(tick_hz: float = 20.0) -> dict[str, Any]:
    """The parts of the daemon's configuration every loopback test shares."""
    return {
        "autopilot": {"flavour": "ardupilot", "type": "copter", "sysid": 1, "compid": 1},
        "mission": "point_and_go",
        # Armed from the start, as before the arming rule: these tests fly the daemon, not the rule
        # (tests/daemon/test_arming.py flies the default, armed by a ground station's command).
        "arming": {"rule": "auto"},
        "origin": dict(ORIGIN),
        "rates": {"tick_hz": tick_hz},
        "failsafe": {"telemetry_timeout_s": 0.5},
        "recording": {"enabled": False},
    }


@dataclass
class Flight:
    emu: Emulator
    svc: Service
    modes: list[tuple[float, Mode]] = field(default_factory=list)  # (service clock s, mode) at each change
    reached: bool = False
    audit: Audit = field(default_factory=Audit)


def commanding_ticks(reports: list[TickReport], times: list[float]) -> Callable[[Flight], Awaitable[None]]:
    """A `during` for `fly`: every commanding tick's report with a decision into `reports`, its service-clock time
    into `times` (the daemon's own on_tick, if any, still called)."""

    async def during(f: Flight) -> None:
        seen = f.svc.on_tick

        def count(r: TickReport) -> None:
            if seen is not None:
                seen(r)
            if r.phase is Phase.COMMANDING and r.decision is not None:
                reports.append(r)
                times.append(f.svc.clock.now_s())

        f.svc.on_tick = count
        await asyncio.Event().wait()

    return during


async def fly(scenario_path: Path, config: dict[str, Any], **options: Any) -> Flight:
    """Fly (`_fly`'s options) with no pass of the collector over the test process mid-flight (`frozen_for_flight`:
    a full pass over it took 35-177 ms, at speedup 4-8 up to 1.4 simulated seconds flown blind)."""
    with frozen_for_flight(collect=False):
        return await _fly(scenario_path, config, **options)


async def _fly(
    scenario_path: Path,
    config: dict[str, Any],
    *,
    speedup: float = 8.0,
    emulator: dict[str, Any] | None = None,
    max_s: float | None = None,
    transport: Any = None,
    prepare: Callable[[Emulator], None] | None = None,
    during: Callable[[Flight], Awaitable[None]] | None = None,
    link: str = "udpout",
) -> Flight:
    """Fly; `prepare(emulator)` before it serves (signing, say), `during(flight)` as a task while it flies."""
    sc = load_scenario(scenario_path)
    clock = ScaledClock(speedup)
    # `emulator` adds to or overrides these: {"realism": "ardupilot"} flies ArduCopter as fitted to its SITL.
    options: dict[str, Any] = {"autopilot": "ardupilot", "vehicle_type": "copter", "mode": "hold", **(emulator or {})}
    emu = Emulator(sc, clock=clock, **options)
    if prepare is not None:
        prepare(emu)
    if link == "udpout":  # the daemon sends to the emulator's port
        async with emu.running("udpin:127.0.0.1:0"):
            _, port = await emu.wait_ready()
            cfg = parse_config({**config, "connection": f"udpout:127.0.0.1:{port}"}, "<test>", scenario_path.parent)
            audit = audit_for(cfg, sc.limits.speed_m_s)  # every setpoint's turn rate, checked against omega_max
            flight = Flight(emu, Service(cfg, clock=clock, transport=transport, tap=audit), audit=audit)
            daemon = asyncio.create_task(flight.svc.run())
            return await _until_done(flight, daemon, sc, clock, max_s, during)
    # The daemon listens; the emulator connects once it knows the port.
    cfg = parse_config({**config, "connection": f"{link}:127.0.0.1:0"}, "<test>", scenario_path.parent)
    audit = audit_for(cfg, sc.limits.speed_m_s)
    flight = Flight(emu, Service(cfg, clock=clock, transport=transport, tap=audit), audit=audit)
    daemon = asyncio.create_task(flight.svc.run())
    try:
        while flight.svc.transport is None or flight.svc.transport.local_address[1] == 0:
            assert not daemon.done(), "the daemon stopped before it listened"
            await asyncio.sleep(0.005)
    except BaseException:
        daemon.cancel()
        raise
    port = flight.svc.transport.local_address[1]
    async with emu.running(f"{'udpout' if link == 'udpin' else 'tcp'}:127.0.0.1:{port}"):
        return await _until_done(flight, daemon, sc, clock, max_s, during)


async def _until_done(
    flight: Flight,
    daemon: asyncio.Task[None],
    sc: Any,
    clock: ScaledClock,
    max_s: float | None,
    during: Callable[[Flight], Awaitable[None]] | None,
) -> Flight:
    """Watch the flight until the target is reached, its time is up or the daemon stops; then stop the daemon."""
    emu = flight.emu

    def on_tick(r: TickReport) -> None:
        if r.decision is not None and (not flight.modes or flight.modes[-1][1] is not r.decision.mode):
            flight.modes.append((clock.now_s(), r.decision.mode))

    flight.svc.on_tick = on_tick
    side = asyncio.create_task(during(flight)) if during is not None else None
    tx, ty = sc.target
    limit = sc.max_time_s if max_s is None else max_s
    try:
        while emu.now_s() <= limit and not daemon.done():
            p = emu.pose
            if math.hypot(tx - p.x_m, ty - p.y_m) <= sc.arrival_radius_m:
                flight.reached = True
                break
            await clock.sleep(sc.limits.step_s)
    finally:
        if side is not None:
            if side.done() and side.exception() is not None:
                raise side.exception()  # type: ignore[misc]
            side.cancel()
        daemon.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await daemon
    assert_within_turn_limit(flight.svc, flight.audit)
    return flight
