"""The autopilot's fence over MAVLink: items -> zones -> obstacles, the download's state machine, and a flight.

The flight: the daemon's configuration names no obstacles, only `world: {fence: true}`;
the emulator serves the scenario's obstacles as its fence; the daemon downloads it
before it flies and reaches the target with no collision against those obstacles.
"""

from __future__ import annotations

import asyncio
from pathlib import Path
from types import SimpleNamespace

import pytest

from avoidd.daemon.config import parse_config
from avoidd.daemon.fence import (
    CIRCLE_EXCLUSION,
    CIRCLE_INCLUSION,
    MISSION_TYPE_FENCE,
    POLYGON_EXCLUSION,
    POLYGON_INCLUSION,
    RETURN_POINT,
    FenceDownload,
    fence_obstacles,
    fence_zones,
)
from avoidd.daemon.protocol import Connection, MissionAck, MissionCount, MissionItem
from avoidd.errors import InputError
from avoidd.files.scenario import load_scenario
from avoidd.frames import GeoOrigin
from tests.loopback import base_config, fly, write_small
from tests.swept import assert_no_collision

ORIGIN = GeoOrigin(47.397742, 8.545594)


def item(seq: int, command: int, p1: float, x: float, y: float) -> MissionItem:
    lat, lon, _ = ORIGIN.to_geodetic(x, y)
    return MissionItem(seq, command, 6, p1, round(lat * 1e7), round(lon * 1e7), MISSION_TYPE_FENCE)


SQUARE = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0)]


def test_items_make_zones_and_obstacles() -> None:
    items = (
        [item(i, POLYGON_EXCLUSION, 4, x, y) for i, (x, y) in enumerate(SQUARE)]
        + [item(4, RETURN_POINT, 0, 0, 0), item(5, CIRCLE_EXCLUSION, 25.0, 300.0, 0.0)]
        + [item(6 + i, POLYGON_INCLUSION, 4, 10 * x - 400, 10 * y - 400) for i, (x, y) in enumerate(SQUARE)]
        + [item(10, CIRCLE_INCLUSION, 2000.0, 0.0, 0.0)]
    )
    zones = fence_zones(tuple(items))
    assert [(z.kind, z.inclusion) for z in zones] == [
        ("polygon", False), ("circle", False), ("polygon", True), ("circle", True)
    ]  # fmt: skip
    assert zones[0].where == "the autopilot's fence: item 0..3"
    obs = fence_obstacles(tuple(items), ORIGIN)
    assert obs[0].distance(50.0, 50.0) <= 0.0 and obs[0].distance(150.0, 50.0) == pytest.approx(50.0, abs=0.01)
    assert obs[1].distance(300.0, 0.0) <= 0.0 and obs[1].distance(300.0, 50.0) == pytest.approx(25.0, abs=0.01)
    # Inclusion zones: the outside is the obstacle.
    assert obs[2].distance(100.0, 100.0) > 0.0 and obs[2].distance(700.0, 100.0) <= 0.0
    assert obs[3].distance(0.0, 0.0) > 1900.0 and obs[3].distance(0.0, 2100.0) <= 0.0


@pytest.mark.parametrize(
    ("items", "message"),
    [
        ([item(0, POLYGON_EXCLUSION, 4, 0, 0), item(1, POLYGON_EXCLUSION, 4, 1, 0)], "item 0: polygon of 4 vertices"),
        ([item(0, POLYGON_EXCLUSION, 2, 0, 0), item(1, POLYGON_EXCLUSION, 2, 1, 0)], "item 0: polygon vertex count"),
        ([item(0, CIRCLE_EXCLUSION, 0.0, 0, 0)], "item 0: circle radius"),
        ([item(0, 16, 0.0, 0, 0)], "item 0: command 16 is not a fence item"),
        ([MissionItem(3, CIRCLE_EXCLUSION, 6, 5.0, 95 * 10**7, 0, 1)], "item 3: latitude/longitude"),
    ],
)
def test_bad_fence_items_are_one_line_naming_the_item(items: list[MissionItem], message: str) -> None:
    with pytest.raises(InputError, match=rf"^the autopilot's fence: {message}"):
        fence_zones(tuple(items))


def test_download_state_machine_retries_and_notices_changes() -> None:
    d = FenceDownload(Connection(1, 1), refresh_s=30.0, timeout_s=1.0, retries=3)
    assert len(d.poll(0.0)) == 1  # MISSION_REQUEST_LIST
    assert d.poll(0.5) == [] and len(d.poll(1.0)) == 1  # unanswered for timeout_s: asked again
    assert len(d.on_event(MissionCount(2, MISSION_TYPE_FENCE), 1.1)) == 1  # MISSION_REQUEST_INT 0
    assert d.on_event(MissionCount(2, 0), 1.1) == []  # a mission, not the fence: not ours
    a, b = item(0, CIRCLE_EXCLUSION, 5, 0, 0), item(1, CIRCLE_EXCLUSION, 5, 100, 0)
    assert d.on_event(b, 1.2) == []  # out of order: ignored, asked again on timeout
    assert len(d.on_event(a, 1.3)) == 1 and len(d.on_event(b, 1.4)) == 1  # ... then MISSION_ACK
    assert d.items == (a, b) and d.changed and d.downloads == 1
    d.changed = False
    assert d.poll(10.0) == [] and len(d.poll(31.4)) == 1  # the next download, refresh_s later
    d.on_event(MissionCount(2, MISSION_TYPE_FENCE), 31.5)
    d.on_event(a, 31.6)
    d.on_event(b, 31.7)
    assert d.downloads == 2 and not d.changed  # the same fence: nothing to swap
    d.poll(61.7)
    d.on_event(MissionAck(1, MISSION_TYPE_FENCE), 61.8)  # refused
    assert d.failures == 1 and d.items == (a, b)
    for t in (92.0, 93.0, 94.0, 95.0):
        d.poll(t)
    assert d.failures == 2  # no answer to 3 requests


def test_fence_config() -> None:
    doc = {"connection": "udpin:127.0.0.1:0", "vehicle": {"speed_m_s": 10, "max_turn_rate_rad_s": 0.5},
           "target": [1, 1], "world": {"fence": True, "fence_refresh_s": 5}}  # fmt: skip
    cfg = parse_config(doc)
    assert cfg.world.fence and cfg.world.fence_refresh_s == 5.0 and cfg.scenario is None
    with pytest.raises(InputError, match=r"^<config>: world.fence: must be true or false"):
        parse_config({**doc, "world": {"fence": "yes"}})
    with pytest.raises(InputError, match=r"^<config>: world: names no obstacles"):
        parse_config({**doc, "world": {"fence": False}})


@pytest.mark.asyncio
async def test_daemon_downloads_the_emulators_fence_and_avoids_it(tmp_path: Path) -> None:
    world = write_small(tmp_path)
    sc = load_scenario(world)
    lim = sc.limits
    doc = {**base_config(), "world": {"fence": True},  # no obstacles of its own: only the fence
           "vehicle": {"speed_m_s": lim.speed_m_s, "max_turn_rate_rad_s": lim.max_turn_rate_rad_s,
                       "delay_s": lim.delay_s},
           "target": list(sc.target)}  # fmt: skip
    flight = await asyncio.wait_for(fly(world, doc), 60.0)
    fence = flight.svc.fence
    assert fence is not None and fence.download.downloads >= 1
    assert fence.obstacles is not None and len(fence.obstacles) == len(sc.obstacles)
    assert flight.emu.counters["MISSION_REQUEST_LIST"] >= 1 and flight.emu.counters["MISSION_REQUEST_INT"] >= 5
    assert flight.reached
    rows = flight.emu.trajectory
    assert any(m.avoiding for _, m in flight.modes), "the fence should have needed a maneuver"
    assert_no_collision(sc, SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows]))


@pytest.mark.asyncio
async def test_a_changed_fence_is_swapped_into_the_running_supervisor() -> None:
    from avoidd.daemon.control import Controller
    from avoidd.daemon.service import Service

    doc = {"connection": "udpin:127.0.0.1:0", "vehicle": {"speed_m_s": 10, "max_turn_rate_rad_s": 0.5},
           "target": [500, 0], "world": {"fence": True, "fence_refresh_s": 30},
           "origin": {"lat_deg": ORIGIN.lat_deg, "lon_deg": ORIGIN.lon_deg}}  # fmt: skip
    svc = Service(parse_config(doc))
    fw = svc.fence
    assert fw is not None and svc.conn.origin is not None
    svc.controller = c = Controller(svc.cfg, svc.world, svc.cfg.limits())
    c.memory = c.memory._replace(hood_center=(1.0, 2.0))  # a cached neighbourhood of the old world

    swapper = asyncio.create_task(svc.fence_swap.run())  # the service's "fence swap" task: built off the loop

    async def download(t: float, items: list[MissionItem]) -> None:
        fw.download.poll(t)
        fw.on_event(MissionCount(len(items), MISSION_TYPE_FENCE), t)
        for it in items:
            fw.on_event(it, t)
        await svc.fence_swap.settled()

    await download(0.0, [item(0, CIRCLE_EXCLUSION, 20.0, 200.0, 0.0)])
    assert len(c.supervisor.world.obstacles) == 1 and c.memory.hood_center is None
    assert c.world is c.supervisor.world is svc.world
    c.memory = c.memory._replace(hood_center=(1.0, 2.0))
    await download(30.0, [item(0, CIRCLE_EXCLUSION, 20.0, 200.0, 0.0)])  # the same fence: nothing swapped
    assert c.memory.hood_center == (1.0, 2.0)
    await download(60.0, [item(0, CIRCLE_EXCLUSION, 20.0, 200.0, 0.0), item(1, CIRCLE_EXCLUSION, 20.0, 400.0, 0.0)])
    assert len(c.supervisor.world.obstacles) == 2 and c.memory.hood_center is None
    await download(90.0, [item(0, 16, 0.0, 0.0, 0.0)])  # a fence we cannot read: the one before stays
    assert len(c.supervisor.world.obstacles) == 2
    swapper.cancel()


@pytest.mark.asyncio
async def test_a_fence_that_voids_the_guarantee_is_flown_but_not_engaged_on(caplog: pytest.LogCaptureFixture) -> None:
    """The fence is checked like every other world (theorem 3's separation, the target free): two zones closer
    than 2 (r_c + eps), or the target in a zone, and the daemon refuses to engage, says why, and engages again
    once a refreshed fence keeps the guarantee. The zones are flown whatever (they are what not to enter)."""
    from avoidd.daemon.control import Controller
    from avoidd.daemon.service import Service

    doc = {"connection": "udpin:127.0.0.1:0", "vehicle": {"speed_m_s": 10, "max_turn_rate_rad_s": 0.5},
           "target": [500, 0], "world": {"fence": True, "fence_refresh_s": 30},
           "origin": {"lat_deg": ORIGIN.lat_deg, "lon_deg": ORIGIN.lon_deg}}  # fmt: skip
    svc = Service(parse_config(doc))
    fw = svc.fence
    assert fw is not None
    svc.controller = c = Controller(svc.cfg, svc.world, svc.cfg.limits())  # r_c 20 m, eps 3.5 m: 47 m apart

    swapper = asyncio.create_task(svc.fence_swap.run())  # the service's "fence swap" task: built off the loop

    async def download(t: float, items: list[MissionItem]) -> None:
        fw.download.poll(t)
        fw.on_event(MissionCount(len(items), MISSION_TYPE_FENCE), t)
        for it in items:
            fw.on_event(it, t)
        await svc.fence_swap.settled()

    with caplog.at_level("INFO", logger="avoidd.service"):
        await download(0.0, [item(0, CIRCLE_EXCLUSION, 20.0, 200.0, 0.0), item(1, CIRCLE_EXCLUSION, 20.0, 250.0, 0.0)])
    why = c.refusals.external.get("fence")
    assert why is not None and "the fence voids the guarantee" in why and "fence zone" in why
    assert len(c.supervisor.world.obstacles) == 2  # flown all the same
    assert any(r.levelname == "ERROR" and "not engaging" in r.getMessage() for r in caplog.records)
    await download(30.0, [item(0, CIRCLE_EXCLUSION, 20.0, 200.0, 0.0), item(1, CIRCLE_EXCLUSION, 20.0, 400.0, 0.0)])
    assert "fence" not in c.refusals.external  # far enough apart: it may engage again
    await download(60.0, [item(0, CIRCLE_EXCLUSION, 30.0, 500.0, 0.0)])  # the target inside a zone
    why = c.refusals.external.get("fence")
    assert why is not None and "target" in why
    swapper.cancel()


@pytest.mark.asyncio
async def test_a_large_world_is_built_and_judged_off_the_loop_and_the_newest_fence_wins() -> None:
    """Beside a large world a changed fence is a new spatial index and theorem 3's check of it (about a second at
    200,000 zones): built in a worker thread, so the loop (the tick) keeps running meanwhile; the newest fence asked
    for is the one installed, the one it replaced before its build began is never built."""
    from avoidd.daemon.fence_judge import fence_problem
    from avoidd.daemon.fence_swap import FenceSwap
    from avoidd.geometry.obstacles import Circle
    from avoidd.vehicle import VehicleLimits

    # r_c 20 m, eps 3 m: theorem 3 asks 46 m between zones
    lim = VehicleLimits(speed_m_s=10.0, max_turn_rate_rad_s=0.5, delay_s=0.1, step_s=0.05, tolerance_m=3.0)
    base = tuple(Circle((100.0 * (i % 200), 100.0 * (i // 200)), 10.0) for i in range(40_000))
    installed: list[tuple[int, str | None]] = []
    swap = FenceSwap(
        lambda: 200.0,
        lambda: lim,
        lambda w, limits: fence_problem(w, len(base), lambda: [], limits, None),
        lambda w, limits, why: installed.append((len(w.obstacles), why)),
    )
    task = asyncio.create_task(swap.run())
    beats = 0

    async def tick() -> None:
        nonlocal beats
        while True:
            await asyncio.sleep(0.001)
            beats += 1

    ticker = asyncio.create_task(tick())
    await asyncio.sleep(0.01)
    swap.request(base + (Circle((50.0, -500.0), 10.0),))
    swap.request(base + (Circle((50.0, -500.0), 10.0), Circle((50.0, -520.0), 10.0)))  # 20 m apart: voids it
    before = beats
    await swap.settled()
    during = beats - before
    ticker.cancel()
    task.cancel()
    assert installed == [(len(base) + 2, installed[0][1])] and installed[0][1] is not None
    assert "fence zone" in installed[0][1]
    assert during >= 5, f"the loop ran {during} times while the world was built"
