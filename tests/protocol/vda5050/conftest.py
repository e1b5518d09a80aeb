"""Fixtures for the VDA 5050 tests: the official schemas, a real mosquitto broker on loopback
and independent virtual vehicles (vda-5050-lib under node), each skipped with the reason when
its program is not installed."""

from __future__ import annotations

import json
import shutil
import subprocess
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
from jsonschema import Draft202012Validator

from loadmaster.broker import Broker, BrokerMissing, free_port, program
from protocol.vda5050 import AgvId
from server.vda5050 import Layout, OrderBook
from warehouse.model import Lane, Node, NodeKind, Warehouse

HERE = Path(__file__).parent
SCHEMAS = HERE.parent.parent / "data" / "vda5050"
AGV_DIR = HERE / "virtual_agv"
AGV = AgvId("acme", "001")


def load_lanes() -> Warehouse:
    """Dock-1 (0,0) -L0- n1 (8,0) -L1- n2 (16,0) -L2- Loading-A (16,8); n1 -L3- Truck-1 (8,8);
    n2 -L4- Dock-2 (16,-8). Lanes of 8 m, capacity 1."""
    nodes = {
        "Dock-1": Node("Dock-1", NodeKind.DOCK, 0.0, 0.0),
        "n1": Node("n1", NodeKind.INTERSECTION, 8.0, 0.0),
        "n2": Node("n2", NodeKind.INTERSECTION, 16.0, 0.0),
        "Loading-A": Node("Loading-A", NodeKind.LOADING, 16.0, 8.0, pallet="P"),
        "Truck-1": Node("Truck-1", NodeKind.UNLOADING, 8.0, 8.0),
        "Dock-2": Node("Dock-2", NodeKind.DOCK, 16.0, -8.0),
    }
    lanes = {
        "L0": Lane("L0", "Dock-1", "n1", ((0.0, 0.0), (8.0, 0.0))),
        "L1": Lane("L1", "n1", "n2", ((8.0, 0.0), (16.0, 0.0))),
        "L2": Lane("L2", "n2", "Loading-A", ((16.0, 0.0), (16.0, 8.0))),
        "L3": Lane("L3", "n1", "Truck-1", ((8.0, 0.0), (8.0, 8.0))),
        "L4": Lane("L4", "n2", "Dock-2", ((16.0, 0.0), (16.0, -8.0))),
    }
    return Warehouse(nodes=nodes, lanes=lanes, name="vda-small")


@pytest.fixture
def warehouse() -> Warehouse:
    return load_lanes()


@pytest.fixture
def layout(warehouse: Warehouse) -> Layout:
    return Layout(warehouse)


@pytest.fixture
def book(layout: Layout) -> OrderBook:
    return OrderBook("agv1", AGV, layout, "Dock-1", map_id="hall", order_prefix="run1")


@pytest.fixture(scope="session")
def schema() -> Callable[[str, str], Draft202012Validator]:
    """schema(version, name) -> a validator for one official schema file."""

    def load(version: str, name: str) -> Draft202012Validator:
        document = json.loads((SCHEMAS / version / f"{name}.schema").read_text())
        Draft202012Validator.check_schema(document)
        return Draft202012Validator(document)

    return load


@pytest.fixture
def broker(tmp_path: Path) -> Iterator[Broker]:
    """A real mosquitto listening on 127.0.0.1 only, for one test."""
    try:
        program()
    except BrokerMissing as missing:
        pytest.skip(str(missing))
    broker = Broker(tmp_path, free_port())
    try:
        broker.start()
        yield broker
    finally:
        broker.stop()


def _node_modules() -> None:
    """`npm ci` once, if the virtual vehicle's packages are not installed yet."""
    if (AGV_DIR / "node_modules" / "vda-5050-lib").is_dir():
        return
    npm = shutil.which("npm")
    if npm is None:
        pytest.skip("npm is not installed: cannot install vda-5050-lib for the virtual AGV")
    result = subprocess.run(
        [npm, "ci", "--no-audit", "--no-fund"],
        cwd=AGV_DIR,
        capture_output=True,
        text=True,
        timeout=300,
    )
    if result.returncode != 0:
        pytest.fail(f"npm ci failed in {AGV_DIR}: {result.stderr[-2000:]}")


@dataclass
class VirtualAgv:
    agv: AgvId
    process: subprocess.Popen[bytes]


StartAgv = Callable[..., VirtualAgv]


@pytest.fixture
def start_agv(broker: Broker) -> Iterator[StartAgv]:
    """start_agv(agv, node, map_id=..., time_lapse=...) -> one virtual AGV process standing
    at a graph node of the small lane graph, connected to the test's broker."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node is not installed: the virtual AGV runs on node")
    _node_modules()
    started: list[VirtualAgv] = []
    warehouse = load_lanes()

    def start(agv: AgvId, at: str, *, map_id: str = "hall", time_lapse: float = 10.0) -> VirtualAgv:
        position = warehouse.nodes[at]
        options = {
            "brokerUrl": broker.url,
            "interfaceName": "uagv",
            "manufacturer": agv.manufacturer,
            "serialNumber": agv.serial_number,
            "mapId": map_id,
            "x": position.x,
            "y": position.y,
            "theta": warehouse.station_pose(at)[2],
            "lastNodeId": at,
            "timeLapse": time_lapse,
            "tickRate": 20,  # steps per second of wall-clock time
        }
        assert node is not None
        process = subprocess.Popen(
            [node, str(AGV_DIR / "virtual_agv.js"), json.dumps(options)],
            cwd=AGV_DIR,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
        )
        vehicle = VirtualAgv(agv, process)
        started.append(vehicle)
        assert process.stdout is not None
        watchdog = threading.Timer(30.0, process.kill)  # a vehicle that hangs is killed
        watchdog.start()
        line = process.stdout.readline()  # READY, or the error it died of
        watchdog.cancel()
        if line.strip() != b"READY":
            rest = process.stdout.read().decode(errors="replace")
            raise RuntimeError(f"virtual AGV did not start: {line.decode()}{rest}")
        return vehicle

    yield start
    for vehicle in started:
        vehicle.process.terminate()
        try:
            vehicle.process.wait(10)
        except subprocess.TimeoutExpired:
            vehicle.process.kill()
            vehicle.process.wait(10)
        assert vehicle.process.stdout is not None
        vehicle.process.stdout.close()


MakeState = Callable[..., bytes]


@pytest.fixture
def make_state() -> MakeState:
    """make_state(header_id, order_id, last=(node, seq), waiting=[(node, seq)], actions=[(id,
    type, status)], errors=[...], **fields) -> the JSON of a valid 2.0.0 state of AGV."""

    def make(
        header_id: int,
        order_id: str = "",
        last: tuple[str, int] = ("Dock-1", 0),
        waiting: list[tuple[str, int]] | None = None,
        actions: list[tuple[str, str, str]] | None = None,
        errors: list[dict[str, object]] | None = None,
        **fields: object,
    ) -> bytes:
        state: dict[str, object] = {
            "headerId": header_id,
            "timestamp": "2026-12-15T08:00:00.000Z",
            "version": "2.0.0",
            "manufacturer": AGV.manufacturer,
            "serialNumber": AGV.serial_number,
            "orderId": order_id,
            "orderUpdateId": 0,
            "lastNodeId": last[0],
            "lastNodeSequenceId": last[1],
            "nodeStates": [
                {"nodeId": n, "sequenceId": s, "released": True} for n, s in waiting or []
            ],
            "edgeStates": [],
            "driving": False,
            "actionStates": [
                {"actionId": i, "actionType": t, "actionStatus": st} for i, t, st in actions or []
            ],
            "batteryState": {"batteryCharge": 100, "charging": False},
            "operatingMode": "AUTOMATIC",
            "errors": errors or [],
            "safetyState": {"eStop": "NONE", "fieldViolation": False},
        }
        state.update(fields)
        return json.dumps(state).encode()

    return make
