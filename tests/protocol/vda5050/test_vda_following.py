"""Two VDA 5050 vehicles on one lane, the one in front slower than the one behind (as an agent
starved of CPU is): the follower's orders keep it a slot behind where the leader was last
seen, so it never drives into it. The live service, a real mosquitto and two of our pymunk
VDA 5050 agents in this process, the leader's physics running at a quarter of the pace."""

from __future__ import annotations

import asyncio
import contextlib
import math
from pathlib import Path

import pytest
from shapely.geometry import Polygon, box

from agents.vda_client import VdaAgent, VdaAgentConfig
from loadmaster.broker import Broker
from protocol.vda5050 import AgvId
from server.core.settings import LiveSettings
from server.runtime import Service, ServiceSettings
from server.status import status
from server.store import Store
from warehouse.agv import AGV
from warehouse.floorplan import Floorplan, StationMark
from warehouse.model import Lane, Node, NodeKind, Warehouse

pytestmark = pytest.mark.timeout(180)

SPEED = 8.0
ORDER = b'{"id": "T1", "truck": "Truck-1", "stops": [{"pallets": {"P": 2}}]}'


def corridor() -> tuple[Warehouse, Floorplan]:
    """Dock-1 2 m from n0, Dock-2 16 m from it; both drive the one-way 24 m lane L1 (room for
    three) from n0 to n1, then on to Loading-A and Truck-1; L5 and L6 loop back to n0."""
    nodes = {
        "Dock-1": Node("Dock-1", NodeKind.DOCK, 2.0, 0.0),
        "Dock-2": Node("Dock-2", NodeKind.DOCK, 4.0, -16.0),
        "n0": Node("n0", NodeKind.INTERSECTION, 4.0, 0.0),
        "n1": Node("n1", NodeKind.INTERSECTION, 28.0, 0.0),
        "Loading-A": Node("Loading-A", NodeKind.LOADING, 32.0, 0.0, pallet="P"),
        "Truck-1": Node("Truck-1", NodeKind.UNLOADING, 28.0, -4.0),
        "n2": Node("n2", NodeKind.INTERSECTION, 4.0, 6.0),
    }
    lanes = {
        "L0": Lane("L0", "Dock-1", "n0", ((2.0, 0.0), (4.0, 0.0))),
        "L4": Lane("L4", "Dock-2", "n0", ((4.0, -16.0), (4.0, 0.0))),
        "L1": Lane("L1", "n0", "n1", ((4.0, 0.0), (28.0, 0.0)), capacity=3, oneway=True),
        "L2": Lane("L2", "n1", "Loading-A", ((28.0, 0.0), (32.0, 0.0))),
        "L3": Lane("L3", "n1", "Truck-1", ((28.0, 0.0), (28.0, -4.0))),
        "L5": Lane("L5", "n1", "n2", ((28.0, 0.0), (28.0, 6.0), (4.0, 6.0)), oneway=True),
        "L6": Lane("L6", "n2", "n0", ((4.0, 6.0), (4.0, 0.0)), oneway=True),
    }
    warehouse = Warehouse(nodes=nodes, lanes=lanes, name="corridor")
    marks = tuple(
        StationMark(n.id, n.kind, n.x, n.y, n.pallet, number)
        for number, n in enumerate(nodes.values(), start=1)
        if n.is_station
    )
    return warehouse, Floorplan("corridor", box(-2, -20, 36, 8), Polygon(), marks)


def _agent(warehouse: Warehouse, plan: Floorplan, broker: Broker, serial: str, dock: str, scale):  # type: ignore[no-untyped-def]
    config = VdaAgentConfig(
        AgvId("acme", serial),
        "127.0.0.1",
        broker.port,
        dock,
        warehouse.station_pose(dock),
        "corridor",
        scale=scale,
    )
    return VdaAgent(config, plan)


def _on_l1(x: float, y: float) -> bool:
    return abs(y) < 0.3 and 4.5 < x < 27.5


async def test_a_follower_stays_a_slot_behind_a_slow_leader(broker: Broker, tmp_path: Path) -> None:
    warehouse, plan = corridor()
    settings = ServiceSettings(
        LiveSettings(speed=SPEED, lost_after_s=30.0),
        adapters=("vda5050",),
        mqtt=("127.0.0.1", broker.port),
        map_id="corridor",
    )
    service = Service(warehouse, plan, Store(tmp_path / "s.db"), settings)
    await service.start()
    slow = _agent(warehouse, plan, broker, "slow", "Dock-1", SPEED / 4)
    fast = _agent(warehouse, plan, broker, "fast", "Dock-2", SPEED)
    runs = [asyncio.create_task(agent.run()) for agent in (slow, fast)]
    closest, both_on_l1 = math.inf, 0
    try:
        async with asyncio.timeout(120):
            while len(service.core.vehicles) < 2:
                await asyncio.sleep(0.05)
            service.desk.add(ORDER, "json", "test")
            while not service.core.book.all_done:
                a, b = service.poses.get("acme-slow"), service.poses.get("acme-fast")
                if a is not None and b is not None and _on_l1(a.x, a.y) and _on_l1(b.x, b.y):
                    both_on_l1 += 1
                    closest = min(closest, abs(a.x - b.x))
                assert service.halted is None, service.halted
                await asyncio.sleep(0.02)
    finally:
        for agent in (slow, fast):
            agent.stop()
        with contextlib.suppress(Exception):
            await asyncio.gather(*runs)
        await service.stop()
    view = status(service)
    assert view["pallets_delivered"] == 2 and view["footprint_overlaps"] == 0
    assert both_on_l1 > 0, "the two vehicles never shared the lane: the test shows nothing"
    assert closest >= AGV.length_m, f"centres {closest:.2f} m apart on the lane"
