"""Who may read and write the API: bearer tokens, the page's login cookie, the dock release."""

from __future__ import annotations

from collections.abc import AsyncIterator, Callable
from pathlib import Path

import httpx
import pytest
from asgi_lifespan import LifespanManager
from fastapi import FastAPI

from protocol import Hello
from server.adapters.goto import MemoryLink
from server.api import create_app
from server.api.auth import COOKIE
from server.api.problems import PROBLEM
from server.runtime import Service

WRITE, READ = "write-token", "read-token"
XML = {"content-type": "application/xml"}


@pytest.fixture
async def app(db_path: Path, make_service: Callable[..., Service]) -> AsyncIterator[FastAPI]:
    app = create_app(lambda: make_service(db_path, api_token=WRITE), read_token=READ)
    async with LifespanManager(app):
        yield app


@pytest.fixture
async def client(app: FastAPI) -> AsyncIterator[httpx.AsyncClient]:
    transport = httpx.ASGITransport(app=app)
    async with httpx.AsyncClient(transport=transport, base_url="http://t") as c:
        yield c


def bearer(token: str) -> dict[str, str]:
    return {"authorization": f"Bearer {token}"}


async def test_reads_need_the_read_or_the_write_token_when_a_read_token_is_set(
    client: httpx.AsyncClient,
) -> None:
    refused = await client.get("/status")
    assert refused.status_code == 401
    assert refused.headers["content-type"] == PROBLEM
    assert refused.headers["www-authenticate"] == "Bearer"
    assert (await client.get("/status", headers=bearer("nope"))).status_code == 401
    for token in (READ, WRITE):
        assert (await client.get("/vehicles", headers=bearer(token))).status_code == 200
        assert (await client.get("/metrics", headers=bearer(token))).status_code == 200


async def test_the_read_token_cannot_write(client: httpx.AsyncClient, order_xml: bytes) -> None:
    reply = await client.post("/orders", content=order_xml, headers={**XML, **bearer(READ)})
    assert reply.status_code == 401
    reply = await client.post("/orders", content=order_xml, headers={**XML, **bearer(WRITE)})
    assert reply.status_code == 201


async def test_the_page_and_its_assets_need_no_token(client: httpx.AsyncClient) -> None:
    assert (await client.get("/")).status_code == 200
    assert (await client.get("/web/app.js")).status_code == 200


async def test_login_keeps_the_token_in_an_http_only_strict_cookie_and_shows_the_page(
    client: httpx.AsyncClient,
) -> None:
    reply = await client.get("/login", params={"token": READ})
    assert reply.status_code == 303 and reply.headers["location"] == "/"
    cookie = reply.headers["set-cookie"]
    assert cookie.startswith(f"{COOKIE}={READ};")
    assert "HttpOnly" in cookie and "SameSite=strict" in cookie
    assert (await client.get("/status")).status_code == 200  # the client kept the cookie


async def test_login_with_a_wrong_token_is_refused(client: httpx.AsyncClient) -> None:
    reply = await client.get("/login", params={"token": "guess"})
    assert reply.status_code == 401 and COOKIE not in reply.headers.get("set-cookie", "")


async def test_the_cookie_writes_only_with_this_servers_origin(
    client: httpx.AsyncClient, order_xml: bytes
) -> None:
    await client.get("/login", params={"token": WRITE})
    assert (await client.post("/orders", content=order_xml, headers=XML)).status_code == 401
    evil = {**XML, "origin": "http://evil.example"}
    assert (await client.post("/orders", content=order_xml, headers=evil)).status_code == 401
    page = {**XML, "origin": "http://t"}
    assert (await client.post("/orders", content=order_xml, headers=page)).status_code == 201


async def test_releasing_a_claimed_dock_frees_it(client: httpx.AsyncClient, app: FastAPI) -> None:
    service: Service = app.state.service
    dock = service.goto.admit(Hello("evil-1")).station  # a HELLO claimed it, then went silent
    reply = await client.delete("/vehicles/evil-1/dock", headers=bearer(WRITE))
    assert reply.status_code == 200
    assert reply.json() == {"vehicle": "evil-1", "dock": dock}
    assert "evil-1" not in service.docks.owners
    assert service.goto.admit(Hello("agv-9")).station == dock  # free for the next vehicle


@pytest.mark.parametrize(("vehicle", "status"), [("nobody", 404), ("agv-1", 409), ("evil-1", 401)])
async def test_dock_release_refusals_are_problems(
    client: httpx.AsyncClient, app: FastAPI, vehicle: str, status: int
) -> None:
    service: Service = app.state.service
    service.goto.admit(Hello("evil-1"))
    service.goto.admit(Hello("agv-1"))
    service.goto.connected("agv-1", MemoryLink())
    token = READ if status == 401 else WRITE
    reply = await client.delete(f"/vehicles/{vehicle}/dock", headers=bearer(token))
    assert reply.status_code == status
    assert reply.headers["content-type"] == PROBLEM
    assert {"evil-1", "agv-1"} <= set(service.docks.owners)
