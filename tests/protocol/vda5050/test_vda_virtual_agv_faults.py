"""The virtual AGV when things go wrong: a cancelled order, a rejected order, a vehicle that
dies without a word."""

from __future__ import annotations

import asyncio
from collections.abc import Callable

from protocol.vda5050 import AgvId, State, Topic
from server.core import commands as cmd
from server.core.events import Cleared, InFront, VehicleLost
from server.vda5050 import Fault, OrderBook, StateTracker, Unreadable
from server.vda5050.mqtt import MqttLink
from server.vda5050.tracker import Output

from .conftest import AGV  # noqa: TID252

ROUTE = ("n1", "n2", "Loading-A")


class Listener:
    """The tracker fed from the link; `until` reads on until a condition holds."""

    def __init__(self, tracker: StateTracker) -> None:
        self.tracker = tracker
        self.inbox: asyncio.Queue[tuple[Topic, bytes]] = asyncio.Queue()
        self.outputs: list[Output] = []

    def on_message(self, topic: Topic, payload: bytes) -> None:
        self.inbox.put_nowait((topic, payload))

    async def until(self, done: Callable[[], bool], timeout_s: float = 30.0) -> None:
        async with asyncio.timeout(timeout_s):
            while not done():
                topic, payload = await self.inbox.get()
                self.outputs += self.tracker.receive(topic.subtopic, payload, 0.0)

    def state(self) -> State:
        assert self.tracker.state is not None
        return self.tracker.state


async def test_cancel_while_waiting_at_the_base_end_and_go_on_with_a_new_order(
    broker, start_agv, book
):
    start_agv(AGV, "Dock-1")
    listener = Listener(StateTracker(book))
    link = MqttLink("127.0.0.1", broker.port, listener.on_message, instant_actions_alias=True)
    async with link:
        await link.publish(book.grant(cmd.Proceed("agv1", "depart", "Dock-1", "L0", "n1"), ROUTE))

        def waiting_at_stop() -> bool:
            state = listener.tracker.state
            return state is not None and state.last_node_sequence_id == 6 and not state.driving

        await listener.until(waiting_at_stop)
        cancel = book.cancel()
        await link.publish(cancel)
        cancel_id = cancel.actions[0].action_id

        def cancelled() -> bool:
            state = listener.state()
            finished = [a for a in state.action_states if a.action_id == cancel_id]
            return bool(finished) and finished[0].action_status == "FINISHED"

        await listener.until(cancelled)
        assert listener.state().node_states == ()
        order = book.grant(cmd.Proceed("agv1", "cross", "n1", "L1", "n2"), ROUTE[1:])
        assert (order.order_id, order.nodes[0].node_id) == ("run1-2", "L0>n1:stop")
        await link.publish(order)
        await listener.until(lambda: InFront(0.0, "agv1", "n2") in listener.outputs)
    assert listener.outputs == [
        Cleared(0.0, "agv1", "Dock-1"),
        InFront(0.0, "agv1", "n1"),
        Cleared(0.0, "agv1", "n1"),
        InFront(0.0, "agv1", "n2"),
    ]


async def test_an_order_the_vehicle_rejects_is_a_fault_with_its_reason(broker, start_agv, layout):
    start_agv(AGV, "Dock-1")
    # the supervisor believes the vehicle stands at n2: the vehicle disagrees
    book = OrderBook("agv1", AGV, layout, "Loading-A", map_id="hall")
    listener = Listener(StateTracker(book))
    async with MqttLink("127.0.0.1", broker.port, listener.on_message) as link:
        depart = cmd.Proceed("agv1", "depart", "Loading-A", "L2", "n2")
        await link.publish(book.grant(depart, ("n2",)))
        await listener.until(lambda: any(isinstance(o, Fault) for o in listener.outputs))
    (fault,) = [o for o in listener.outputs if isinstance(o, Fault)]
    assert "first node of new order not within deviation range" in fault.reason
    assert "nodeId=Loading-A" in fault.reason


async def test_a_vehicle_killed_without_a_word_is_lost_by_its_last_will(broker, start_agv, book):
    vehicle = start_agv(AgvId("acme", "001"), "Dock-1")
    listener = Listener(StateTracker(book))
    async with MqttLink("127.0.0.1", broker.port, listener.on_message):
        await listener.until(lambda: listener.tracker.online is True)
        vehicle.process.kill()
        await listener.until(lambda: VehicleLost(0.0, "agv1") in listener.outputs, 10.0)
    assert not any(isinstance(o, Unreadable) for o in listener.outputs)
