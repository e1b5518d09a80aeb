"""The round trip against an independent vehicle: vda-5050-lib's virtual AGV under node,
driven over a real mosquitto by orders our order book built, its states read by our tracker."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

from protocol.vda5050 import Outgoing, Topic, encode
from server.core import commands as cmd
from server.core.events import Arrived, Cleared, InFront, Lifted
from server.vda5050 import Fault, StateTracker, Unreadable
from server.vda5050.mqtt import MqttLink

from .conftest import AGV  # noqa: TID252

ROUTE = ("n1", "n2", "Loading-A", "n2", "n1", "Dock-1")
NEXT = {
    # the grant the core would make when the vehicle asks in front of a node
    "n1": (cmd.Proceed("agv1", "cross", "n1", "L1", "n2"), ROUTE[1:]),
    "n2": (cmd.Proceed("agv1", "cross", "n2", "L2", "Loading-A"), ROUTE[2:]),
    "Loading-A": (cmd.Proceed("agv1", "enter", "Loading-A", None, "Loading-A"), ROUTE[2:]),
}
EXPECTED = [
    Cleared(0, "agv1", "Dock-1"),
    InFront(0, "agv1", "n1"),
    Cleared(0, "agv1", "n1"),
    InFront(0, "agv1", "n2"),
    Cleared(0, "agv1", "n2"),
    InFront(0, "agv1", "Loading-A"),
    Arrived(0, "agv1", "Loading-A"),
    Lifted(0, "agv1"),
]


async def test_virtual_agv_drives_our_orders_and_its_states_become_core_events(
    broker, start_agv, book, schema, tmp_path: Path
):
    start_agv(AGV, "Dock-1", time_lapse=10.0)
    tracker = StateTracker(book)
    inbox: asyncio.Queue[tuple[Topic, bytes]] = asyncio.Queue()
    exchange = (tmp_path / "exchange.jsonl").open("w")
    states: list[dict[str, object]] = []
    events: list[object] = []

    def note(direction: str, subtopic: str, payload: bytes) -> None:
        exchange.write(json.dumps({direction: subtopic, "message": json.loads(payload)}) + "\n")

    async def send(message: Outgoing) -> None:
        await link.publish(message)
        note("sent", "order", encode(message))

    async with MqttLink("127.0.0.1", broker.port, lambda t, p: inbox.put_nowait((t, p))) as link:
        await send(book.grant(cmd.Proceed("agv1", "depart", "Dock-1", "L0", "n1"), ROUTE))
        async with asyncio.timeout(60):
            while not events or not isinstance(events[-1], Lifted):
                topic, payload = await inbox.get()
                assert topic.agv == AGV
                note("received", topic.subtopic, payload)
                if topic.subtopic == "state":
                    states.append(json.loads(payload))
                for event in tracker.receive(topic.subtopic, payload, 0):
                    assert not isinstance(event, Fault | Unreadable), event
                    events.append(event)
                    if isinstance(event, InFront):
                        await send(book.grant(*NEXT[event.node]))
                    elif isinstance(event, Arrived):
                        (lift,) = book.command(cmd.Lift("agv1", "Loading-A"), ROUTE[2:])
                        await send(lift)
    exchange.close()

    assert events == EXPECTED
    validator = schema("2.0.0", "state")
    for state in states:
        assert [e.message for e in validator.iter_errors(state)] == [], state["headerId"]
    final = states[-1]
    assert (final["lastNodeId"], final["lastNodeSequenceId"]) == ("Loading-A", 24)
    assert final["loads"], "the virtual AGV reports the pallet it picked"
    assert tracker.skipped == 0
