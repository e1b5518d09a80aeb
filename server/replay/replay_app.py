"""The replay's FastAPI app: the live service's read endpoints over a `Replay`, plus control.

Paths and shapes match the live service so the same page serves both; `/replay` reads and sets
the clock, and `POST /orders` is refused because a recorded run cannot take new orders.
"""

from __future__ import annotations

import asyncio
from typing import Any

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse, StreamingResponse
from pydantic import BaseModel, Field

from runrecord.views import ReplayState
from server.api.problems import problem_response
from server.replay.replay_session import Replay
from server.replay.stream import event_stream
from server.web import mount_web
from warehouse.floorplan import floorplan_geojson
from warehouse.quality import lane_quality


class ReplayControl(BaseModel):
    """A `POST /replay` body: fields left out keep their current value."""

    playing: bool | None = None
    speed: float | None = Field(default=None, gt=0, le=1000)
    t: float | None = None


def build_app(replay: Replay) -> FastAPI:
    """The live service's read endpoints, the page, `/replay` control and `/events`."""
    app = FastAPI(title="Loadmaster replay", docs_url=None, redoc_url=None)
    app.state.quality = None  # the lane graph's figures, measured when first asked for

    def now_state() -> ReplayState:
        return replay.state_at(replay.clock.now())

    @app.get("/map")
    async def lane_graph() -> dict[str, Any]:
        return replay.warehouse.to_geojson()

    @app.get("/map/floorplan")
    async def floorplan() -> dict[str, Any]:
        return floorplan_geojson(replay.floorplan)

    @app.get("/map/quality")
    async def quality() -> dict[str, Any]:
        if app.state.quality is None:
            free = replay.floorplan.free_space if replay.floorplan is not None else None
            app.state.quality = await asyncio.to_thread(lane_quality, replay.warehouse, free)
        figures: dict[str, Any] = app.state.quality
        return figures

    @app.get("/status")
    async def status() -> dict[str, Any]:
        return now_state().status_json() | replay.clock.as_json()

    @app.get("/vehicles")
    async def vehicles() -> list[dict[str, Any]]:
        return now_state().vehicles_json()

    @app.get("/orders")
    async def orders() -> list[dict[str, Any]]:
        return now_state().orders_json()

    @app.post("/orders")
    async def add_order(request: Request) -> JSONResponse:
        return problem_response(
            409,
            "Read-only replay",
            "a replay shows a recorded run; it takes no orders",
            request.url.path,
        )

    @app.get("/replay")
    async def replay_status() -> dict[str, Any]:
        return replay.clock.as_json() | {"log": str(replay.log.path)}

    @app.post("/replay")
    async def replay_control(control: ReplayControl) -> dict[str, Any]:
        replay.clock.set(control.playing, control.speed, control.t)
        return replay.clock.as_json()

    @app.get("/events")
    async def events(request: Request) -> StreamingResponse:
        return StreamingResponse(
            event_stream(replay, request),
            media_type="text/event-stream",
            headers={"Cache-Control": "no-cache"},
        )

    mount_web(app)
    return app
