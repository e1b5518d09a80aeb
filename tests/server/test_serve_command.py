"""`loadmaster serve` as a process: ephemeral ports announced, events streamed, clean SIGTERM."""

from __future__ import annotations

import asyncio
import json
import signal
import sys
from pathlib import Path

import httpx
import pytest

from warehouse.errors import MapError
from warehouse.mapfile import load_map

REPO = Path(__file__).resolve().parents[2]
MAP = REPO / "maps" / "narrow.mif"


@pytest.fixture
def buildable_map() -> Path:
    """maps/narrow.mif, skipped while it is absent or does not build (the map is not ours)."""
    try:
        load_map(MAP)
    except (OSError, MapError) as error:
        pytest.skip(f"no usable map: {error}")
    return MAP


async def test_serve_announces_ports_streams_poses_and_says_bye_on_sigterm(
    tmp_path: Path, buildable_map: Path
) -> None:
    db = tmp_path / "serve.db"
    process = await asyncio.create_subprocess_exec(
        sys.executable,
        "-m",
        "loadmaster",
        "serve",
        "--map",
        str(buildable_map),
        "--http-port",
        "0",
        "--tcp-port",
        "0",
        "--db",
        str(db),
        "--speed",
        "10",
        cwd=REPO,
        stdout=asyncio.subprocess.PIPE,
        stderr=asyncio.subprocess.PIPE,
    )
    try:
        assert process.stdout is not None
        line = (await asyncio.wait_for(process.stdout.readline(), 30)).decode()
        assert line.startswith("loadmaster serve: http://127.0.0.1:"), line
        url, tcp = line.split()[2], line.split()[4]
        async with httpx.AsyncClient(base_url=url) as client:
            assert (await client.get("/status")).json()["map"] == "narrow"
            async with client.stream("GET", "/events") as events:
                reader, writer = await asyncio.open_connection(*tcp.split(":"))
                writer.write(b"HELLO agv-1 1\n")
                await writer.drain()
                welcome = (await reader.readline()).decode().split()
                assert welcome[:4] == ["WELCOME", "agv-1", "1", "scale=10"]
                place = dict(word.split("=", 1) for word in welcome if "=" in word)
                writer.write(f"POSE 0 {place['x']} {place['y']} {place['theta']}\n".encode())
                await writer.drain()
                lines = events.aiter_lines()
                seen: list[str] = []
                while "pose" not in seen:
                    data = await asyncio.wait_for(anext(lines), 5)
                    if data.startswith("data:"):
                        seen.append(json.loads(data[5:])["type"])
        process.send_signal(signal.SIGTERM)
        while not (said := await asyncio.wait_for(reader.readline(), 10)).startswith(b"BYE"):
            assert said, "the connection closed without BYE"
        writer.close()
        await writer.wait_closed()
        assert await asyncio.wait_for(process.wait(), 10) in (0, -signal.SIGTERM, 143)
        assert db.exists()
    finally:
        if process.returncode is None:
            process.kill()
            await process.wait()
