"""A TCP proxy between one vehicle and the supervisor that fails the way networks do.

It runs its own asyncio loop in a thread, so a benchmark that drives processes with blocking
calls can command it at any moment:

- `go_dark()`: nothing is forwarded in either direction and nothing is closed: no FIN, no
  RST, as when a vehicle drives out of Wi-Fi range. Bytes (and closes) that arrive meanwhile
  wait, as TCP would retransmit them, and new connections wait for the light too.
- `go_light(drop=False)`: forwarding resumes, late bytes first; with `drop=True` every
  connection open now is reset instead (RST, waiting bytes discarded), as after a timeout.
- `garble(duplicate_p, reorder_p)`: each line after a connection's first (HELLO, WELCOME)
  is sent twice with probability `duplicate_p`, or held back and sent after the next line
  with probability `reorder_p`, in both directions; `garble(0, 0)` ends it.

All randomness comes from the `random.Random` given, so a seeded run garbles the same way.
"""

from __future__ import annotations

import asyncio
import contextlib
import random
import socket
import struct
import threading
from dataclasses import dataclass, field

HOST = "127.0.0.1"
_CHUNK = 65536


@dataclass
class _Direction:
    """Line splitting and garbling for one direction of one connection."""

    rng: random.Random
    partial: bytes = b""
    lines_seen: int = 0
    held: bytes | None = None

    def lines(self, data: bytes, duplicate_p: float, reorder_p: float) -> bytes:
        *complete, self.partial = (self.partial + data).split(b"\n")
        out: list[bytes] = []
        for body in complete:
            line = body + b"\n"
            self.lines_seen += 1
            if self.held is not None:
                out += [line, self.held]
                self.held = None
            elif self.lines_seen > 1 and self.rng.random() < reorder_p:
                self.held = line
            elif self.lines_seen > 1 and self.rng.random() < duplicate_p:
                out += [line, line]
            else:
                out.append(line)
        return b"".join(out)


@dataclass(eq=False)
class _Connection:
    writers: list[asyncio.StreamWriter] = field(default_factory=list)

    def reset(self) -> None:
        """Close both sides with RST (SO_LINGER 0), dropping whatever is not yet sent."""
        for writer in self.writers:
            sock = writer.get_extra_info("socket")
            if sock is not None:
                with contextlib.suppress(OSError):
                    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
            writer.transport.abort()


class FaultProxy:
    """Listens on 127.0.0.1 (a free port, `port`) and forwards each connection to `target`."""

    def __init__(self, target: tuple[str, int], rng: random.Random) -> None:
        self._target = target
        self._rng = rng
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_forever, daemon=True)
        self._light = asyncio.Event()
        self._light.set()
        self._connections: set[_Connection] = set()
        self._tasks: set[asyncio.Task[None]] = set()
        self._duplicate_p = 0.0
        self._reorder_p = 0.0
        self._server: asyncio.Server | None = None
        self.port = 0

    def start(self) -> int:
        """Start listening; returns the port."""
        self._thread.start()
        listening = asyncio.run_coroutine_threadsafe(self._listen(), self._loop)
        self._server = listening.result(10)
        self.port = int(self._server.sockets[0].getsockname()[1])
        return self.port

    def stop(self) -> None:
        asyncio.run_coroutine_threadsafe(self._shutdown(), self._loop).result(10)
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(5)
        self._loop.close()

    def go_dark(self) -> None:
        self._loop.call_soon_threadsafe(self._light.clear)

    def go_light(self, drop: bool = False) -> None:
        def light() -> None:
            if drop:
                for connection in list(self._connections):
                    connection.reset()
            self._light.set()

        self._loop.call_soon_threadsafe(light)

    def garble(self, duplicate_p: float, reorder_p: float) -> None:
        def set_rates() -> None:
            self._duplicate_p, self._reorder_p = duplicate_p, reorder_p

        self._loop.call_soon_threadsafe(set_rates)

    async def _listen(self) -> asyncio.Server:
        return await asyncio.start_server(self._accept, HOST, 0)

    async def _shutdown(self) -> None:
        if self._server is not None:
            self._server.close()
        for connection in list(self._connections):
            connection.reset()
        for task in list(self._tasks):
            task.cancel()
        await asyncio.gather(*self._tasks, return_exceptions=True)

    async def _accept(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        task = asyncio.current_task()
        assert task is not None
        self._tasks.add(task)
        connection = _Connection([writer])
        self._connections.add(connection)
        try:
            await self._light.wait()  # a SYN sent into the dark is answered only in the light
            try:
                up_reader, up_writer = await asyncio.open_connection(*self._target)
            except OSError:
                return
            connection.writers.append(up_writer)
            await asyncio.gather(
                self._pump(reader, up_writer, _Direction(random.Random(self._rng.random()))),
                self._pump(up_reader, writer, _Direction(random.Random(self._rng.random()))),
                return_exceptions=True,
            )
        except (OSError, asyncio.CancelledError):
            pass
        finally:
            self._connections.discard(connection)
            for each in connection.writers:
                each.transport.abort()
            self._tasks.discard(task)

    async def _pump(
        self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter, direction: _Direction
    ) -> None:
        """Forward until EOF, then pass the close on; everything waits while it is dark."""
        while data := await reader.read(_CHUNK):
            out = direction.lines(data, self._duplicate_p, self._reorder_p)
            await self._light.wait()
            if out:
                writer.write(out)
                await writer.drain()
        await self._light.wait()
        if direction.held is not None:
            writer.write(direction.held)
        writer.close()


__all__ = ["FaultProxy"]
