"""The vehicles' TCP side: one asyncio task per connection around a `SupervisorSide` session.

Bytes go into the sans-I/O session, its events go to the `Service`; what the session queues
is written back with a bounded drain. The session's timers (resends, PINGs) run after every
read and at the session's own deadline, so a vehicle that talks at 10 Hz is PINGed like a quiet
one; a connection that sends no HELLO within `handshake_s`, or stays silent for `idle_s`,
is closed and its vehicle id is free again. Shutdown says BYE to every vehicle and waits for
the tasks (3.11 has no `close_clients`, so the connections are tracked here).
"""

from __future__ import annotations

import asyncio
import contextlib
import time

from protocol import (
    Bye,
    Contact,
    Done,
    Error,
    Fail,
    Hello,
    Pose,
    ProtocolViolation,
    SupervisorEvent,
    SupervisorSide,
)
from protocol.codec import encode
from protocol.messages import TIMEOUT, Command
from server.runtime import Service

READ_CHUNK = 65536


class Connection:
    """One vehicle connection; it is the `Link` the service sends commands through."""

    def __init__(
        self, fleet: FleetServer, reader: asyncio.StreamReader, writer: asyncio.StreamWriter
    ) -> None:
        self.fleet = fleet
        self.reader, self.writer = reader, writer
        s = fleet.service.settings
        self.session = SupervisorSide(
            s.vehicle_token,
            s.live.speed,
            admit=fleet.links.admit,
            ping_after=s.live.ping_after_s,
            lost_after=s.live.lost_after_s,
            now=time.monotonic(),
        )
        self.vehicle: str | None = None
        self._closing = False

    def send(self, command: Command) -> int:
        seq = self.session.send(command, time.monotonic())
        assert seq is not None
        self._flush()
        return seq

    def close(self, reason: str) -> None:
        if self.session.welcome is not None and not self.session.should_close:
            self.session.send(Bye(reason))
        self._flush()
        self._closing = True
        self.reader.feed_eof()

    def _flush(self) -> None:
        data = self.session.data_to_send()
        if data and not self.writer.is_closing():
            self.writer.write(data)

    async def run(self) -> None:
        links = self.fleet.links
        opened = time.monotonic()
        last_data = opened
        try:
            while not self.session.should_close and not self._closing:
                try:
                    async with asyncio.timeout(self._read_timeout(time.monotonic())):
                        data = await self.reader.read(READ_CHUNK)
                except TimeoutError:
                    data = None
                now = time.monotonic()
                if data is not None:
                    last_data = now
                    self._handle(self.session.receive(data, now))
                elif self._expired(now, opened, last_data):
                    break
                self._handle(self.session.poll(now))
                self._flush()
                async with asyncio.timeout(self.fleet.drain_s):
                    await self.writer.drain()
        except (TimeoutError, ConnectionError):
            pass
        finally:
            if self.vehicle is not None:
                links.disconnected(self.vehicle, self)
            self._flush()
            self.writer.close()
            with contextlib.suppress(ConnectionError, TimeoutError):
                async with asyncio.timeout(self.fleet.drain_s):
                    await self.writer.wait_closed()

    def _read_timeout(self, now: float) -> float:
        """Wake for the session's next timer, and at least every `poll_s` for the checks."""
        deadline = self.session.next_deadline()
        if deadline is None:
            return self.fleet.poll_s
        return max(0.0, min(self.fleet.poll_s, deadline - now))

    def _expired(self, now: float, opened: float, last_data: float) -> bool:
        if self.vehicle is None and now - opened >= self.fleet.handshake_s:
            self.writer.write(
                encode(Error(TIMEOUT, f"no HELLO within {self.fleet.handshake_s:g} s"))
            )
            return True
        return now - last_data >= self.fleet.idle_s

    def _handle(self, events: list[SupervisorEvent]) -> None:
        for event in events:
            try:
                self._dispatch(event)
            except ValueError as error:  # the core refused an event: report it, keep the link
                self.fleet.links.protocol_error(self.vehicle, "unexpected", str(error))

    def _dispatch(self, event: SupervisorEvent) -> None:
        links = self.fleet.links
        match event:
            case Hello():
                self.vehicle = event.vehicle_id
                links.connected(event.vehicle_id, self)
            case ProtocolViolation():
                links.protocol_error(self.vehicle, event.error.code, event.error.detail)
            case _ if self.vehicle is None:
                pass
            case Pose():
                links.pose(self.vehicle, event)
            case Done():
                links.done(self.vehicle, event.seq)
            case Fail():
                links.failed(self.vehicle, event.seq, event.reason)
            case Contact():
                links.contact(self.vehicle, event.count)
            case Bye():
                self._closing = True
            case _:
                links.heard(self.vehicle)


class FleetServer:
    def __init__(
        self,
        service: Service,
        *,
        poll_s: float = 0.5,
        handshake_s: float = 10.0,
        idle_s: float = 10.0,
        drain_s: float = 5.0,
    ) -> None:
        self.service = service
        self.links = service.goto
        self.poll_s, self.handshake_s, self.idle_s, self.drain_s = (
            poll_s,
            handshake_s,
            idle_s,
            drain_s,
        )
        self._server: asyncio.Server | None = None
        self._connections: dict[asyncio.Task[None], Connection] = {}
        self.address: tuple[str, int] = ("", 0)

    async def start(self, host: str, port: int) -> tuple[str, int]:
        self._server = await asyncio.start_server(self._accept, host, port)
        sockname = self._server.sockets[0].getsockname()
        self.address = (str(sockname[0]), int(sockname[1]))
        return self.address

    async def _accept(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        connection = Connection(self, reader, writer)
        task = asyncio.current_task()
        assert task is not None
        self._connections[task] = connection
        try:
            await connection.run()
        finally:
            self._connections.pop(task, None)

    async def stop(self) -> None:
        if self._server is not None:
            self._server.close()
        for connection in list(self._connections.values()):
            connection.close("supervisor shutting down")
        tasks = list(self._connections)
        if tasks:
            await asyncio.wait(tasks, timeout=self.drain_s)
        if self._server is not None:
            await self._server.wait_closed()
