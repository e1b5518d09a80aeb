"""The round trip against an independent vehicle: vda-5050-lib's virtual AGV under node,
driven over a real mosquitto by orders our order book built, its states read by our tracker."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import pytest

from protocol.vda5050 import Outgoing, Topic, encode
from server.core import commands as cmd
from server.core import events as ev
from server.core.events import Arrived, Cleared, InFront, Lifted
from server.core.supervisor import Supervisor
from server.vda5050 import Fault, StateTracker, Unreadable
from server.vda5050.mqtt import MqttLink
from warehouse.orders.missions import plan_missions
from warehouse.orders.model import Stop, TruckOrder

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
    exchange: list[str] = []  # the messages both ways, for protocol/VDA5050.md
    states: list[dict[str, object]] = []
    events: list[object] = []

    def note(direction: str, subtopic: str, payload: bytes) -> None:
        exchange.append(json.dumps({direction: subtopic, "message": json.loads(payload)}))

    async def send(message: Outgoing) -> None:
        await link.publish(message)
        note("sent", "order", encode(message))

    try:
        async with MqttLink(
            "127.0.0.1", broker.port, lambda t, p: inbox.put_nowait((t, p))
        ) as link:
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
    finally:
        (tmp_path / "exchange.jsonl").write_text("\n".join(exchange) + "\n")

    assert events == EXPECTED
    validator = schema("2.0.0", "state")
    for state in states:
        assert [e.message for e in validator.iter_errors(state)] == [], state["headerId"]
    final = states[-1]
    assert (final["lastNodeId"], final["lastNodeSequenceId"]) == ("Loading-A", 24)
    assert final["loads"], "the virtual AGV reports the pallet it picked"
    assert tracker.skipped == 0


async def test_the_supervisor_core_runs_a_whole_mission_with_the_virtual_agv(
    broker, start_agv, book, warehouse
):
    """The wiring the live service needs, in a loop: core outputs into the order book, the
    vehicle's messages through the tracker into the core, until the pallet is delivered and
    the vehicle parked in its dock."""
    start_agv(AGV, "Dock-1", time_lapse=10.0)
    supervisor = Supervisor(warehouse)
    tracker = StateTracker(book)
    inbox: asyncio.Queue[tuple[Topic, bytes]] = asyncio.Queue()
    loop = asyncio.get_running_loop()
    start = loop.time()
    notices: list[object] = []
    events: list[object] = []

    async def run(outputs: list[cmd.Output]) -> None:
        route = supervisor.route_of("agv1")
        for output in outputs:
            notices.append(output)
            for message in book.command(output, route):
                await link.publish(message)

    order = TruckOrder(id="T1", truck="Truck-1", stops=[Stop(pallets={"P": 1})])
    groups = tuple(tuple(g) for g in plan_missions(order, "T1", warehouse))
    async with MqttLink("127.0.0.1", broker.port, lambda t, p: inbox.put_nowait((t, p))) as link:
        await run(supervisor.handle(ev.VehicleRegistered(0.0, "agv1", "Dock-1")))
        await run(supervisor.handle(ev.OrderAdded(0.0, "T1", groups)))
        try:
            async with asyncio.timeout(90):
                while not any(isinstance(n, cmd.Parked) for n in notices):
                    topic, payload = await inbox.get()
                    for event in tracker.receive(topic.subtopic, payload, loop.time() - start):
                        assert not isinstance(event, Fault | Unreadable), event
                        events.append(event)
                        await run(supervisor.handle(event))
        except TimeoutError:
            pytest.fail(f"stalled: {_stall(events, notices, tracker)}")

    delivered = [n for n in notices if isinstance(n, cmd.Delivered)]
    assert [(d.mission, d.in_order) for d in delivered] == [("T1/s1/P/1", True)]
    assert any(isinstance(n, cmd.OrderCompleted) for n in notices)
    kinds = [type(e).__name__ for e in events]
    assert kinds.count("Lifted") == kinds.count("Dropped") == 1
    arrivals = [e.station for e in events if isinstance(e, Arrived)]
    assert arrivals == ["Loading-A", "Truck-1", "Dock-1"]
    assert book.order_ids == {"run1-1", "run1-2"}


def _stall(events: list[object], notices: list[object], tracker: StateTracker) -> str:
    state = tracker.state
    last = (
        "no state"
        if state is None
        else (
            f"{state.order_id}/{state.order_update_id} at {state.last_node_id}"
            f"/{state.last_node_sequence_id} driving={state.driving} "
            f"waiting={[(n.node_id, n.sequence_id) for n in state.node_states][:4]} "
            f"actions={[(a.action_type, a.action_status) for a in state.action_states]} "
            f"errors={[e.error_description for e in state.errors]}"
        )
    )
    return f"events={events[-6:]} notices={notices[-6:]} last state: {last}"
