"""Two independent VDA 5050 vehicles under the supervisor's scheduler, over one MQTT link:
messages routed to each vehicle's tracker by topic, each vehicle's outputs to its book."""

from __future__ import annotations

import asyncio
from dataclasses import dataclass

from protocol.vda5050 import AgvId, Topic
from server.core import commands as cmd
from server.core import events as ev
from server.core.config import SupervisorConfig
from server.core.supervisor import Supervisor
from server.vda5050 import Fault, OrderBook, StateTracker, Unreadable
from server.vda5050.mqtt import MqttLink
from warehouse.orders.missions import plan_missions
from warehouse.orders.model import Stop, TruckOrder


@dataclass
class Vehicle:
    id: str
    dock: str
    agv: AgvId
    book: OrderBook
    tracker: StateTracker


async def test_two_virtual_agvs_deliver_two_pallets_sharing_lanes_safely(
    broker, start_agv, layout, warehouse
):
    fleet = {}
    for number, dock in ((1, "Dock-1"), (2, "Dock-2")):
        agv = AgvId("acme", f"00{number}")
        book = OrderBook(f"agv{number}", agv, layout, dock, map_id="hall", order_prefix="run1")
        fleet[agv] = Vehicle(f"agv{number}", dock, agv, book, StateTracker(book))
        start_agv(agv, dock)
    by_id = {v.id: v for v in fleet.values()}
    supervisor = Supervisor(warehouse, SupervisorConfig(pallet_respawn_s=0.5))
    inbox: asyncio.Queue[tuple[Topic, bytes]] = asyncio.Queue()
    loop = asyncio.get_running_loop()
    start = loop.time()
    notices: list[cmd.Output] = []

    async def run(outputs: list[cmd.Output]) -> None:
        notices.extend(outputs)
        for output in outputs:
            vehicle = by_id.get(getattr(output, "vehicle", ""))
            if vehicle is not None:
                route = supervisor.route_of(vehicle.id)
                for message in vehicle.book.command(output, route):
                    await link.publish(message)

    def done() -> bool:
        return sum(isinstance(n, cmd.Parked) for n in notices) == 2 and any(
            isinstance(n, cmd.OrderCompleted) for n in notices
        )

    order = TruckOrder(id="T1", truck="Truck-1", stops=[Stop(pallets={"P": 2})])
    groups = tuple(tuple(g) for g in plan_missions(order, "T1", warehouse))
    async with MqttLink("127.0.0.1", broker.port, lambda t, p: inbox.put_nowait((t, p))) as link:
        for vehicle in fleet.values():
            await run(supervisor.handle(ev.VehicleRegistered(0.0, vehicle.id, vehicle.dock)))
        await run(supervisor.handle(ev.OrderAdded(0.0, "T1", groups)))
        async with asyncio.timeout(120):
            while not done():
                try:
                    topic, payload = await asyncio.wait_for(inbox.get(), 0.1)
                except TimeoutError:
                    topic, payload = None, b""
                now = loop.time() - start
                deadline = supervisor.next_deadline()
                if deadline is not None and deadline <= now:
                    await run(supervisor.handle(ev.Tick(now)))
                if topic is None:
                    continue
                vehicle = fleet[topic.agv]
                for event in vehicle.tracker.receive(topic.subtopic, payload, now):
                    assert not isinstance(event, Fault | Unreadable), event
                    await run(supervisor.handle(event))

    delivered = [n for n in notices if isinstance(n, cmd.Delivered)]
    assert sorted(d.mission for d in delivered) == ["T1/s1/P/1", "T1/s1/P/2"]
    assert {d.vehicle for d in delivered} == {"agv1", "agv2"}
    assert any(isinstance(n, cmd.Hold) for n in notices), "one waited for the other"
