"""Our pymunk agents as VDA 5050 vehicles, whole stack on loopback: a mosquitto of the stack's
own, a real `loadmaster serve --mqtt` and `loadmaster agent --protocol vda5050` processes.

What the vehicles did is read from their own `state` messages (subscribed to on the broker),
not from the supervisor; every message they send is checked against the official schemas.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import math
import signal
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass, field
from typing import Any

import aiomqtt
import httpx
import pytest
from jsonschema import Draft202012Validator

from loadmaster.broker import BrokerMissing, program
from loadmaster.demo import LiveStack, follow, live_stack, post_orders
from warehouse.agv import AGV
from warehouse.mapfile import load_map
from warehousim.runner import scenario_files

SPEED = 20.0

pytestmark = pytest.mark.timeout(240)


@pytest.fixture(autouse=True)
def _needs_mosquitto() -> None:
    try:
        program()
    except BrokerMissing as missing:
        pytest.skip(str(missing))


@dataclass
class Heard:
    """Every message the vehicles published, in order, each checked against its schema."""

    schema: Callable[[str, str], Draft202012Validator]
    states: list[tuple[str, dict[str, Any]]] = field(default_factory=list)
    connections: dict[str, str] = field(default_factory=dict)
    factsheets: set[str] = field(default_factory=set)
    invalid: list[str] = field(default_factory=list)

    validators: dict[str, Draft202012Validator] = field(default_factory=dict)

    def take(self, topic: str, payload: bytes) -> None:
        serial, subtopic = topic.split("/")[3:5]
        message = json.loads(payload)
        if subtopic not in self.validators:
            version = "2.1.0" if subtopic == "factsheet" else "2.0.0"
            self.validators[subtopic] = self.schema(version, subtopic)
        for error in self.validators[subtopic].iter_errors(message):
            self.invalid.append(f"{serial} {subtopic}: {error.message}")
        if subtopic == "state":
            self.states.append((serial, message))
        elif subtopic == "connection":
            self.connections[serial] = message["connectionState"]
        elif subtopic == "factsheet":
            self.factsheets.add(serial)


@contextlib.asynccontextmanager
async def listening(stack: LiveStack, heard: Heard) -> AsyncIterator[None]:
    assert stack.broker is not None
    async with aiomqtt.Client("127.0.0.1", stack.broker.port) as client:
        for subtopic in ("state", "connection", "factsheet"):
            await client.subscribe(f"uagv/v2/loadmaster/+/{subtopic}", qos=1)

        async def pump() -> None:
            async for message in client.messages:
                assert isinstance(message.payload, bytes)
                heard.take(str(message.topic), message.payload)

        task = asyncio.create_task(pump())
        try:
            yield
            await asyncio.sleep(0.5)  # what the vehicles sent last is on its way
        finally:
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await task


def _graph_nodes() -> dict[str, tuple[float, float]]:
    warehouse = load_map(scenario_files("s1")[0]).warehouse
    return {n.id: (n.x, n.y) for n in warehouse.nodes.values()}


def _shared_nodes(states: list[tuple[str, dict[str, Any]]]) -> list[str]:
    """Graph nodes two vehicles stood on at once, by their latest reported positions."""
    nodes = _graph_nodes()
    latest: dict[str, tuple[float, float]] = {}
    shared = []
    for serial, state in states:
        position = state["agvPosition"]
        latest[serial] = (position["x"], position["y"])
        for node, (x, y) in nodes.items():
            near = [
                s for s, (px, py) in latest.items() if math.hypot(px - x, py - y) < AGV.length_m / 2
            ]
            if len(near) > 1:
                shared.append(f"{node}: {near}")
    return shared


async def test_two_pymunk_vda_agents_deliver_a_truck_in_loading_order_never_sharing_a_node(
    schema,
) -> None:
    heard = Heard(schema)
    with live_stack("s1", SPEED, vehicles="vda5050", fleet=2) as stack:
        async with listening(stack, heard):
            truck = stack.order_paths[:1]  # S1's T1: six pallets for Truck-1
            posted = post_orders(stack.service, truck)
            status = await asyncio.to_thread(follow, stack, posted)
            async with httpx.AsyncClient(base_url=stack.service.url) as client:
                order = (await client.get("/orders/S1-T1")).json()
                vehicles = (await client.get("/vehicles")).json()
    assert status["pallets_delivered"] == status["pallets_ordered"] == 6
    assert status["order_violations"] == 0 and not status["deadlock"]
    assert {v["id"] for v in vehicles} == {"loadmaster-agv-1", "loadmaster-agv-2"}
    assert all(v["connected"] for v in vehicles)
    dropped = []  # (vehicle, load) at each drop FINISHED, from the vehicles' own states
    carrying: dict[str, str] = {}
    finished: set[str] = set()
    for serial, state in heard.states:
        if state["loads"]:
            carrying[serial] = state["loads"][0]["loadId"]
        for action in state["actionStates"]:
            key = action["actionId"]
            done = action["actionType"] == "drop" and action["actionStatus"] == "FINISHED"
            if done and key not in finished:
                finished.add(key)
                dropped.append(carrying[serial])
    assert dropped == [p["pallet"] for p in order["loaded"]]
    assert sorted(dropped) == ["A", "A", "B", "B", "B", "C"]
    assert _shared_nodes(heard.states) == []
    assert heard.invalid == []
    assert heard.factsheets == {"agv-1", "agv-2"}


async def test_an_agent_killed_with_sigkill_is_lost_by_its_last_will_and_keeps_its_lane(
    schema,
) -> None:
    """...and once lost for lost_reassign_s (60 simulated s) its mission goes back to the pool:
    handed to the other vehicle if its pallet was not yet lifted, else counted lost."""
    heard = Heard(schema)
    with live_stack("s1", SPEED, vehicles="vda5050", fleet=2) as stack:
        async with listening(stack, heard), httpx.AsyncClient(base_url=stack.service.url) as http:
            post_orders(stack.service, stack.order_paths[:1])
            await _on_a_lane(http, "loadmaster-agv-1")
            stack.children.process("agv-1").send_signal(signal.SIGKILL)
            async with asyncio.timeout(10):
                while heard.connections.get("agv-1") != "CONNECTIONBROKEN":
                    await asyncio.sleep(0.05)
            dead = await _vehicle(http, "loadmaster-agv-1")
            await asyncio.sleep(2.0)  # 40 simulated seconds
            after = await _vehicle(http, "loadmaster-agv-1")
            other = await _vehicle(http, "loadmaster-agv-2")
            async with asyncio.timeout(20):  # 60 simulated s are 3 s at SPEED 20
                while True:
                    metrics = (await http.get("/status")).json()
                    if metrics["missions_handed_over"] + metrics["pallets_lost"] >= 1:
                        break
                    await asyncio.sleep(0.1)
    assert dead["lost"] is after["lost"] is True
    assert "OnLane" in after["position"] and after["position"] == dead["position"]
    assert after["released"] and after["released"] == dead["released"]
    assert not set(after["released"]) & set(other["released"])
    assert heard.invalid == []


async def _vehicle(http: httpx.AsyncClient, vehicle: str) -> dict[str, Any]:
    vehicles = (await http.get("/vehicles")).json()
    return next(v for v in vehicles if v["id"] == vehicle)


async def _on_a_lane(http: httpx.AsyncClient, vehicle: str) -> dict[str, Any]:
    """The vehicle's record once it drives on a lane it holds."""
    async with asyncio.timeout(60):
        while True:
            record = await _vehicle(http, vehicle)
            if "OnLane" in (record["position"] or {}) and record["released"]:
                return record
            await asyncio.sleep(0.05)


async def test_a_mixed_fleet_of_goto_and_vda5050_agents_shares_the_lanes_without_touching() -> None:
    """Four agents in S1's docks, every second one over MQTT, one fleet on shared lanes. (This
    run need not put a GoTo follower right behind a VDA 5050 leader; that rule, the follower
    going by its leader's reported pose, is tested in tests/server/test_releases.py.)"""
    with live_stack("s1", SPEED, vehicles="mixed", fleet=4) as stack:
        posted = post_orders(stack.service, stack.order_paths)
        status = await asyncio.to_thread(follow, stack, posted)
        async with httpx.AsyncClient(base_url=stack.service.url) as client:
            vehicles = (await client.get("/vehicles")).json()
    assert {v["id"] for v in vehicles} == {
        "agv-1",
        "loadmaster-agv-2",
        "agv-3",
        "loadmaster-agv-4",
    }
    assert status["pallets_delivered"] == status["pallets_ordered"] == 12
    assert status["order_violations"] == 0 and not status["deadlock"]
    assert status["footprint_overlaps"] == 0 and status["lane_violations"] == 0


async def test_an_agent_silent_past_lost_after_s_is_back_when_it_speaks_and_the_truck_loads(
    schema,
) -> None:
    """SIGSTOP an agent on a lane for longer than the 5 s of silence that make it lost, then
    SIGCONT: its next state brings it back (before, it stayed lost and the fleet stalled)."""
    with live_stack("s1", SPEED, vehicles="vda5050", fleet=2) as stack:
        async with httpx.AsyncClient(base_url=stack.service.url) as http:
            posted = post_orders(stack.service, stack.order_paths[:1])
            await _on_a_lane(http, "loadmaster-agv-1")
            agent = stack.children.process("agv-1")
            agent.send_signal(signal.SIGSTOP)
            try:
                async with asyncio.timeout(20):
                    while not (await _vehicle(http, "loadmaster-agv-1"))["lost"]:
                        await asyncio.sleep(0.1)
            finally:
                agent.send_signal(signal.SIGCONT)
            async with asyncio.timeout(20):
                while (await _vehicle(http, "loadmaster-agv-1"))["lost"]:
                    await asyncio.sleep(0.1)
            status = await asyncio.to_thread(follow, stack, posted)
    assert status["pallets_delivered"] == status["pallets_ordered"] == 6
    assert status["order_violations"] == 0 and not status["deadlock"]
    assert status["footprint_overlaps"] == 0
