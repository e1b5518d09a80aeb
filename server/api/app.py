"""The FastAPI application around one `Service`; its lifespan starts and stops the service and
the vehicles' TCP server in the same event loop as uvicorn.

`create_app(factory, tcp_host, tcp_port, read_token)`: the factory builds the Service when the
app starts (so the database opens in the serving loop); `app.state.service` and
`app.state.fleet` are set while it runs. Who may read and write: `server.api.auth`.
"""

from __future__ import annotations

import asyncio
import json
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from typing import Any

from fastapi import FastAPI, Request

from server.api import openapi
from server.api.auth import READ, WRITE, login
from server.api.openapi import ORDER_BODY, EventStream, PrometheusText, problems
from server.api.problems import Problem, install
from server.fleet import FleetServer
from server.intake import IntakeError, body_format
from server.recorder import ViewFeed
from server.runtime import Service
from server.status import order_view, status, vehicle_ids, vehicle_view, vehicle_views
from server.web import mount_web
from warehouse.orders import MAX_BYTES
from warehouse.quality import lane_quality

KEEPALIVE_S = 15.0


def create_app(
    factory: Callable[[], Service],
    tcp_host: str = "127.0.0.1",
    tcp_port: int = 0,
    read_token: str | None = None,
) -> FastAPI:
    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        service = factory()
        views = ViewFeed(service.hub, lambda: vehicle_views(service), service.now)
        service.recorder.observers.append(views)
        fleet = FleetServer(service)
        await service.start()
        await fleet.start(tcp_host, tcp_port)
        app.state.service, app.state.fleet, app.state.views = service, fleet, views
        app.state.quality = None  # the lane graph's figures, measured when first asked for
        try:
            yield
        finally:
            await fleet.stop()
            await service.stop()

    app = FastAPI(title="Loadmaster supervisor", lifespan=lifespan)
    app.state.read_token = read_token
    install(app)
    openapi.install(app)
    app.add_api_route("/login", login, methods=["GET"], include_in_schema=False)
    _routes(app)
    mount_web(app)
    return app


def _service(request: Request) -> Service:
    service: Service = request.app.state.service
    return service


async def _read_limited(request: Request) -> bytes:
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > MAX_BYTES:
        raise Problem(413, "Body too large", f"the body has {declared} bytes, at most {MAX_BYTES}")
    body = bytearray()
    async for chunk in request.stream():
        body += chunk
        if len(body) > MAX_BYTES:
            raise Problem(413, "Body too large", f"the body is over {MAX_BYTES} bytes")
    return bytes(body)


def _routes(app: FastAPI) -> None:
    @app.post(
        "/orders",
        status_code=201,
        summary="Add one truck order (XML or JSON)",
        openapi_extra=ORDER_BODY,
        dependencies=WRITE,
        responses=problems(400, 401, 409, 413, 415, 422),
    )
    async def post_order(request: Request) -> dict[str, Any]:
        service = _service(request)
        fmt = body_format(request.headers.get("content-type", ""))
        if fmt is None:
            service.telemetry.order_requests.labels("415").inc()
            raise Problem(
                415, "Unsupported media type", "send application/xml, text/xml or application/json"
            )
        body = await _read_limited(request)
        try:
            planned = service.desk.add(body, fmt, "request body")
        except IntakeError as error:
            service.telemetry.order_requests.labels(str(error.status)).inc()
            raise Problem(
                error.status,
                "Bad order",
                str(error.error),
                where=error.error.where,
                what=error.error.what,
            ) from None
        except KeyError as error:
            service.telemetry.order_requests.labels("409").inc()
            raise Problem(409, "Duplicate order", f"order {error.args[0]} exists already") from None
        service.telemetry.order_requests.labels("201").inc()
        return {
            "id": planned.id,
            "truck": planned.truck,
            "missions": [[m.id for m in group] for group in planned.groups],
        }

    @app.get(
        "/orders",
        summary="Every order with its progress",
        dependencies=READ,
        responses=problems(401),
    )
    async def get_orders(request: Request) -> list[dict[str, Any]]:
        service = _service(request)
        return [order_view(service, order_id) for order_id in service.desk.orders]

    @app.get(
        "/orders/{order_id}",
        summary="One order: state, per-stop progress, loaded pallets",
        dependencies=READ,
        responses=problems(401, 404, 422),
    )
    async def get_order(order_id: str, request: Request) -> dict[str, Any]:
        service = _service(request)
        if order_id not in service.desk.orders:
            raise Problem(404, "No such order", f"order {order_id} is unknown")
        return order_view(service, order_id)

    @app.delete(
        "/orders/{order_id}",
        summary="Withdraw what has not started",
        dependencies=WRITE,
        responses=problems(401, 404, 422),
    )
    async def delete_order(order_id: str, request: Request) -> dict[str, Any]:
        service = _service(request)
        if order_id not in service.desk.orders:
            raise Problem(404, "No such order", f"order {order_id} is unknown")
        service.desk.withdraw(order_id)
        return order_view(service, order_id)

    @app.get(
        "/vehicles",
        summary="Every vehicle: pose, phase, mission, route, connection",
        dependencies=READ,
        responses=problems(401),
    )
    async def get_vehicles(request: Request) -> list[dict[str, Any]]:
        return vehicle_views(_service(request))

    @app.get(
        "/vehicles/{vehicle_id}",
        summary="One vehicle",
        dependencies=READ,
        responses=problems(401, 404, 422),
    )
    async def get_vehicle(vehicle_id: str, request: Request) -> dict[str, Any]:
        service = _service(request)
        if vehicle_id not in vehicle_ids(service):
            raise Problem(404, "No such vehicle", f"vehicle {vehicle_id} is unknown")
        return vehicle_view(service, vehicle_id)

    @app.delete(
        "/vehicles/{vehicle_id}/dock",
        summary="Free the dock a vehicle claimed, so that a vehicle gone for good (or a bogus "
        "HELLO) does not keep it",
        dependencies=WRITE,
        responses=problems(401, 404, 409, 422),
    )
    async def release_dock(vehicle_id: str, request: Request) -> dict[str, str]:
        service = _service(request)
        try:
            dock = service.release_dock(vehicle_id)
        except KeyError:
            raise Problem(404, "No dock", f"vehicle {vehicle_id} holds no dock") from None
        except ValueError as error:
            raise Problem(409, "Dock in use", str(error)) from None
        return {"vehicle": vehicle_id, "dock": dock}

    @app.get(
        "/status",
        summary="The run's figures, as `loadmaster sim --json` reports them",
        dependencies=READ,
        responses=problems(401),
    )
    async def get_status(request: Request) -> dict[str, Any]:
        return status(_service(request))

    @app.get(
        "/map",
        summary="The lane graph as GeoJSON, with the floorplan's walls",
        dependencies=READ,
        responses=problems(401),
    )
    async def get_map(request: Request) -> dict[str, Any]:
        service = _service(request)
        data = service.warehouse.to_geojson()
        data["floorplan"] = _floorplan(service)
        return data

    @app.get(
        "/map/quality",
        summary="The lane graph's quality figures, as `loadmaster map --json` prints them "
        "(detour on mission legs, sharp turns, one-way share, clearances)",
        dependencies=READ,
        responses=problems(401),
    )
    async def get_map_quality(request: Request) -> dict[str, Any]:
        if request.app.state.quality is None:
            service = _service(request)
            free = service.floorplan.free_space if service.floorplan is not None else None
            request.app.state.quality = await asyncio.to_thread(
                lane_quality, service.warehouse, free, service.agv
            )
        quality: dict[str, Any] = request.app.state.quality
        return quality

    @app.get(
        "/map/floorplan",
        summary="Floor and obstacles as GeoJSON polygons",
        dependencies=READ,
        responses=problems(401),
    )
    async def get_floorplan(request: Request) -> dict[str, Any]:
        return _floorplan(_service(request))

    @app.get(
        "/events",
        summary="Server-sent events: a snapshot of every vehicle's view, then each vehicle "
        "view that changed, poses and core notices, as JSON",
        dependencies=READ,
        response_class=EventStream,
        responses=problems(401),
    )
    async def get_events(request: Request) -> EventStream:
        service = _service(request)
        views: ViewFeed = request.app.state.views
        # what changed is sent to the clients there are, then this one starts from all of it
        vehicles = views.publish()
        snapshot = {
            "type": "snapshot",
            "t": round(service.now(), 3),
            "snapshot": {"vehicles": vehicles},
        }
        queue = service.hub.subscribe()

        async def stream() -> AsyncIterator[str]:
            try:
                yield ": connected\n\n"
                yield f"event: snapshot\ndata: {json.dumps(snapshot)}\n\n"
                while True:
                    try:
                        async with asyncio.timeout(KEEPALIVE_S):
                            item = await queue.get()
                    except TimeoutError:
                        yield ": keep-alive\n\n"
                        continue
                    yield f"event: {item['type']}\ndata: {json.dumps(item)}\n\n"
            finally:
                service.hub.unsubscribe(queue)

        return EventStream(stream(), headers={"Cache-Control": "no-cache"})

    @app.get(
        "/metrics",
        summary="Prometheus metrics (text exposition format 0.0.4)",
        dependencies=READ,
        response_class=PrometheusText,
        responses=problems(401),
    )
    async def get_metrics(request: Request) -> PrometheusText:
        return PrometheusText(_service(request).telemetry.render())


def _floorplan(service: Service) -> dict[str, Any]:
    plan = service.floorplan
    return plan.to_geojson() if plan is not None else {"type": "FeatureCollection", "features": []}
