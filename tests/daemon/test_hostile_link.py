"""The link belongs to the autopilot (issue 16, docs/link.md): hostile local processes over loopback, scaled clock.

The daemon listens (udpin or tcpin, as beside a router) and sim_bridge's emulator connects to it. An attacker
on the same host floods the daemon's UDP port from another port (10,000 datagrams a second, in a process of
its own: unsigned heartbeats of another system, one-byte junk, and positions inside the obstacle with the
autopilot's own ids), or opens a second TCP connection that sends nothing, or, on the autopilot's own path,
spoofs a position jump. Each test checks that the attacker receives nothing, that the vehicle keeps its
clearance (its swept trajectory against the real obstacles, tests/swept.py) and arrives, and that the log
says what happened.
"""

from __future__ import annotations

import asyncio
import json
import logging
import math
import re
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from avoidd.daemon.engage import Phase
from avoidd.daemon.transport import open_transport
from avoidd.files.scenario import load_scenario
from avoidd.files.signing import signing_timestamp
from avoidd.frames import GeoOrigin
from sim_bridge import DEFAULT_ORIGIN, Emulator
from tests.common import ROOT
from tests.loopback import Flight, base_config, fly, write_small
from tests.swept import assert_no_collision

KEY = bytes(range(1, 33))
FLOOD_RATE = 10_000  # datagrams a second asked of the flood
MIN_RATE = 5_000  # what it must reach on this shared machine for the test to mean something
SPEEDUP = 4.0
OBSTACLE = (150.0, 0.0)  # the circle of tests.loopback.SMALL (radius 30 m)
ORIGIN = GeoOrigin(DEFAULT_ORIGIN.lat_deg, DEFAULT_ORIGIN.lon_deg, DEFAULT_ORIGIN.alt_m)
LOST = ("heartbeat_lost", "telemetry_stale")
EPS0_M = 4.0  # epsilon of tests.loopback.SMALL at 20 Hz: (T_d + 7 tau) U; the clearance an unattacked flight keeps


def config(tmp_path: Path, world: Path, signing: bool) -> dict:  # type: ignore[type-arg]
    d = {**base_config(), "world": {"scenario": str(world)}, "vehicle": "from_scenario"}
    if signing:
        key = tmp_path / "key"
        key.write_bytes(KEY)
        key.chmod(0o600)
        d["signing"] = {"key_file": str(key)}
    return d


def sign(emu: Emulator) -> None:
    emu.link.enable_signing(KEY, signing_timestamp(time.time()))


def clearance(flight: Flight, world: Path) -> float:
    rows = flight.emu.trajectory
    return assert_no_collision(load_scenario(world), SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows]))


def lines(caplog: pytest.LogCaptureFixture) -> list[str]:
    return [r.getMessage() for r in caplog.records]


async def start_flood(port: int) -> tuple[asyncio.subprocess.Process, int]:
    lat, lon, _ = ORIGIN.to_geodetic(*OBSTACLE)
    proc = await asyncio.create_subprocess_exec(
        sys.executable, "-m", "tests.flood", str(port), str(FLOOD_RATE), "--spoof-lat-lon", repr(lat), repr(lon),
        stdin=asyncio.subprocess.PIPE, stdout=asyncio.subprocess.PIPE, cwd=ROOT,
    )  # fmt: skip
    assert proc.stdout is not None
    line = await asyncio.wait_for(proc.stdout.readline(), 30.0)
    return proc, int(line.split()[1])


async def stop_flood(proc: asyncio.subprocess.Process) -> dict:  # type: ignore[type-arg]
    assert proc.stdin is not None and proc.stdout is not None
    proc.stdin.close()
    out = await asyncio.wait_for(proc.stdout.read(), 30.0)
    await proc.wait()
    return json.loads(out.decode().strip().splitlines()[-1])


@pytest.mark.parametrize("signing", [True, False], ids=["signed", "unsigned"])
@pytest.mark.asyncio
async def test_a_udp_flood_from_another_port_reaches_nothing(
    tmp_path: Path, caplog: pytest.LogCaptureFixture, signing: bool
) -> None:
    """Signed: the flood starts before the autopilot has spoken (it never becomes the peer, spoofed ids and all).
    Unsigned: it starts once the autopilot is heard (before that, a frame with the autopilot's ids would make its
    sender the peer: without signing a system id is not authentication, docs/link.md)."""
    caplog.set_level(logging.INFO, "avoidd")
    world = write_small(tmp_path)
    transport = await open_transport("udpin:127.0.0.1:0")
    port = transport.local_address[1]
    flood: dict[str, object] = {}
    seen: list[tuple[float, float]] = []

    async def attack(flight: Flight) -> None:
        if "proc" not in flood:
            while flight.svc.telemetry.heartbeat is None:
                await asyncio.sleep(0.01)
            flood["proc"], flood["port"] = await start_flood(port)
        while True:  # every position the daemon flies on
            p = flight.svc.telemetry.position
            if p is not None:
                seen.append((p.value.x_m, p.value.y_m))  # type: ignore[union-attr]
            await flight.emu.clock.sleep(0.05)

    if signing:
        flood["proc"], flood["port"] = await start_flood(port)
        await asyncio.sleep(0.5)  # the flood is on before the daemon and the vehicle start
    try:
        f = await asyncio.wait_for(
            fly(world, config(tmp_path, world, signing), speedup=SPEEDUP, link="udpin", transport=transport,
                prepare=sign if signing else None, during=attack),
            60.0,
        )  # fmt: skip
    finally:
        if "proc" in flood:
            flood["report"] = await stop_flood(flood["proc"])  # type: ignore[arg-type]
    r = flood["report"]
    print(f"flood ({'signed' if signing else 'unsigned'}): {r}; refused by the daemon {f.svc.guard.refused}")
    assert r["rate"] >= MIN_RATE and r["sent"] >= 20_000  # type: ignore[index,operator]
    assert r["received"] == 0 and r["received_bytes"] == 0  # type: ignore[index]
    c = f.svc.controller
    assert f.reached and c is not None and not any(c.counters.get(k) for k in LOST)
    cl = clearance(f, world)
    print(f"clearance {cl:.2f} m (eps {c.limits.tolerance_m:.2f} m), arrived at {f.emu.now_s():.1f} s")
    assert cl >= 0.5 * EPS0_M
    # Its positions (inside the obstacle, with the autopilot's ids) never reached the telemetry, and the peer's
    # frames were never pushed out of the receive queue.
    assert seen and min(math.hypot(x - OBSTACLE[0], y - OBSTACLE[1]) for x, y in seen) > 30.0
    assert f.svc.transport is not None and f.svc.transport.dropped == 0
    assert f.svc.guard.refused > 0.5 * r["sent"]  # type: ignore[operator]  # the rest the kernel dropped
    text = lines(caplog)
    who = f"127.0.0.1:{flood['port']}"
    assert any(m.startswith("link: ignoring ") and f" from {who}: " in m for m in text), text
    assert any(m.startswith("link: still ignoring other sources: ") and who in m for m in text)


@pytest.mark.asyncio
async def test_a_second_tcp_client_that_sends_nothing_is_refused(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    caplog.set_level(logging.INFO, "avoidd")
    world = write_small(tmp_path)
    attacker: dict[str, object] = {}

    async def attack(flight: Flight) -> None:
        while flight.svc.controller is None or flight.svc.controller.phase is not Phase.COMMANDING:
            await asyncio.sleep(0.01)
        assert flight.svc.transport is not None
        reader, writer = await asyncio.open_connection("127.0.0.1", flight.svc.transport.local_address[1])
        attacker["port"] = writer.get_extra_info("sockname")[1]
        got = b""
        try:
            while chunk := await asyncio.wait_for(reader.read(4096), 5.0):
                got += chunk
            attacker["closed"] = True
        except ConnectionError:
            attacker["closed"] = True
        finally:
            attacker["received"] = got
            writer.close()
        await asyncio.Event().wait()

    f = await asyncio.wait_for(
        fly(world, config(tmp_path, world, False), speedup=SPEEDUP, link="tcpin", during=attack), 60.0
    )
    assert attacker["closed"] and attacker["received"] == b""
    c = f.svc.controller
    assert f.reached and c is not None and not any(c.counters.get(k) for k in LOST)
    cl = clearance(f, world)
    print(f"second TCP client: clearance {cl:.2f} m (eps {c.limits.tolerance_m:.2f} m)")
    assert cl >= 0.5 * EPS0_M
    who = f"127.0.0.1:{attacker['port']}"
    assert f"link: ignoring a TCP connection (closed unread) from {who}: the autopilot (system 1 component 1) " \
           "speaks from 127.0.0.1:" in "\n".join(lines(caplog))  # fmt: skip


@pytest.mark.asyncio
async def test_a_spoofed_position_jump_from_the_autopilots_address_is_a_departure(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """Unsigned, and from the autopilot's own address (a compromised router, a spoofed GPS): the link cannot tell,
    so the jump check does. For a second, positions 15 m north of the vehicle, at the autopilot's rate."""
    caplog.set_level(logging.INFO, "avoidd")
    world = write_small(tmp_path)
    sent = [0]

    async def spoof(flight: Flight) -> None:
        emu = flight.emu
        while (
            flight.svc.controller is None
            or flight.svc.controller.phase is not Phase.COMMANDING
            or (emu.pose.x_m < 40.0)
        ):
            await asyncio.sleep(0.01)
        m = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
        end = emu.now_s() + 1.0
        while emu.now_s() < end:
            p = emu.pose
            lat, lon, _ = ORIGIN.to_geodetic(p.x_m, p.y_m + 15.0)
            vn, ve = 10.0 * math.sin(p.heading_rad), 10.0 * math.cos(p.heading_rad)
            frame = m.global_position_int_encode(
                round(emu.now_s() * 1000), round(lat * 1e7), round(lon * 1e7), 20000, 20000,
                round(vn * 100), round(ve * 100), 0, 0,
            ).pack(m)  # fmt: skip
            emu._endpoints[0].send(frame)  # from the emulator's own socket: the peer's address
            sent[0] += 1
            await emu.clock.sleep(0.02)
        await asyncio.Event().wait()

    # The route mission: the jump's widened margin pushes the vehicle off its line, and arriving after that is
    # the route's claim (replanned once pushed off), not point-and-go's, which has none: round the circle on the
    # track it flew avoid_left / avoid_right in turn until the time limit in one CI run under load.
    doc = {**config(tmp_path, world, False), "mission": "route", "target": [300.0, 10.0]}
    f = await asyncio.wait_for(fly(world, doc, speedup=SPEEDUP, during=spoof), 60.0)
    c = f.svc.controller
    assert sent[0] >= 10 and c is not None and c.watch.jumps >= 2
    text = "\n".join(lines(caplog))
    widened = [float(w) for w in re.findall(r"tolerance widened from 4\.00 to ([\d.]+) m", text)]
    assert widened and widened[0] >= 4.0 + 15.0  # widened by the jump (epsilon was 4 m) ...
    assert "the margin returns from" in text  # ... and returned once the positions conformed again (#11 item 4)
    cl = clearance(f, world)
    print(
        f"spoofed jump: {sent[0]} frames, {c.watch.jumps} jumps, eps {c.limits.tolerance_m:.2f} m, clearance {cl:.2f} m"
    )
    assert f.reached and cl > 0.0
    text = "\n".join(lines(caplog))
    assert "vehicle departs from the model: position jumped 1" in text and "widening the margin" in text
    assert "tolerance widened from 4.00 to " in text
