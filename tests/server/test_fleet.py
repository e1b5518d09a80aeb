"""The vehicles' TCP side on loopback: handshake, bad lines, tokens, silence, registration."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator, Callable
from pathlib import Path

import pytest

from server.fleet import FleetServer
from server.runtime import Service


@pytest.fixture
async def fleet(db_path: Path, make_service: Callable[..., Service]) -> AsyncIterator[FleetServer]:
    service = make_service(db_path, vehicle_token="tok")
    server = FleetServer(service, poll_s=0.05, handshake_s=0.3)
    await service.start()
    await server.start("127.0.0.1", 0)
    yield server
    await server.stop()
    await service.stop()


async def _open(fleet: FleetServer) -> tuple[asyncio.StreamReader, asyncio.StreamWriter]:
    return await asyncio.open_connection("127.0.0.1", fleet.address[1])


async def _say(writer: asyncio.StreamWriter, data: bytes) -> None:
    writer.write(data)
    await writer.drain()


async def _line(reader: asyncio.StreamReader) -> str:
    return (await asyncio.wait_for(reader.readline(), 2)).decode().strip()


async def _close(writer: asyncio.StreamWriter) -> None:
    writer.close()
    await writer.wait_closed()


async def test_vehicle_without_dock_gets_the_first_free_dock_and_is_registered(
    fleet: FleetServer,
) -> None:
    reader, writer = await _open(fleet)
    await _say(writer, b"HELLO agv-7 1 token=tok\n")
    assert (await _line(reader)).startswith("WELCOME agv-7 1 scale=200 dock=Dock-1 x=")
    await _say(writer, b"POSE 0 0 0 0\n")
    await asyncio.sleep(0.05)
    assert fleet.service.core.vehicles["agv-7"].dock == "Dock-1"
    await _close(writer)


async def test_bad_line_gets_an_error_and_the_connection_stays_up(fleet: FleetServer) -> None:
    reader, writer = await _open(fleet)
    await _say(writer, b"HELLO agv-1 1 token=tok dock=Dock-2\n")
    await _line(reader)
    await _say(writer, b"POSE 1 2\n")
    assert (await _line(reader)).startswith("ERROR bad-syntax line 2: POSE")
    await _say(writer, b"X" * 3000 + b"\n")
    assert (await _line(reader)).startswith("ERROR line-too-long")
    await _say(writer, b"FLY away\n")
    assert (await _line(reader)).startswith("ERROR unknown-verb")
    assert "loadmaster_protocol_errors_total 3.0" in fleet.service.telemetry.render().decode()
    await _close(writer)


async def test_wrong_token_is_refused_and_closed(fleet: FleetServer) -> None:
    reader, writer = await _open(fleet)
    await _say(writer, b"HELLO agv-1 1 token=nope\n")
    assert (await _line(reader)).startswith("ERROR bad-token")
    assert await asyncio.wait_for(reader.read(), 2) == b""
    await _close(writer)


async def test_taken_dock_is_refused(fleet: FleetServer) -> None:
    reader, writer = await _open(fleet)
    await _say(writer, b"HELLO agv-1 1 token=tok dock=Dock-1\n")
    await _line(reader)
    other_reader, other_writer = await _open(fleet)
    await _say(other_writer, b"HELLO agv-2 1 token=tok dock=Dock-1\n")
    assert (await _line(other_reader)).startswith("ERROR refused")
    await _close(other_writer)
    await _close(writer)


async def test_client_that_says_nothing_is_closed(fleet: FleetServer) -> None:
    reader, writer = await _open(fleet)
    assert (await _line(reader)).startswith("ERROR timeout")
    assert await asyncio.wait_for(reader.read(), 2) == b""
    await _close(writer)


async def test_shutdown_says_bye(fleet: FleetServer) -> None:
    reader, writer = await _open(fleet)
    await _say(writer, b"HELLO agv-1 1 token=tok\n")
    await _line(reader)
    await fleet.stop()
    assert (await _line(reader)).startswith("BYE")
    await _close(writer)


async def test_a_vehicle_posing_at_10_hz_is_pinged_over_tcp(
    tmp_path: Path, make_service: Callable[..., Service]
) -> None:
    service = make_service(tmp_path / "s.db", ping_after_s=0.3)
    server = FleetServer(service, poll_s=5.0)  # a read timeout alone would never fire
    await service.start()
    await server.start("127.0.0.1", 0)
    try:
        reader, writer = await _open(server)
        await _say(writer, b"HELLO agv-1 1 dock=Dock-1\n")
        await _line(reader)
        received: list[str] = []

        async def listen() -> None:
            while True:
                received.append(await _line(reader))

        listener = asyncio.create_task(listen())
        for tenth in range(12):
            await _say(writer, f"POSE {tenth / 10} 0 0 0\n".encode())
            await asyncio.sleep(0.1)
        listener.cancel()
        assert any(line.startswith("PING ") for line in received)
        await _close(writer)
    finally:
        await server.stop()
        await service.stop()
