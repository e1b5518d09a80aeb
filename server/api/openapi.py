"""What the OpenAPI document says that FastAPI cannot infer: raw order bodies, problem answers,
event-stream and Prometheus content types.

POST /orders reads its body itself (XML or JSON by Content-Type, size-limited before parsing),
so the body is declared here for clients and for schemathesis, which generates requests from
the document. Every error answer is application/problem+json (`server.api.problems`).
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from fastapi.responses import PlainTextResponse, StreamingResponse

from server.api.problems import PROBLEM
from warehouse.orders.model import TruckOrder

PROBLEM_SCHEMA: dict[str, Any] = {
    "type": "object",
    "description": "RFC 9457 problem details; some answers add `where` and `what`.",
    "required": ["type", "title", "status", "detail", "instance"],
    "properties": {
        "type": {"type": "string"},
        "title": {"type": "string"},
        "status": {"type": "integer"},
        "detail": {"type": "string"},
        "instance": {"type": "string"},
        "where": {"type": "string"},
        "what": {"type": "string"},
    },
}

_WHY = {
    400: "The order is not a readable truck order (syntax or schema)",
    401: "A token is required: `Authorization: Bearer <token>`",
    404: "No such resource",
    409: "Conflicts with the current state",
    413: "The body is over the size limit",
    415: "Unsupported Content-Type",
    422: "Well-formed, but this warehouse cannot serve it (or a bad parameter)",
}

# XML serialisation hints (the `xml` keyword) let generators write orders/truck-order.xsd
# documents: <truck-order truck=".." id=".."><stop><pallet type="A" count="2"/></stop>...
_NAME = {"type": "string", "minLength": 1, "maxLength": 128, "xml": {"attribute": True}}
XML_ORDER_SCHEMA: dict[str, Any] = {
    "type": "object",
    "description": "A truck order as orders/truck-order.xsd defines it (see orders/README.md).",
    "xml": {"name": "truck-order"},
    "required": ["truck", "stop"],
    "properties": {
        "truck": _NAME,
        "id": _NAME,
        "stop": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "xml": {"name": "stop"},
                "required": ["pallet"],
                "properties": {
                    "pallet": {
                        "type": "array",
                        "minItems": 1,
                        "items": {
                            "type": "object",
                            "xml": {"name": "pallet"},
                            "required": ["type"],
                            "properties": {
                                "type": _NAME,
                                "count": {
                                    "type": "integer",
                                    "minimum": 1,
                                    "maximum": 10000,
                                    "xml": {"attribute": True},
                                },
                            },
                        },
                    }
                },
            },
        },
    },
}

ORDER_BODY: dict[str, Any] = {
    "requestBody": {
        "required": True,
        "description": "One truck order, XML or JSON (the same content), at most 1 MiB.",
        "content": {
            "application/xml": {"schema": XML_ORDER_SCHEMA},
            "application/json": {"schema": {"$ref": "#/components/schemas/TruckOrder"}},
        },
    }
}


class EventStream(StreamingResponse):
    media_type = "text/event-stream"


class PrometheusText(PlainTextResponse):
    media_type = "text/plain; version=0.0.4; charset=utf-8"


def problems(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """The `responses=` entries of a route for these error statuses."""
    return {
        status: {
            "description": _WHY[status],
            "content": {PROBLEM: {"schema": {"$ref": "#/components/schemas/Problem"}}},
        }
        for status in statuses
    }


def install(app: FastAPI) -> None:
    """Add the Problem and TruckOrder schemas the routes refer to to the app's document."""

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            document = get_openapi(
                title=app.title, version=app.version, routes=app.routes, description=app.description
            )
            schemas = document.setdefault("components", {}).setdefault("schemas", {})
            schemas["Problem"] = PROBLEM_SCHEMA
            order = TruckOrder.model_json_schema(ref_template="#/components/schemas/{model}")
            schemas.update(order.pop("$defs", {}))
            schemas["TruckOrder"] = order
            app.openapi_schema = document
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
