"""The live event stream's vehicle views over real uvicorn and real TCP: the page shows what the
server folded, so the stream must carry every view that changed, and only those."""

from __future__ import annotations

import asyncio
import json
from collections.abc import AsyncIterator, Callable
from pathlib import Path
from typing import Any

import httpx
import uvicorn

from server.api import create_app
from server.core.supervisor import Phase
from server.runtime import Service

ONE_PALLET = b"""<?xml version="1.0"?>
<truck-order truck="Truck-1" id="T1"><stop><pallet type="A" count="1"/></stop></truck-order>
"""
PHASES = {str(phase) for phase in Phase}


def without_pose(view: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in view.items() if k != "pose"}


async def items(lines: AsyncIterator[str]) -> AsyncIterator[dict[str, Any]]:
    async for line in lines:
        if line.startswith("data: "):
            yield json.loads(line.removeprefix("data: "))


async def test_stream_sends_a_snapshot_then_each_changed_view_and_never_an_unchanged_one(
    db_path: Path, make_service: Callable[..., Service], vehicle_type: type
) -> None:
    app = create_app(lambda: make_service(db_path))
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=0, log_level="warning"))
    serving = asyncio.create_task(server.serve())
    while not server.started:
        await asyncio.sleep(0.01)
    url = f"http://127.0.0.1:{server.servers[0].sockets[0].getsockname()[1]}"
    tcp_port = app.state.fleet.address[1]
    fleet = [vehicle_type("agv-1", dock="Dock-1"), vehicle_type("agv-2", dock="Dock-2")]
    finished = asyncio.Event()
    driving: list[asyncio.Task[None]] = []
    try:
        async with httpx.AsyncClient(base_url=url, timeout=10) as client:
            for vehicle in fleet:
                await vehicle.connect(tcp_port)
                driving.append(asyncio.create_task(vehicle.serve({"1": "A"}, finished)))
            while sum(v["registered"] for v in (await client.get("/vehicles")).json()) < 2:
                await asyncio.sleep(0.02)
            views: list[dict[str, Any]] = []
            async with client.stream("GET", "/events") as stream:
                received = items(stream.aiter_lines())
                snapshot = await asyncio.wait_for(anext(received), 5)
                assert [v["id"] for v in snapshot["snapshot"]["vehicles"]] == ["agv-1", "agv-2"]
                assert {v["phase"] for v in snapshot["snapshot"]["vehicles"]} == {"parked"}
                reply = await client.post(
                    "/orders", content=ONE_PALLET, headers={"content-type": "application/xml"}
                )
                assert reply.status_code == 201, reply.text
                async with asyncio.timeout(20):
                    async for item in received:
                        if "vehicle_view" not in item:
                            continue
                        views.append(item["vehicle_view"])
                        done = [v for v in views if v["mission"] is None]
                        if views[0]["mission"] and done and done[-1]["phase"] == "parked":
                            break
            now = {v["id"]: without_pose(v) for v in (await client.get("/vehicles")).json()}
    finally:
        finished.set()
        await asyncio.gather(*driving)
        for vehicle in fleet:
            await vehicle.close()
        server.should_exit = True
        await serving
    busy = views[0]["id"]
    assert {v["id"] for v in views} == {busy}, "the idle vehicle's view never changed"
    phases = [v["phase"] for v in views]
    assert set(phases) <= PHASES
    assert phases[0] == "to_pickup" and phases[-1] == "parked"
    assert {"loading", "to_drop", "unloading", "homing"} <= set(phases)
    assert [v["held"] for v in views] == [None] * len(views)  # one mission: nothing to wait for
    shown = [without_pose(v) for v in views]
    assert all(a != b for a, b in zip(shown, shown[1:], strict=False)), "a view was resent"
    assert shown[-1] == now[busy]  # the last view sent is what /vehicles says now
