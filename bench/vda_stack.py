"""A VDA 5050 fleet on loopback: a mosquitto broker, the supervisor service with its vda5050
adapter, and one vda-5050-lib virtual AGV (node) per dock, for benchmarks (the demo's VDA
5050 fleet is our pymunk agents: `loadmaster.demo.live_stack(vehicles="vda5050")`).

The virtual AGV is the independent implementation the tests use
(`tests/protocol/vda5050/virtual_agv/`, its npm packages pinned by package-lock.json).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import subprocess
import tempfile
import time
from collections.abc import AsyncIterator
from pathlib import Path
from typing import Any

from loadmaster.broker import mosquitto
from protocol.vda5050 import AgvId
from server.core.settings import LiveSettings
from server.runtime import Service, ServiceSettings
from server.status import status, vehicle_view
from server.store import Store
from warehouse.mapfile import load_map

AGV_DIR = Path(__file__).resolve().parents[1] / "tests" / "protocol" / "vda5050" / "virtual_agv"


def install_virtual_agv() -> None:
    if not (AGV_DIR / "node_modules" / "vda-5050-lib").is_dir():
        subprocess.run(["npm", "ci", "--no-audit", "--no-fund"], cwd=AGV_DIR, check=True)


def virtual_agv(
    port: int, agv: AgvId, pose: tuple[float, float, float], node: str, map_id: str, lapse: float
) -> subprocess.Popen[bytes]:
    """One vehicle standing at graph node `node`; returns once it listens for orders."""
    options = {
        "brokerUrl": f"mqtt://127.0.0.1:{port}",
        "interfaceName": "uagv",
        "manufacturer": agv.manufacturer,
        "serialNumber": agv.serial_number,
        "mapId": map_id,
        "x": pose[0],
        "y": pose[1],
        "theta": pose[2],
        "lastNodeId": node,
        "timeLapse": lapse,
        "tickRate": 20,
    }
    process = subprocess.Popen(
        ["node", str(AGV_DIR / "virtual_agv.js"), json.dumps(options)],
        cwd=AGV_DIR,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
    )
    assert process.stdout is not None
    line = process.stdout.readline()
    if line.strip() != b"READY":
        raise RuntimeError(f"virtual AGV {agv} did not start: {line.decode(errors='replace')}")
    return process


@contextlib.asynccontextmanager
async def vda_fleet(map_path: Path, vehicles: int, speed: float) -> AsyncIterator[Service]:
    """The service with `vehicles` virtual AGVs registered at Dock-1.. of the map."""
    install_virtual_agv()
    warehouse = load_map(map_path).warehouse
    with tempfile.TemporaryDirectory() as tmp, mosquitto(Path(tmp)) as broker:
        settings = ServiceSettings(
            LiveSettings(speed=speed, lost_after_s=30.0),
            adapters=("vda5050",),
            mqtt=("127.0.0.1", broker.port),
        )
        store = Store(Path(tmp) / "s.db")
        service = Service(warehouse, None, store, settings, map_name=map_path.stem)
        processes = []
        await service.start()
        try:
            for index, dock in enumerate(warehouse.docks[:vehicles], start=1):
                agv = AgvId("loadmaster", f"vda-{index}")
                pose = warehouse.station_pose(dock.id)
                processes.append(
                    virtual_agv(broker.port, agv, pose, dock.id, service.map_name, speed)
                )
            async with asyncio.timeout(60):
                while len(service.core.vehicles) < vehicles:
                    await asyncio.sleep(0.1)
            yield service
        finally:
            await service.stop()
            for process in processes:
                process.terminate()
                process.wait(10)


async def run_orders(
    map_path: Path, orders: list[Path], vehicles: int, speed: float
) -> dict[str, Any]:
    """Post the orders, wait until every vehicle is parked again; the final /status."""
    started = time.perf_counter()
    async with vda_fleet(map_path, vehicles, speed) as service:
        for path in orders:
            service.desk.add(path.read_bytes(), "xml", str(path))
        try:
            async with asyncio.timeout(1800 / speed + 120):
                while not (
                    service.core.book.all_done
                    and all(str(r.phase) == "parked" for r in service.core.vehicles.values())
                ):
                    await asyncio.sleep(0.2)
        except TimeoutError:
            views = [vehicle_view(service, v) for v in service.core.vehicles]
            shown = ("id", "phase", "position", "held", "released", "connected", "pose")
            stuck = "\n".join(json.dumps({k: view.get(k) for k in shown}) for view in views)
            raise RuntimeError(f"the VDA 5050 fleet did not finish:\n{stuck}") from None
        result = status(service)
    wall_s = round(time.perf_counter() - started, 2)
    return {**result, "vehicles_kind": "vda5050", "stack_wall_s": wall_s}
