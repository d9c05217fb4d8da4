"""The other connection strings over loopback: udpin answers whoever spoke, tcpin serves TCP clients."""

from __future__ import annotations

import asyncio

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sim_bridge import Emulator, ScaledClock
from tests.sim_bridge.mavclient import MavClient
from tests.sim_bridge.worlds import fenced


@pytest.mark.asyncio
async def test_udpin_answers_the_gcs_that_spoke():
    emu = Emulator(fenced(), clock=ScaledClock(4.0))
    client = await MavClient.open()
    try:
        async with asyncio.timeout(10.0), emu.running("udpin:127.0.0.1:0"):
            host, port = await emu.wait_ready()
            client.peer = (host, port)
            client.send(client.mav.heartbeat_encode(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0))
            hb = await client.wait_for("HEARTBEAT")
            assert hb.custom_mode == 6 << 16
    finally:
        client.close()


@pytest.mark.asyncio
async def test_tcpin_serves_a_tcp_client():
    emu = Emulator(fenced(), autopilot="ardupilot", clock=ScaledClock(4.0))
    async with asyncio.timeout(10.0), emu.running("tcpin:127.0.0.1:0"):
        host, port = await emu.wait_ready()
        reader, writer = await asyncio.open_connection(host, port)
        parser = mavlink.MAVLink(None)
        kinds: set[str] = set()
        while not {"HEARTBEAT", "GLOBAL_POSITION_INT"} <= kinds:
            kinds |= {m.get_type() for m in parser.parse_buffer(await reader.read(4096)) or []}
        writer.close()
