"""Load on the VDA 5050 side: N vehicles publishing `state` at 10 Hz through a local mosquitto.

Run `python -m bench.vda_load [--vehicles 200] [--seconds 10]`; prints JSON. The supervisor
(the service with its vda5050 adapter and the HTTP API, on `bench.supervisor_load`'s synthetic
grid with a dock for every vehicle) runs in a child process, so its CPU time and resident memory
are its own. This process plays the vehicles: each first says where it stands (at its dock, so
the supervisor admits it), then publishes a valid VDA 5050 2.0 state ten times a second. The
supervisor's time per message is its `loadmaster_vda_message_seconds` histogram (bucket bounds),
measured after a warm-up in which every vehicle joins (and beside it, with the joining).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import aiomqtt

from bench.supervisor_load import _histogram_quantile, _proc, docked_grid
from loadmaster.broker import mosquitto

WARM_UP_S = 3.0
"""Seconds of states before the measured ones: every vehicle joins the fleet meanwhile."""


def _difference(after: str, before: str, name: str) -> str:
    """The histogram's bucket lines of `after` less those of `before` (what came between)."""
    counts = {
        line.split()[0]: float(line.split()[-1])
        for line in before.splitlines()
        if line.startswith(f"{name}_bucket")
    }
    return "\n".join(
        f"{line.split()[0]} {float(line.split()[-1]) - counts.get(line.split()[0], 0.0)}"
        for line in after.splitlines()
        if line.startswith(f"{name}_bucket")
    )


def _share_over(text: str, name: str, bound_s: float) -> float:
    buckets = {}
    for line in text.splitlines():
        if line.startswith(f"{name}_bucket"):
            le = line.split('le="')[1].split('"')[0]
            buckets[float("inf") if le == "+Inf" else float(le)] = float(line.split()[-1])
    total = buckets.get(float("inf"), 0.0)
    return round(1 - buckets.get(bound_s, 0.0) / total, 5) if total else 0.0


def state(header: int, serial: str, x: float, y: float, theta: float, node: str) -> bytes:
    now = datetime.now(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")
    return json.dumps(
        {
            "headerId": header,
            "timestamp": now,
            "version": "2.0.0",
            "manufacturer": "bench",
            "serialNumber": serial,
            "orderId": "",
            "orderUpdateId": 0,
            "lastNodeId": node,
            "lastNodeSequenceId": 0,
            "nodeStates": [],
            "edgeStates": [],
            "driving": False,
            "operatingMode": "AUTOMATIC",
            "agvPosition": {
                "x": x,
                "y": y,
                "theta": theta,
                "mapId": "bench",
                "positionInitialized": True,
            },
            "actionStates": [],
            "batteryState": {"batteryCharge": 80.0, "charging": False},
            "errors": [],
            "safetyState": {"eStop": "NONE", "fieldViolation": False},
        }
    ).encode()


async def _serve(vehicles: int, db: Path, broker: int) -> None:
    import uvicorn

    from server.api import create_app
    from server.core.config import SupervisorConfig
    from server.core.settings import LiveSettings
    from server.runtime import Service, ServiceSettings
    from server.store import Store

    warehouse = docked_grid(vehicles)
    settings = ServiceSettings(
        LiveSettings(speed=20.0, lost_after_s=30.0),
        SupervisorConfig(planner="munkres"),
        adapters=("goto", "vda5050"),  # as `loadmaster serve --mqtt` runs them
        mqtt=("127.0.0.1", broker),
        map_id="bench",
    )
    app = create_app(lambda: Service(warehouse, None, Store(db), settings), "127.0.0.1", 0)
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=0, log_level="warning"))
    task = asyncio.create_task(server.serve())
    while not server.started:
        await asyncio.sleep(0.02)
    print(json.dumps({"http": server.servers[0].sockets[0].getsockname()[1]}), flush=True)
    await task


async def _publish(broker: int, vehicles: int, seconds: float) -> int:
    first_header = int(time.monotonic() * 10)  # later calls go on counting up
    warehouse = docked_grid(vehicles)
    docks = warehouse.docks[:vehicles]
    sent = 0
    async with aiomqtt.Client("127.0.0.1", broker) as client:
        until = time.monotonic() + seconds
        tick = 0
        while time.monotonic() < until:
            started = time.monotonic()
            for index, dock in enumerate(docks):
                x, y, theta = warehouse.station_pose(dock.id)
                serial = f"v{index + 1}"
                payload = state(first_header + tick, serial, x, y, theta, dock.id)
                await client.publish(f"uagv/v2/bench/{serial}/state", payload, qos=0)
                sent += 1
            tick += 1
            await asyncio.sleep(max(0.0, 0.1 - (time.monotonic() - started)))
    return sent


async def _drive(vehicles: int, seconds: float) -> dict[str, Any]:
    import httpx

    with tempfile.TemporaryDirectory() as tmp, mosquitto(Path(tmp)) as running:
        broker = running.port
        child = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "bench.vda_load",
                "--serve",
                "--vehicles",
                str(vehicles),
                "--db",
                str(Path(tmp) / "bench.db"),
                "--broker",
                str(broker),
            ],
            stdout=subprocess.PIPE,
            text=True,
        )
        try:
            assert child.stdout is not None
            port = json.loads(child.stdout.readline())["http"]
            async with httpx.AsyncClient(base_url=f"http://127.0.0.1:{port}", timeout=30) as http:
                joined = await _publish(broker, vehicles, WARM_UP_S)  # every vehicle registers
                before = (await http.get("/metrics")).text
                cpu0, _ = _proc(child.pid)
                started = time.monotonic()
                sent = await _publish(broker, vehicles, seconds)
                elapsed = time.monotonic() - started
                registered = len((await http.get("/vehicles")).json())
                after = (await http.get("/metrics")).text
                cpu1, rss = _proc(child.pid)
        finally:
            child.terminate()
            child.wait(10)
    name = "loadmaster_vda_message_seconds"
    steady = _difference(after, before, name)
    return {
        "benchmark": "vda_load",
        "vehicles": vehicles,
        "warm_up": {"seconds": WARM_UP_S, "states_sent": joined},
        "seconds": round(elapsed, 2),
        "states_sent": sent,
        "states_per_s": round(sent / elapsed, 1),
        "vehicles_registered": registered,
        "message_p50_ms_at_most": _histogram_quantile(steady, name, 0.5),
        "message_p99_ms_at_most": _histogram_quantile(steady, name, 0.99),
        "message_p99_ms_at_most_with_joining": _histogram_quantile(after, name, 0.99),
        "share_of_messages_over_5_ms": _share_over(steady, name, 0.005),
        "supervisor_cpu_pct": round(100 * (cpu1 - cpu0) / elapsed, 1),
        "supervisor_rss_mib": round(rss / 2**20, 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", type=int, default=200)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--db", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--broker", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.serve:
        asyncio.run(_serve(args.vehicles, args.db, args.broker))
        return
    print(json.dumps(asyncio.run(_drive(args.vehicles, args.seconds)), indent=2))


if __name__ == "__main__":
    main()
