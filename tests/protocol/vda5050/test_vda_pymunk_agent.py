"""One `loadmaster agent --protocol vda5050` process and a real mosquitto; the test is master
control, sending what the supervisor's OrderBook builds for the reference map and bad
payloads, and reading the agent's own messages (each checked against the official schema)."""

from __future__ import annotations

import asyncio
import json
import subprocess
import sys
from collections.abc import AsyncIterator, Callable
from datetime import UTC, datetime
from typing import Any

import aiomqtt
import pytest

from protocol.vda5050 import AgvId, Order, encode, stamped
from server.core import commands as cmd
from server.vda5050 import Layout, OrderBook
from warehouse.assets import REFERENCE_MAP
from warehouse.mapfile import load_map

pytestmark = pytest.mark.timeout(120)

AGV = AgvId("loadmaster", "solo")
BASE = "uagv/v2/loadmaster/solo"


class Master:
    """The test's side of the broker: publishes to the agent, keeps what it says."""

    def __init__(self, client: aiomqtt.Client, schema: Callable[[str, str], Any]) -> None:
        self.client = client
        self.schema = schema
        self.states: list[dict[str, Any]] = []
        self.connection: str | None = None
        self.invalid: list[str] = []
        self.validators: dict[str, Any] = {}
        self._new = asyncio.Event()
        self._headers = 0

    async def pump(self) -> None:
        async for message in self.client.messages:
            assert isinstance(message.payload, bytes)
            subtopic = str(message.topic).rsplit("/", 1)[-1]
            data = json.loads(message.payload)
            if subtopic not in self.validators:
                version = "2.1.0" if subtopic == "factsheet" else "2.0.0"
                self.validators[subtopic] = self.schema(version, subtopic)
            self.invalid += [e.message for e in self.validators[subtopic].iter_errors(data)]
            if subtopic == "state":
                self.states.append(data)
            elif subtopic == "connection":
                self.connection = data["connectionState"]
            self._new.set()

    async def send(self, subtopic: str, payload: bytes) -> None:
        await self.client.publish(f"{BASE}/{subtopic}", payload)

    async def until(self, check: Callable[[dict[str, Any]], bool], timeout_s: float = 30) -> dict:
        async with asyncio.timeout(timeout_s):
            while True:
                if self.states and check(self.states[-1]):
                    return self.states[-1]
                self._new.clear()
                await self._new.wait()


@pytest.fixture
async def master(broker, schema) -> AsyncIterator[Master]:
    async with aiomqtt.Client("127.0.0.1", broker.port) as client:
        for subtopic in ("state", "connection", "factsheet"):
            await client.subscribe(f"{BASE}/{subtopic}", qos=1)
        master = Master(client, schema)
        pump = asyncio.create_task(master.pump())
        agent = subprocess.Popen(
            [sys.executable, "-m", "loadmaster", "agent", "--protocol", "vda5050"]
            + ["--mqtt", f"127.0.0.1:{broker.port}", "--id", "solo", "--dock", "Dock-1"]
            + ["--map", str(REFERENCE_MAP), "--speed", "20"],
            stderr=subprocess.PIPE,
        )
        try:
            await master.until(lambda s: s["lastNodeId"] == "Dock-1")
            yield master
        finally:
            agent.terminate()
            agent.wait(10)
            assert agent.stderr is not None
            log = agent.stderr.read().decode()
            agent.stderr.close()
            pump.cancel()
        assert agent.returncode == 0, log
        assert "Traceback" not in log, log


def _two_grants() -> tuple[OrderBook, list[Any]]:
    """What the supervisor sends to take a vehicle out of Dock-1 and across the next node."""
    warehouse = load_map(REFERENCE_MAP).warehouse
    book = OrderBook("solo", AGV, Layout(warehouse), "Dock-1", map_id=REFERENCE_MAP.stem)
    access = warehouse.access_lane("Dock-1")
    n = access.other_end("Dock-1")
    lane = next(
        lane
        for lane in warehouse.lanes.values()
        if n in (lane.a, lane.b) and lane.id != access.id and lane.drivable_from(n)
    )
    m = lane.other_end(n)
    depart = book.command(cmd.Proceed("solo", "depart", "Dock-1", access.id, n), (n, m))
    cross = book.command(cmd.Proceed("solo", "cross", n, lane.id, m), (m,))
    return book, [*depart, *cross]


async def test_malformed_orders_become_errors_in_the_state_and_the_agent_goes_on(master) -> None:
    for payload in (b"{not json", b'{"orderId": 1}', b"\x00\xff"):
        await master.send("order", payload)
        state = await master.until(lambda s: s["errors"] != [])
        assert state["errors"][-1]["errorType"] == "validationError"
    await master.send("instantActions", b"[1, 2]")
    state = await master.until(lambda s: len(s["errors"]) == 4)
    _, (first, _) = _two_grants()
    await master.send("order", encode(stamped(first, 1, _now())))
    state = await master.until(lambda s: s["orderId"] == first.order_id)
    assert state["errors"] == []
    assert master.invalid == []


async def test_an_update_after_the_agent_stopped_at_the_base_end_drives_it_on(master) -> None:
    _, (first, second) = _two_grants()
    await master.send("order", encode(stamped(first, 1, _now())))
    end = _base_end(first)
    state = await master.until(lambda s: s["lastNodeId"] == end and not s["driving"])
    assert state["orderUpdateId"] == 0
    await asyncio.sleep(0.5)  # ten simulated seconds standing at the end of the base
    await master.send("order", encode(stamped(second, 2, _now())))
    state = await master.until(lambda s: s["lastNodeId"] == _base_end(second))
    assert state["orderUpdateId"] == 1 and state["errors"] == []
    await master.send("order", encode(stamped(first, 3, _now())))  # stale: update 0 again
    state = await master.until(lambda s: s["errors"] != [])
    assert state["errors"][0]["errorType"] == "orderUpdateError"
    assert state["orderUpdateId"] == 1
    assert master.invalid == []
    assert master.connection == "ONLINE"


def _now() -> datetime:
    return datetime.now(UTC)


def _base_end(order: Order) -> str:
    return [n.node_id for n in order.nodes if n.released][-1]
