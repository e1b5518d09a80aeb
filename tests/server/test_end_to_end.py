"""The whole service on loopback: real uvicorn, real TCP, a vehicle speaking by hand."""

from __future__ import annotations

import asyncio
import json
from collections.abc import Callable
from pathlib import Path

import httpx
import uvicorn

from server.api import create_app
from server.runtime import Service


async def test_posted_order_is_delivered_in_loading_order_by_a_hand_written_vehicle(
    db_path: Path, make_service: Callable[..., Service], order_xml: bytes, vehicle_type: type
) -> None:
    log = db_path.with_suffix(".jsonl").open("w")
    app = create_app(lambda: make_service(db_path, log=log))
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=0, log_level="warning"))
    serving = asyncio.create_task(server.serve())
    while not server.started:
        await asyncio.sleep(0.01)
    http_port = server.servers[0].sockets[0].getsockname()[1]
    tcp_port = app.state.fleet.address[1]
    vehicle = vehicle_type("agv-1", dock="Dock-1")
    finished = asyncio.Event()
    try:
        welcome = await vehicle.connect(tcp_port)
        assert welcome.startswith("WELCOME agv-1 1 scale=200 dock=Dock-1")
        driving = asyncio.create_task(vehicle.serve({"1": "B", "2": "A"}, finished))
        async with httpx.AsyncClient(base_url=f"http://127.0.0.1:{http_port}") as client:
            reply = await client.post(
                "/orders", content=order_xml, headers={"content-type": "application/xml"}
            )
            assert reply.status_code == 201, reply.text
            assert reply.json()["missions"] == [["T1/s2/B/1"], ["T1/s1/A/1"]]
            for _ in range(300):
                order = (await client.get("/orders/T1")).json()
                if order["state"] == "completed":
                    break
                await asyncio.sleep(0.02)
            assert [p["pallet"] for p in order["loaded"]] == ["B", "A"]
            status = (await client.get("/status")).json()
            assert status["pallets_delivered"] == 2 and status["order_violations"] == 0
            assert status["orders_loaded"] == 1 and status["orders_open"] == 0
            assert status["lead_time_p50_s"] == status["lead_time_p95_s"] > 0
            assert status["throughput_pallets_per_hour"] > 0
            metrics = (await client.get("/metrics")).text
            assert "loadmaster_orders_open 0.0" in metrics
            gauge = next(
                line
                for line in metrics.splitlines()
                if line.startswith("loadmaster_throughput_pallets_per_hour ")
            )
            assert float(gauge.split()[1]) > 0  # read at scrape time, as /status is
            vehicles = (await client.get("/vehicles")).json()
            assert vehicles[0]["connected"] is True
        finished.set()
        await driving
    finally:
        await vehicle.close()
        server.should_exit = True
        await serving
        log.close()
    records = [json.loads(line) for line in db_path.with_suffix(".jsonl").read_text().splitlines()]
    assert any(r.get("output") == "Delivered" for r in records)
