"""The live service with its VDA 5050 adapter: independent vehicles (vda-5050-lib's virtual
AGV) found on the broker, given the docks they stand at, and a truck loaded by them."""

from __future__ import annotations

import asyncio
from pathlib import Path

from protocol.vda5050 import AgvId
from server.adapters.vda5050 import VdaVehicles
from server.core.settings import LiveSettings
from server.runtime import Service, ServiceSettings
from server.status import status
from server.store import Store
from warehouse.model import Warehouse

ORDER = b'{"id": "T1", "truck": "Truck-1", "stops": [{"pallets": {"P": 2}}]}'


async def _until(condition, timeout_s: float) -> None:  # type: ignore[no-untyped-def]
    async with asyncio.timeout(timeout_s):
        while not condition():
            await asyncio.sleep(0.1)


async def test_two_vda5050_vehicles_join_at_their_docks_and_load_the_truck(
    broker, start_agv, warehouse: Warehouse, tmp_path: Path
) -> None:
    settings = ServiceSettings(
        LiveSettings(speed=10.0, lost_after_s=30.0),
        adapters=("vda5050",),
        mqtt=("127.0.0.1", broker.port),
        map_id="hall",
    )
    service = Service(warehouse, None, Store(tmp_path / "s.db"), settings)
    await service.start()
    try:
        start_agv(AgvId("acme", "001"), "Dock-1")
        start_agv(AgvId("acme", "002"), "Dock-2")
        await _until(lambda: len(service.core.vehicles) == 2, 30)
        assert service.docks.owners == {"acme-001": "Dock-1", "acme-002": "Dock-2"}
        service.desk.add(ORDER, "json", "test")
        await _until(lambda: service.core.book.all_done, 120)
        await _until(
            lambda: all(str(r.phase) == "parked" for r in service.core.vehicles.values()), 60
        )
    finally:
        await service.stop()
    view = status(service)
    assert view["pallets_delivered"] == 2 and view["order_violations"] == 0
    assert view["footprint_overlaps"] == 0
    delivered = Store(tmp_path / "s.db").deliveries()
    assert sorted(d.mission for d in delivered) == ["T1/s1/P/1", "T1/s1/P/2"]
    adapter = next(a for a in service.adapters if isinstance(a, VdaVehicles))
    assert set(adapter.books) == {"acme-001", "acme-002"}
