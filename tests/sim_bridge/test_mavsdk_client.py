"""MAVSDK 4 (the native binding, no mavsdk_server process) as a client of the emulator, PX4 flavour."""

from __future__ import annotations

import asyncio
import math
import socket

import pytest

from sim_bridge import Emulator, Mode
from tests.sim_bridge.worlds import fenced

mavsdk = pytest.importorskip("mavsdk.asyncio")
from mavsdk.asyncio.plugins.action import ActionAsync  # noqa: E402
from mavsdk.asyncio.plugins.offboard import OffboardAsync, VelocityBodyYawspeed  # noqa: E402
from mavsdk.asyncio.plugins.telemetry import TelemetryAsync  # noqa: E402


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def heading_deg(telemetry: TelemetryAsync) -> float:
    return (await telemetry.heading()).heading_deg


@pytest.mark.asyncio
async def test_mavsdk_offboard_velocity_body_yawspeed_turns_the_vehicle():
    port = free_udp_port()
    emu = Emulator(fenced(), autopilot="px4", vehicle_type="copter", mode=Mode.HOLD, armed=False)
    config = mavsdk.Configuration.create_with_component_type(mavsdk.ComponentType.GROUND_STATION)
    async with asyncio.timeout(40.0), mavsdk.Mavsdk(config) as sdk:
        await sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
        async with emu.running(f"udpout:127.0.0.1:{port}"):
            drone = await sdk.first_autopilot(timeout_s=10.0)
            assert drone is not None, "MAVSDK did not discover the emulator"
            assert await drone.is_connected()
            action, offboard, telemetry = ActionAsync(drone), OffboardAsync(drone), TelemetryAsync(drone)
            await action.arm()
            assert emu.armed
            await offboard.set_velocity_body(VelocityBodyYawspeed(10.0, 0.0, 0.0, 0.0))
            await offboard.start()
            assert emu.mode is Mode.GUIDED  # PX4 OFFBOARD
            await asyncio.sleep(0.3)
            before = await heading_deg(telemetry)
            assert before == pytest.approx(90.0, abs=3.0)  # heading east
            await offboard.set_velocity_body(VelocityBodyYawspeed(10.0, 0.0, 0.0, 20.0))  # 20 deg/s clockwise
            await asyncio.sleep(1.5)
            after = await heading_deg(telemetry)
            assert 15.0 < (after - before) % 360.0 < 45.0  # turned right, about 30 deg
            assert emu.last_command_rad_s == pytest.approx(-math.radians(20.0), rel=1e-5)
            await offboard.stop()
            assert emu.mode is not Mode.GUIDED
