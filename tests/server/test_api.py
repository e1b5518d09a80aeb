"""REST details through httpx + LifespanManager: orders, errors as problem+json, auth, views."""

from __future__ import annotations

from collections.abc import AsyncIterator, Callable
from pathlib import Path
from typing import Any

import httpx
import pytest
from asgi_lifespan import LifespanManager
from fastapi import FastAPI

from protocol import GoTo, Hello, Pose
from server.adapters.goto import MemoryLink
from server.api import create_app
from server.runtime import Service
from warehouse.quality import lane_quality

XML = {"content-type": "application/xml"}


@pytest.fixture
async def app(db_path: Path, make_service: Callable[..., Service]) -> AsyncIterator[FastAPI]:
    app = create_app(lambda: make_service(db_path, api_token="s3cret"))
    async with LifespanManager(app):
        yield app


@pytest.fixture
async def client(app: FastAPI) -> AsyncIterator[httpx.AsyncClient]:
    transport = httpx.ASGITransport(app=app)
    headers = {"authorization": "Bearer s3cret"}
    async with httpx.AsyncClient(transport=transport, base_url="http://t", headers=headers) as c:
        yield c


def docked_vehicle(service: Service, vehicle: str) -> MemoryLink:
    """A connected vehicle that has reported a pose at its dock (so the core registered it)."""
    dock = service.goto.admit(Hello(vehicle))
    assert dock.pose is not None
    link = MemoryLink()
    service.goto.connected(vehicle, link)
    service.goto.pose(vehicle, Pose(0.0, dock.pose[0], dock.pose[1], 0.0))
    return link


async def test_xml_order_is_accepted_with_missions_in_loading_order(
    client: httpx.AsyncClient, order_xml: bytes
) -> None:
    reply = await client.post("/orders", content=order_xml, headers=XML)
    assert reply.status_code == 201
    assert reply.json() == {
        "id": "T1",
        "truck": "Truck-1",
        "missions": [["T1/s2/B/1"], ["T1/s1/A/1"]],
    }
    order = (await client.get("/orders/T1")).json()
    assert order["state"] == "waiting" and [s["ordered"] for s in order["stops"]] == [1, 1]


async def test_json_order_without_id_gets_a_generated_one(client: httpx.AsyncClient) -> None:
    body = {"truck": "Truck-1", "stops": [{"pallets": {"A": 2}}]}
    reply = await client.post("/orders", json=body)
    assert reply.status_code == 201 and reply.json()["id"] == "order-1"


async def test_duplicate_order_id_is_a_conflict(
    client: httpx.AsyncClient, order_xml: bytes
) -> None:
    assert (await client.post("/orders", content=order_xml, headers=XML)).status_code == 201
    reply = await client.post("/orders", content=order_xml, headers=XML)
    assert reply.status_code == 409
    assert reply.headers["content-type"] == "application/problem+json"


async def test_malformed_xml_is_rejected_with_its_line(client: httpx.AsyncClient) -> None:
    reply = await client.post(
        "/orders", content=b"<truck-order truck='Truck-1'>\n<stop>", headers=XML
    )
    assert reply.status_code == 400
    problem = reply.json()
    assert problem["where"] == "request body:2" and "not well-formed" in problem["detail"]


async def test_entity_bomb_is_refused(client: httpx.AsyncClient) -> None:
    bomb = (
        b'<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
        b'<!ENTITY lol2 "&lol;&lol;&lol;">]><truck-order truck="&lol2;"/>'
    )
    reply = await client.post("/orders", content=bomb, headers=XML)
    assert reply.status_code == 400 and "DTD" in reply.json()["detail"]


@pytest.mark.parametrize(
    ("body", "needle"),
    [
        ({"truck": "Truck-9", "stops": [{"pallets": {"A": 1}}]}, "unknown truck 'Truck-9'"),
        ({"truck": "Truck-1", "stops": [{"pallets": {"Z": 1}}]}, "pallet type 'Z'"),
    ],
)
async def test_order_the_map_cannot_serve_is_unprocessable(
    client: httpx.AsyncClient, body: dict[str, object], needle: str
) -> None:
    reply = await client.post("/orders", json=body)
    assert reply.status_code == 422 and needle in reply.json()["detail"]


async def test_huge_body_is_too_large(client: httpx.AsyncClient) -> None:
    reply = await client.post("/orders", content=b" " * (2 << 20), headers=XML)
    assert reply.status_code == 413


async def test_unknown_content_type_is_unsupported(client: httpx.AsyncClient) -> None:
    reply = await client.post("/orders", content=b"x", headers={"content-type": "text/plain"})
    assert reply.status_code == 415


async def test_write_without_the_api_token_is_unauthorized(
    client: httpx.AsyncClient, order_xml: bytes
) -> None:
    reply = await client.post(
        "/orders", content=order_xml, headers={**XML, "authorization": "Bearer wrong"}
    )
    assert reply.status_code == 401 and reply.json()["status"] == 401
    assert (await client.get("/status")).status_code == 200


async def test_withdrawn_order_keeps_nothing_to_deliver(
    client: httpx.AsyncClient, order_xml: bytes
) -> None:
    await client.post("/orders", content=order_xml, headers=XML)
    reply = await client.delete("/orders/T1")
    assert reply.status_code == 200 and reply.json()["state"] == "withdrawn"
    assert (await client.get("/status")).json()["pallets_ordered"] == 0


async def test_status_has_the_sim_json_keys(client: httpx.AsyncClient) -> None:
    status = (await client.get("/status")).json()
    keys = {
        "map",
        "orders",
        "vehicles",
        "planner",
        "policy",
        "seed",
        "distance_m",
        "makespan_s",
        "pallets_delivered",
        "pallets_ordered",
        "idle_pct",
        "waiting_pct",
        "collisions",
        "deadlock",
        "order_violations",
        "lower_bound_s",
        "decisions",
        "moves_held",
        "wall_s",
        "live",
    }
    assert keys <= status.keys() and status["deadlock"] is False


async def test_map_has_lane_graph_and_floorplan(client: httpx.AsyncClient) -> None:
    data = (await client.get("/map")).json()
    kinds = {f["geometry"]["type"] for f in data["features"]}
    assert kinds == {"Point", "LineString"}
    assert {f["properties"]["kind"] for f in data["floorplan"]["features"]} == {
        "floor",
        "obstacles",
    }


async def test_map_quality_is_what_loadmaster_map_prints_for_the_served_lanes(
    app: FastAPI, client: httpx.AsyncClient
) -> None:
    service: Service = app.state.service
    assert service.floorplan is not None
    expected = lane_quality(service.warehouse, service.floorplan.free_space)
    quality = (await client.get("/map/quality")).json()
    assert quality == expected
    assert quality["mission_leg_detour"]["dock_to_loading"] >= 1.0
    assert quality["all_stations_reachable_from_every_dock"] is True
    assert (await client.get("/map/quality")).json() == quality  # measured once, then kept


async def test_map_quality_without_a_floorplan_leaves_out_only_what_needs_the_walls(
    db_path: Path, make_service: Callable[..., Service]
) -> None:
    def without_floorplan() -> Service:
        service = make_service(db_path)
        service.floorplan = None
        return service

    app = create_app(without_floorplan)
    async with LifespanManager(app):
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://t") as c:
            quality = (await c.get("/map/quality")).json()
    assert quality["mission_leg_detour"] is None and quality["min_wall_clearance_m"] is None
    assert quality["lanes"] == len(app.state.service.warehouse.lanes)


async def test_metrics_count_order_requests(client: httpx.AsyncClient, order_xml: bytes) -> None:
    await client.post("/orders", content=order_xml, headers=XML)
    text = (await client.get("/metrics")).text
    assert 'loadmaster_order_requests_total{status="201"} 1.0' in text
    assert "loadmaster_vehicles_connected 0.0" in text


async def test_unknown_vehicle_is_a_problem(client: httpx.AsyncClient) -> None:
    reply = await client.get("/vehicles/nobody")
    assert reply.status_code == 404 and reply.json()["instance"] == "/vehicles/nobody"


async def test_vehicles_list_the_lane_granted_to_leave_the_dock(
    app: FastAPI, client: httpx.AsyncClient, order_xml: bytes
) -> None:
    service: Service = app.state.service
    docked_vehicle(service, "agv-1")
    assert (await client.get("/vehicles/agv-1")).json()["released"] == []
    await client.post("/orders", content=order_xml, headers=XML)
    dock = service.docks.owners["agv-1"]
    access = service.warehouse.access_lane(dock)
    (view,) = (await client.get("/vehicles")).json()
    assert view["released"] == [access.id]
    assert view["grants"] == [{"via": dock, "lane": access.id, "to": access.other_end(dock)}]


async def test_released_lane_is_gone_once_the_vehicle_clears_the_node_at_its_end(
    app: FastAPI, client: httpx.AsyncClient, order_xml: bytes
) -> None:
    service: Service = app.state.service
    link = docked_vehicle(service, "agv-1")
    await client.post("/orders", content=order_xml, headers=XML)
    dock = service.docks.owners["agv-1"]
    access = service.warehouse.access_lane(dock)
    end = access.other_end(dock)
    events = service.hub.subscribe()
    held: list[dict[str, Any]] = []
    for seq, command in enumerate(link.commands, start=1):  # grows as legs are released
        assert isinstance(command, GoTo)
        service.goto.done("agv-1", seq)
        cleared = []
        while not events.empty():
            event = events.get_nowait()
            cleared += [event["node"]] if event["type"] == "Cleared" else []
        view = (await client.get("/vehicles/agv-1")).json()
        if end in cleared:
            break
        assert view["released"][0] == access.id, "held, tail first, until Cleared"
        held.append(view)
    else:
        pytest.fail(f"the vehicle never cleared {end}")
    ahead = held[-1]["grants"][-1]
    assert ahead["via"] == end
    assert view["released"] == [ahead["lane"]] and view["grants"] == [ahead]
