"""Shared pieces for the service tests: a small grid warehouse and a scripted TCP vehicle."""

from __future__ import annotations

import asyncio
import contextlib
from collections.abc import Callable, Iterator
from dataclasses import fields
from pathlib import Path
from typing import TextIO

import pytest
from shapely.geometry import box

from server.core.settings import LiveSettings
from server.runtime import Service, ServiceSettings
from server.store import Store
from warehouse.floorplan import Floorplan
from warehouse.model import Lane, Node, NodeKind, Warehouse
from warehouse.synthetic import GridSpec, grid_warehouse

ORDER_XML = b"""<?xml version="1.0"?>
<truck-order truck="Truck-1" id="T1">
  <stop><pallet type="A" count="1"/></stop>
  <stop><pallet type="B" count="1"/></stop>
</truck-order>
"""


def small_warehouse() -> Warehouse:
    return grid_warehouse(GridSpec(columns=3, rows=3, docks=2, loading=2, trucks=1, seed=1))


def small_floorplan() -> Floorplan:
    return Floorplan("test", box(-5, -5, 20, 20), box(-5, -5, -4, 20), ())


def _make_service(
    db: Path, speed: float = 200.0, log: TextIO | None = None, **settings: object
) -> Service:
    """A service on the small warehouse; `settings` are `LiveSettings` fields or deployment."""
    live = {name: settings.pop(name) for name in LIVE_FIELDS & settings.keys()}
    return Service(
        small_warehouse(),
        small_floorplan(),
        Store(db),
        ServiceSettings(LiveSettings(speed=speed, **live), **settings),  # type: ignore[arg-type]
        log=log,
    )


LIVE_FIELDS = {f.name for f in fields(LiveSettings)}


def corridor(capacity: int) -> Warehouse:
    """Dock-1 -(3 m)- west -(20 m, `capacity`)- east -(3 m)- Truck-1, along y = 0."""
    nodes = {
        "west": Node("west", NodeKind.INTERSECTION, 0.0, 0.0, radius_m=1.0),
        "east": Node("east", NodeKind.INTERSECTION, 20.0, 0.0, radius_m=1.0),
        "Dock-1": Node("Dock-1", NodeKind.DOCK, -3.0, 0.0, name="Dock-1"),
        "Truck-1": Node("Truck-1", NodeKind.UNLOADING, 23.0, 0.0, name="Truck-1"),
    }
    lanes = {
        "main": Lane("main", "west", "east", ((0.0, 0.0), (20.0, 0.0)), capacity),
        "bay": Lane("bay", "Dock-1", "west", ((-3.0, 0.0), (0.0, 0.0)), 1),
        "truck": Lane("truck", "east", "Truck-1", ((20.0, 0.0), (23.0, 0.0)), 1),
    }
    return Warehouse(nodes=nodes, lanes=lanes, name="corridor")


@pytest.fixture
def make_corridor() -> Callable[[int], Warehouse]:
    return corridor


@pytest.fixture
def make_service() -> Callable[..., Service]:
    return _make_service


@pytest.fixture
def order_xml() -> bytes:
    return ORDER_XML


@pytest.fixture
def vehicle_type() -> type[ScriptedVehicle]:
    return ScriptedVehicle


@pytest.fixture
def db_path(tmp_path: Path) -> Iterator[Path]:
    yield tmp_path / "supervisor.db"


class ScriptedVehicle:
    """A vehicle written by hand: jumps to each GOTO's last waypoint and answers DONE."""

    def __init__(self, vehicle_id: str, dock: str | None = None) -> None:
        self.id, self.dock = vehicle_id, dock
        self.x = self.y = self.theta = 0.0
        self.load: str | None = None
        self.t = 0.0
        self.lines: list[str] = []
        self.reader: asyncio.StreamReader | None = None
        self.writer: asyncio.StreamWriter | None = None

    async def connect(self, port: int, x: float | None = None, y: float | None = None) -> str:
        self.reader, self.writer = await asyncio.open_connection("127.0.0.1", port)
        hello = f"HELLO {self.id} 1" + (f" dock={self.dock}" if self.dock else "")
        await self.write(hello)
        welcome = await self.readline()
        fields = dict(f.split("=", 1) for f in welcome.split() if "=" in f)
        self.x, self.y = float(fields.get("x", 0)), float(fields.get("y", 0))
        if x is not None and y is not None:
            self.x, self.y = x, y
        await self.pose()
        return welcome

    async def write(self, line: str) -> None:
        assert self.writer is not None
        self.writer.write(line.encode() + b"\n")
        await self.writer.drain()

    async def readline(self) -> str:
        assert self.reader is not None
        line = (await asyncio.wait_for(self.reader.readline(), 5)).decode().strip()
        self.lines.append(line)
        return line

    async def pose(self) -> None:
        self.t += 0.1
        load = self.load or "-"
        await self.write(
            f"POSE {self.t:.1f} {self.x:.4f} {self.y:.4f} {self.theta:.3f} load={load}"
        )

    async def serve(self, pallet_of: dict[str, str], until: asyncio.Event) -> None:
        """Follow commands until `until` is set; `pallet_of` maps lift order to pallets."""
        lifts = iter(pallet_of.values())
        while not until.is_set():
            try:
                line = await asyncio.wait_for(self.readline(), 0.2)
            except TimeoutError:
                await self.pose()
                continue
            verb, *rest = line.split()
            if verb == "GOTO":
                seq = rest[0]
                await self.write(f"ACK {seq}")
                points = [p for p in rest[1:] if "," in p]
                self.x, self.y = (float(c) for c in points[-1].split(","))
                await self.pose()
                await self.write(f"DONE {seq}")
            elif verb in ("LIFT", "DROP"):
                await self.write(f"ACK {rest[0]}")
                self.load = next(lifts) if verb == "LIFT" else None
                await self.pose()
                await self.write(f"DONE {rest[0]}")
            elif verb == "PING":
                await self.write(f"PONG {rest[0]}")

    async def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
            with contextlib.suppress(ConnectionError):
                await self.writer.wait_closed()
