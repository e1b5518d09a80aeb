"""The OpenAPI document describes what the handlers really accept and answer."""

from __future__ import annotations

from typing import Any

import httpx
import pytest

from server.api import create_app
from server.api.problems import PROBLEM


def _document() -> dict[str, Any]:
    document: dict[str, Any] = create_app(lambda: None).openapi()  # type: ignore[arg-type, return-value]
    return document


def test_order_body_is_declared_as_xml_and_as_the_json_model() -> None:
    document = _document()
    body = document["paths"]["/orders"]["post"]["requestBody"]
    assert body["required"] is True
    assert body["content"]["application/xml"]["schema"]["xml"] == {"name": "truck-order"}
    assert body["content"]["application/json"]["schema"] == {
        "$ref": "#/components/schemas/TruckOrder"
    }
    schemas = document["components"]["schemas"]
    assert schemas["TruckOrder"]["required"] == ["truck", "stops"]
    assert "Stop" in schemas


def test_every_error_answer_is_documented_as_problem_json() -> None:
    operations = [op for path in _document()["paths"].values() for op in path.values()]
    for operation in operations:
        errors = {code: r for code, r in operation["responses"].items() if code >= "400"}
        assert "401" in errors, operation["summary"]
        for response in errors.values():
            assert list(response["content"]) == [PROBLEM]
    post = _document()["paths"]["/orders"]["post"]["responses"]
    assert set(post) == {"201", "400", "401", "409", "413", "415", "422"}


def test_events_and_metrics_declare_their_content_types() -> None:
    paths = _document()["paths"]
    assert list(paths["/events"]["get"]["responses"]["200"]["content"]) == ["text/event-stream"]
    (metrics,) = paths["/metrics"]["get"]["responses"]["200"]["content"]
    assert metrics.startswith("text/plain")


@pytest.mark.parametrize(("path", "allow"), [("/orders", "GET, POST"), ("/status", "GET")])
async def test_a_wrong_method_is_405_with_every_allowed_method(path: str, allow: str) -> None:
    transport = httpx.ASGITransport(app=create_app(lambda: None))  # type: ignore[arg-type]
    async with httpx.AsyncClient(transport=transport, base_url="http://t") as client:
        reply = await client.patch(path)
    assert reply.status_code == 405
    assert reply.headers["allow"] == allow
    assert reply.headers["content-type"] == PROBLEM
