"""The MQTT shell against a real mosquitto: what it hears, what it sends, and reconnecting."""

from __future__ import annotations

import asyncio
import json
from typing import TypeVar

import aiomqtt
import pytest

from protocol.vda5050 import AgvId, InstantActions, Topic
from server.vda5050.mqtt import MqttLink

AGV = AgvId("acme", "001")
T = TypeVar("T")


async def _next(queue: asyncio.Queue[T], timeout_s: float = 5.0) -> T:
    return await asyncio.wait_for(queue.get(), timeout_s)


async def test_link_hears_every_vehicle_topic_and_sends_stamped_instant_actions(broker):
    heard: asyncio.Queue[tuple[Topic, bytes]] = asyncio.Queue()
    async with (
        MqttLink("127.0.0.1", broker.port, lambda t, p: heard.put_nowait((t, p))) as link,
        aiomqtt.Client("127.0.0.1", broker.port) as vehicle,
    ):
        await vehicle.subscribe("uagv/v2/acme/001/instantActions")
        for subtopic in ("state", "connection", "factsheet", "visualization"):
            await vehicle.publish(f"uagv/v2/acme/001/{subtopic}", b"{}")
            topic, payload = await _next(heard)
            assert (topic, payload) == (Topic("uagv", AGV, subtopic), b"{}")
        message = InstantActions(manufacturer="acme", serial_number="001", actions=())
        await link.publish(message)
        await link.publish(message)
        received = []
        async with asyncio.timeout(5):
            async for m in vehicle.messages:
                received.append(json.loads(m.payload))
                if len(received) == 2:
                    break
        assert [r["headerId"] for r in received] == [0, 1]
        assert received[0]["timestamp"].endswith("Z")


async def test_link_ignores_other_interfaces_and_reports_unusable_topics(broker):
    heard: asyncio.Queue[tuple[Topic, bytes]] = asyncio.Queue()
    bad: asyncio.Queue[tuple[str, str]] = asyncio.Queue()
    link = MqttLink(
        "127.0.0.1",
        broker.port,
        lambda t, p: heard.put_nowait((t, p)),
        interface="hall7",
        on_unreadable=lambda t, r: bad.put_nowait((t, r)),
    )
    async with link, aiomqtt.Client("127.0.0.1", broker.port) as vehicle:
        await vehicle.publish("uagv/v2/acme/001/state", b"{}")
        await vehicle.publish("hall7/v2//001/state", b"{}")
        name, reason = await _next(bad)
        assert name == "hall7/v2//001/state" and "topic level" in reason
        await vehicle.publish("hall7/v2/acme/001/state", b"{}")
        topic, _ = await _next(heard)
        assert topic == Topic("hall7", AGV, "state")


async def test_link_connects_again_after_the_broker_restarts(broker):
    heard: asyncio.Queue[tuple[Topic, bytes]] = asyncio.Queue()
    async with MqttLink(
        "127.0.0.1", broker.port, lambda t, p: heard.put_nowait((t, p)), retry_s=0.1
    ) as link:
        broker.stop()
        async with asyncio.timeout(5):
            while link.connected:
                await asyncio.sleep(0.05)
        with pytest.raises(aiomqtt.MqttError):
            await link.publish(InstantActions(manufacturer="acme", serial_number="001", actions=()))
        broker.start()
        async with asyncio.timeout(10):
            while not link.connected:
                await asyncio.sleep(0.05)
        async with aiomqtt.Client("127.0.0.1", broker.port) as vehicle:
            await vehicle.publish("uagv/v2/acme/001/state", b"{}")
            topic, _ = await _next(heard)
            assert topic.subtopic == "state"


async def test_link_without_a_broker_fails_at_once():
    with pytest.raises(aiomqtt.MqttError):
        async with MqttLink("127.0.0.1", 1, lambda t, p: None):
            pass
