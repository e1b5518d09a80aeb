"""A flood of bad protocol lines against a live supervisor, and what it does to the HTTP side.

Run `python -m bench.flood [--megabytes 30] [--seconds 10]`; prints JSON. A real `loadmaster
serve` (vmac2011, a fresh database) runs in a child process. One client says HELLO and then
writes malformed lines as fast as the socket takes them, reconnecting whenever the supervisor
cuts it off, until `--megabytes` are sent and `--seconds` have passed; meanwhile GET /status is
timed every 20 ms, and for a few seconds before the flood as the baseline. The supervisor
answers bad lines within a budget (a few ERRORs, then at most 2 a second; the 100th bad line
closes the connection), so the flood costs it little and /status stays fast.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

MAP = Path(__file__).resolve().parents[1] / "maps" / "vmac2011.mif"
BAD_LINE = b"POSE 1 2 this is not a pose\n"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


async def _time_status(client: httpx.AsyncClient, until: float, out: list[float]) -> None:
    while time.monotonic() < until:
        start = time.monotonic()
        response = await client.get("/status", timeout=30.0)
        response.raise_for_status()
        out.append(time.monotonic() - start)
        await asyncio.sleep(0.02)


async def _flood(port: int, budget: int, until: float) -> dict[str, int]:
    """Flood until at least `budget` bytes are sent and `until` has come."""
    sent = received = connections = 0
    chunk = BAD_LINE * 2000
    while sent < budget or time.monotonic() < until:
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        connections += 1
        writer.write(f"HELLO flood-{connections} 1\n".encode())
        try:
            while not reader.at_eof() and (sent < budget or time.monotonic() < until):
                writer.write(chunk)
                await writer.drain()
                sent += len(chunk)
                with contextlib.suppress(TimeoutError):
                    async with asyncio.timeout(0.001):
                        received += len(await reader.read(65536))
        except ConnectionError:
            pass
        finally:
            writer.close()
            with contextlib.suppress(ConnectionError):
                await writer.wait_closed()
    return {"bytes_sent": sent, "bytes_received": received, "connections": connections}


def _summary(latencies: list[float]) -> dict[str, float | int]:
    ordered = sorted(latencies)
    p99 = ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))] if ordered else float("nan")
    return {
        "requests": len(ordered),
        "p50_ms": round(1000 * statistics.median(ordered), 2) if ordered else float("nan"),
        "p99_ms": round(1000 * p99, 2),
        "max_ms": round(1000 * max(ordered), 2) if ordered else float("nan"),
    }


async def _run(megabytes: float, seconds: float) -> dict[str, object]:
    http_port, tcp_port = _free_port(), _free_port()
    with tempfile.TemporaryDirectory() as tmp:
        child = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "loadmaster",
                "serve",
                "--map",
                str(MAP),
                "--db",
                str(Path(tmp) / "flood.db"),
                "--http-port",
                str(http_port),
                "--tcp-port",
                str(tcp_port),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            return await _measure(http_port, tcp_port, megabytes, seconds)
        finally:
            child.terminate()
            child.wait(timeout=10)


async def _measure(
    http_port: int, tcp_port: int, megabytes: float, seconds: float
) -> dict[str, object]:
    async with httpx.AsyncClient(base_url=f"http://127.0.0.1:{http_port}") as client:
        for _ in range(200):
            with contextlib.suppress(httpx.TransportError):
                if (await client.get("/status")).status_code == 200:
                    break
            await asyncio.sleep(0.1)
        baseline: list[float] = []
        await _time_status(client, time.monotonic() + 3.0, baseline)
        during: list[float] = []
        started = time.monotonic()
        until = started + seconds
        budget = int(megabytes * 1e6)
        flood_task = asyncio.create_task(_flood(tcp_port, budget, until))
        timer = asyncio.create_task(_time_status(client, until + 600.0, during))
        flood = await flood_task
        timer.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await timer
        return {
            "benchmark": "flood",
            "map": "vmac2011",
            "flood": {**flood, "seconds": round(time.monotonic() - started, 2)},
            "status_baseline": _summary(baseline),
            "status_during_flood": _summary(during),
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--megabytes", type=float, default=30.0)
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    print(json.dumps(asyncio.run(_run(args.megabytes, args.seconds)), indent=2))


if __name__ == "__main__":
    main()
