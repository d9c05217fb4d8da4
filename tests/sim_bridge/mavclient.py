"""A minimal GCS for the emulator's tests: pymavlink's generated codec on an asyncio UDP socket (loopback only)."""

from __future__ import annotations

import asyncio
from collections.abc import Callable

from pymavlink.dialects.v20 import ardupilotmega as mavlink


class _Sink:
    def __init__(self) -> None:
        self.chunks: list[bytes] = []

    def write(self, data: bytes) -> None:
        self.chunks.append(bytes(data))


class MavClient(asyncio.DatagramProtocol):
    """Listens on 127.0.0.1:<free port>; sends to whoever spoke to it last (the emulator's udpout socket)."""

    def __init__(self) -> None:
        self._sink = _Sink()
        self.mav = mavlink.MAVLink(self._sink, srcSystem=255, srcComponent=190)
        self._parser = mavlink.MAVLink(None)
        self._parser.robust_parsing = True
        self.messages: list[mavlink.MAVLink_message] = []
        self._changed = asyncio.Event()
        self.transport: asyncio.DatagramTransport | None = None
        self.peer: tuple[str, int] | None = None

    @classmethod
    async def open(cls) -> MavClient:
        loop = asyncio.get_running_loop()
        _, client = await loop.create_datagram_endpoint(cls, local_addr=("127.0.0.1", 0))
        return client

    @property
    def port(self) -> int:
        assert self.transport is not None
        return self.transport.get_extra_info("sockname")[1]

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        self.transport = transport  # type: ignore[assignment]

    def datagram_received(self, data: bytes, addr: tuple[str, int]) -> None:
        self.peer = addr
        for m in self._parser.parse_buffer(data) or []:
            self.messages.append(m)
        self._changed.set()

    def send(self, msg: mavlink.MAVLink_message) -> None:
        assert self.transport is not None and self.peer is not None, "nothing heard from the emulator yet"
        self.mav.send(msg)
        for chunk in self._sink.chunks:
            self.transport.sendto(chunk, self.peer)
        self._sink.chunks.clear()

    def clear(self) -> None:
        self.messages.clear()

    async def wait_for(
        self, kind: str, where: Callable[[mavlink.MAVLink_message], bool] = lambda m: True, timeout_s: float = 5.0
    ) -> mavlink.MAVLink_message:
        """The first message of `kind` (since the last clear) for which `where` holds."""
        async with asyncio.timeout(timeout_s):
            seen = 0
            while True:
                for m in self.messages[seen:]:
                    if m.get_type() == kind and where(m):
                        return m
                seen = len(self.messages)
                self._changed.clear()
                await self._changed.wait()

    async def collect(self, kind: str, n: int, timeout_s: float = 5.0) -> list[mavlink.MAVLink_message]:
        """The next `n` messages of `kind`, in order."""
        start = len(self.messages)
        async with asyncio.timeout(timeout_s):
            while True:
                got = [m for m in self.messages[start:] if m.get_type() == kind]
                if len(got) >= n:
                    return got[:n]
                self._changed.clear()
                await self._changed.wait()

    def close(self) -> None:
        if self.transport is not None:
            self.transport.close()
