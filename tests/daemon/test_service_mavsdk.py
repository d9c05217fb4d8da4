"""`setpoint.backend: mavsdk`: the daemon flies a thesis example against the PX4-flavoured emulator over loopback,
its telemetry and mode requests on its own pymavlink link, its offboard setpoints through MAVSDK on a second one."""

from __future__ import annotations

import asyncio
import math
import socket
from types import SimpleNamespace

import pytest

from avoidd.daemon.config import parse_config
from avoidd.daemon.service import Service
from avoidd.daemon.transport import open_transport
from avoidd.errors import InputError
from avoidd.files.scenario import load_scenario
from sim_bridge import DEFAULT_ORIGIN, Emulator, ScaledClock
from tests.common import ROOT
from tests.swept import assert_no_collision

pytest.importorskip("mavsdk.asyncio")

EXAMPLE = ROOT / "examples" / "fig7_02_convex_polygon.yaml"
SPEEDUP = 4.0
SET_POSITION_TARGET_LOCAL_NED = 84


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def mavsdk_config(mavsdk_port: int, **setpoint: object):  # type: ignore[no-untyped-def]
    o = DEFAULT_ORIGIN
    return parse_config(
        {
            "connection": "udpin:127.0.0.1:0",
            "autopilot": {"flavour": "px4", "type": "copter", "sysid": 1, "compid": 1},
            "world": {"scenario": str(EXAMPLE)},
            "vehicle": "from_scenario",
            "origin": {"lat_deg": o.lat_deg, "lon_deg": o.lon_deg, "alt_m": o.alt_m},
            "failsafe": {"telemetry_timeout_s": 0.5},
            "arming": {"rule": "auto"},  # armed from the start (tests/daemon/test_arming.py tests the rule)
            "setpoint": {"backend": "mavsdk", "mavsdk_address": f"udpin://127.0.0.1:{mavsdk_port}", **setpoint},
        },
        "test",
    )


@pytest.mark.parametrize("backend", ["mavsdk", "pymavlink"])
@pytest.mark.asyncio
async def test_daemon_flies_px4_offboard_from_hold(backend: str) -> None:
    """From HOLD, as a real PX4 waits: the daemon streams setpoints while it asks for OFFBOARD, then flies."""
    sc = load_scenario(EXAMPLE)
    mavsdk_port = free_udp_port()
    cfg = mavsdk_config(mavsdk_port, backend=backend)
    clock = ScaledClock(SPEEDUP)
    transport = await open_transport(cfg.endpoint)
    own_setpoints: list[int] = []

    def tap(frame: bytes, outgoing: bool) -> None:
        if outgoing and frame[7 if frame[0] == 0xFD else 5] == SET_POSITION_TARGET_LOCAL_NED:
            own_setpoints.append(len(frame))

    svc = Service(cfg, clock=clock, transport=transport, tap=tap)
    emu = Emulator(sc, autopilot="px4", vehicle_type="copter", clock=clock, mode="hold")
    tx, ty = sc.target
    async with asyncio.timeout(60.0):
        async with (
            emu.running(f"udpout:127.0.0.1:{transport.local_address[1]}", f"udpout:127.0.0.1:{mavsdk_port}"),
            asyncio.TaskGroup() as tg,
        ):
            daemon = tg.create_task(svc.run())
            try:
                while emu.now_s() <= sc.max_time_s:
                    p = emu.pose
                    if math.hypot(tx - p.x_m, ty - p.y_m) <= sc.arrival_radius_m:
                        break
                    assert not daemon.done(), "the daemon stopped"
                    await clock.sleep(sc.limits.step_s)
            finally:
                daemon.cancel()
    rows = emu.trajectory
    p = emu.pose
    assert math.hypot(tx - p.x_m, ty - p.y_m) <= sc.arrival_radius_m, "target not reached"
    assert_no_collision(sc, SimpleNamespace(x=[r.x_m for r in rows], y=[r.y_m for r in rows]))
    if backend == "mavsdk":
        assert svc.backend is not None and svc.backend.sent > 50
        # each command issued when MAVSDK sent it (docs/timing.md), as the daemon's own setpoints are
        assert svc.controller is not None and svc.controller.send_lead.seen > 0
        assert len(own_setpoints) <= 1  # at most the zero setpoint on the way out
    else:
        assert svc.backend is None and len(own_setpoints) > 50
    assert any(abs(r.command_rad_s) > 0.1 for r in rows if math.isfinite(r.command_rad_s))  # it turned


def test_mavsdk_backend_is_rejected_for_a_plane() -> None:
    with pytest.raises(InputError, match="setpoint.backend"):
        parse_config(
            {
                "connection": "udpin:127.0.0.1:14550",
                "autopilot": {"flavour": "px4", "type": "plane"},
                "vehicle": {"speed_m_s": 20.0, "max_turn_rate_rad_s": 0.3},
                "target": [0, 0],
                "setpoint": {"backend": "mavsdk", "profile": "bank_angle"},
            }
        )
