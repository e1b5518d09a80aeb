"""The VDA 5050 adapter: vehicles that take orders over MQTT join the same fleet.

Vehicles are found from their messages under the interface name (`uagv/v2/<manufacturer>/
<serial>/...`): the first `state` with a position gives a new vehicle (id `<manufacturer>-
<serial>`) the free dock nearest to where it stands, and it joins the core there. Each grant
becomes an order update (`server.vda5050.OrderBook`), each state message the core events it
means (`server.vda5050.StateTracker`); the broker's last will (`connection` CONNECTIONBROKEN)
makes a vehicle lost, and it keeps its lanes. See protocol/VDA5050.md.

A vehicle follows the one ahead of it on a lane through the waypoints the order releases: up
to its slot (one slot behind the lane's stop per vehicle ahead), but never further than a slot
behind where the vehicle ahead was last seen, as the GoTo releases do; each pose of the vehicles
ahead, and each of them leaving the lane, moves it up. The vehicle itself knows nothing of the
others, so the order is all that keeps it off the one in front. After a supervisor restart a vehicle
resumes only where the order book can start again, at a station; one found on a lane is held
as misplaced (it keeps its lanes, nothing is granted to it).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import math
import time
from typing import TYPE_CHECKING

import aiomqtt

from protocol import Pose
from protocol.vda5050 import AgvId, DecodeError, Topic, decode
from protocol.vda5050.messages import Connection, State
from server.core import commands as cmd
from server.core import events as ev
from server.core.motion.convoy import follow_limit, release_target
from server.core.motion.legs import EPS, LaneGeometry
from server.core.scheduling.fleet_state import AtStation, OnLane
from server.docks import DockRefused
from server.liveness import Liveness
from server.recorder import Note
from server.releases import FOLLOW_STEP_M, Foreign, HeldLane
from server.vda5050 import Fault, Layout, OrderBook, StateTracker, Unreadable
from server.vda5050.mqtt import MqttLink, Outgoing

if TYPE_CHECKING:
    from server.runtime import Service

log = logging.getLogger(__name__)

AT_DOCK_M = 1.0
"""A vehicle that appears further than this from every free dock is not given one."""


class VdaVehicles:
    name = "vda5050"

    def __init__(self, service: Service) -> None:
        settings = service.settings
        if settings.mqtt is None:
            raise ValueError("the vda5050 adapter needs an MQTT broker (--mqtt HOST:PORT)")
        self._service = service
        self._broker = settings.mqtt
        self._interface = settings.vda_interface
        self._map_id = settings.map_id or service.map_name
        self._layout = Layout(service.warehouse, service.agv)
        self._run = f"{int(time.time())}"  # order ids must be new to a vehicle on every run
        self.books: dict[str, OrderBook] = {}
        self.trackers: dict[AgvId, StateTracker] = {}
        self._ahead: dict[str, int] = {}  # vehicle -> vehicles ahead on the lane it was sent
        self.liveness = Liveness(settings.live.lost_after_s)
        # the last `connection` of a vehicle not known yet: it comes before its first state
        self._early: dict[AgvId, bytes] = {}
        self._outbox: asyncio.Queue[Outgoing] = asyncio.Queue()
        self._stack = contextlib.AsyncExitStack()
        self._link: MqttLink | None = None
        self._writer: asyncio.Task[None] | None = None

    # --- lifecycle -------------------------------------------------------------------------
    async def start(self) -> None:
        host, port = self._broker
        link = MqttLink(
            host,
            port,
            self._received,
            interface=self._interface,
            on_unreadable=self._unreadable_topic,
            instant_actions_alias=True,
        )
        self._link = await self._stack.enter_async_context(link)
        self._writer = asyncio.create_task(self._write(), name="vda5050-writer")

    async def stop(self) -> None:
        if self._writer is not None:
            self._writer.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await self._writer
        await self._stack.aclose()

    async def _write(self) -> None:
        """Publish in the order the core decided, waiting out a broker that is away."""
        while True:
            message = await self._outbox.get()
            while True:
                try:
                    assert self._link is not None
                    await self._link.publish(message)
                    break
                except aiomqtt.MqttError as error:  # the broker is away: try again
                    self._service.recorder.note(
                        Note.PROTOCOL_ERROR,
                        self._service.now(),
                        vehicle=message.serial_number,
                        code="mqtt",
                        detail=f"cannot publish yet: {error}",
                    )
                    await asyncio.sleep(1.0)

    # --- the adapter interface -------------------------------------------------------------
    def owns(self, vehicle: str) -> bool:
        return vehicle in self.books

    def is_linked(self, vehicle: str) -> bool:
        book = self.books.get(vehicle)
        return book is not None and bool(self.trackers[book.agv].online)

    @property
    def linked_count(self) -> int:
        return sum(1 for t in self.trackers.values() if t.online)

    @property
    def known(self) -> set[str]:
        return set(self.books)

    @property
    def wall_contacts(self) -> int:
        return 0  # a VDA 5050 state reports no contacts

    def execute(self, output: cmd.Output) -> None:
        vehicle = getattr(output, "vehicle", "")
        book = self.books[vehicle]
        core = self._service.core
        ahead, limit = 0, math.inf
        if isinstance(output, cmd.Proceed) and output.lane is not None:
            others = self._vehicles_ahead(vehicle, output.lane)
            limit = self._leader_limit(self._layout.geometry(output.lane, output.via), others)
            ahead = len(others)
            self._keep_following(vehicle, ahead)
        try:
            messages = book.command(output, core.route_of(vehicle), ahead, limit)
        except ValueError as error:
            self._service.alarm(vehicle, f"order book refused {type(output).__name__}: {error}")
            return
        for message in messages:
            self._outbox.put_nowait(message)

    def observe_foreign(self, vehicle: str, happening: Foreign) -> None:
        """Another adapter's vehicle moved, or left a lane: ours behind it may close up."""
        self._follow_up()

    def restored(self) -> None:
        pass  # books start when the vehicles speak again: see _resume

    def check_silence(self, wall: float) -> None:
        for vehicle in self.liveness.silent(wall):
            self._service.vehicle_lost(vehicle)

    def halt(self) -> None:
        for book in self.books.values():
            self._outbox.put_nowait(book.cancel())

    def resume(self) -> None:
        """Cancelled orders are not given back: each vehicle goes on with its next grant."""

    def lanes_of(self, vehicle: str) -> list[HeldLane]:
        position = self._service.core.fleet.positions.get(vehicle)
        if isinstance(position, OnLane):
            lane = self._service.warehouse.lanes[position.lane]
            return [HeldLane(lane.other_end(position.toward), lane.id, position.toward)]
        return []

    def close(self, reason: str) -> None:
        pass  # the vehicles keep their orders; the link closes in stop()

    # --- messages --------------------------------------------------------------------------
    def _received(self, topic: Topic, payload: bytes) -> None:
        """One message. A fault in handling it is logged with its traceback and alarmed, and the
        link goes on: one link carries every VDA 5050 vehicle, and ending it would silence the
        whole fleet (each would be lost, its lanes held)."""
        with self._service.telemetry.vda_message_seconds.time():
            try:
                self._receive(topic, payload)
            except Exception as error:  # noqa: BLE001 - any fault: keep the fleet's link
                log.exception("handling %s/%s failed", topic.agv, topic.subtopic)
                vehicle = _vehicle_id(topic.agv)
                self._service.alarm(vehicle, f"internal error on its {topic.subtopic}: {error!r}")

    def _receive(self, topic: Topic, payload: bytes) -> None:
        service = self._service
        tracker = self.trackers.get(topic.agv)
        if tracker is None:
            self._discover(topic, payload)
            return
        vehicle = tracker.vehicle
        self.liveness.heard(vehicle, service.wall())
        outs = tracker.receive(topic.subtopic, payload, service.now())
        for out in outs:
            self._handle(vehicle, out)
        if topic.subtopic == "state" and not any(isinstance(o, Unreadable) for o in outs):
            service.vehicle_back(vehicle)  # lost for its silence, it speaks again: it is back
        self._show_pose(vehicle, tracker.state)
        self._follow_up()

    def _handle(self, vehicle: str, out: object) -> None:
        service = self._service
        match out:
            case Fault():
                service.alarm(vehicle, f"vehicle reports: {out.reason}")
            case Unreadable():
                self._unreadable(vehicle, out.subtopic, out.reason)
            case ev.VehicleLost():
                service.vehicle_lost(vehicle)
            case ev.VehicleBack():
                service.vehicle_back(vehicle)
            case ev.Lifted() | ev.Dropped() | ev.Arrived() | ev.Cleared() | ev.InFront():
                service.progressed()
                service.feed(out)

    def _discover(self, topic: Topic, payload: bytes) -> None:
        """A vehicle not seen before: it joins at the dock it stands at (after a restart, the
        dock the store says it owns)."""
        if topic.subtopic == "connection":
            self._remember_online(topic.agv, payload)
        if topic.subtopic != "state":
            return
        try:
            state = decode("state", payload)
        except DecodeError as error:
            self._unreadable(_vehicle_id(topic.agv), "state", error.reason)
            return
        if not isinstance(state, State) or state.agv_position is None:
            return
        vehicle = _vehicle_id(topic.agv)
        service = self._service
        if vehicle in service.core.vehicles:  # restored: it owns its dock already
            self._resume(vehicle, topic.agv, state)
            return
        position = state.agv_position
        try:
            dock = service.docks.nearest_free(vehicle, position.x, position.y)
        except DockRefused as refused:
            service.alarm(vehicle, f"not admitted: {refused}")
            return
        node = service.warehouse.nodes[dock]
        off = math.hypot(node.x - position.x, node.y - position.y)
        if off > AT_DOCK_M:
            service.docks.owners.pop(vehicle, None)
            service.alarm(
                vehicle,
                f"not admitted: {off:.2f} m from the nearest free dock {dock}; start it there",
            )
            return
        self._start_book(vehicle, topic.agv, dock)
        service.feed(ev.VehicleRegistered(service.now(), vehicle, dock))
        service.docks.keep(vehicle)
        self.liveness.heard(vehicle, service.wall())
        self._show_pose(vehicle, state)

    def _remember_online(self, agv: AgvId, payload: bytes) -> None:
        """Keep an unknown vehicle's last ONLINE for when it joins (a retained OFFLINE or
        last will from an earlier run is forgotten: the vehicle's states show it is back)."""
        try:
            message = decode("connection", payload)
        except DecodeError:
            message = None
        if isinstance(message, Connection) and message.connection_state == "ONLINE":
            self._early[agv] = payload
        else:
            self._early.pop(agv, None)

    def _resume(self, vehicle: str, agv: AgvId, state: State) -> None:
        """A vehicle the restored core knows: it can resume only at a station."""
        service = self._service
        position = service.core.position_of(vehicle)
        at = state.last_node_id
        entering = vehicle in service.core.tails
        if not isinstance(position, AtStation) or position.node != at or entering:
            reason = (
                f"VDA 5050 vehicles resume only at a station: {vehicle} reports node {at!r}, "
                f"the store says {position}"
            )
            service.alarm(vehicle, reason)
            service.feed(ev.VehicleMisplaced(service.now(), vehicle, reason))
            return
        self._start_book(vehicle, agv, at)
        load = state.loads[0].get("loadId", "pallet") if state.loads else None
        service.lost.discard(vehicle)
        service.feed(ev.VehicleResumed(service.now(), vehicle, load))
        self.liveness.heard(vehicle, service.wall())

    def _start_book(self, vehicle: str, agv: AgvId, at: str) -> None:
        book = OrderBook(
            vehicle,
            agv,
            self._layout,
            at,
            map_id=self._map_id,
            order_prefix=f"{vehicle}-{self._run}",
        )
        self.books[vehicle] = book
        tracker = self.trackers[agv] = StateTracker(book)
        early = self._early.pop(agv, None)
        if early is not None:  # ONLINE: nothing for the core, but the link is known up
            tracker.receive("connection", early, self._service.now())

    def _show_pose(self, vehicle: str, state: State | None) -> None:
        if state is None or state.agv_position is None:
            return
        if vehicle not in self._service.core.vehicles:
            return
        p = state.agv_position
        load = state.loads[0].get("loadId", "pallet") if state.loads else None
        speed = state.velocity.vx if state.velocity is not None else None
        self._service.observe_pose(vehicle, Pose(0.0, p.x, p.y, p.theta, speed, load))

    def _follow_up(self) -> None:
        """Followers close up as the vehicles ahead move on and leave their lane: an update
        once one may go FOLLOW_STEP_M further (or to its slot), not one per state."""
        service = self._service
        if service.halted is not None:
            return
        core = service.core
        for vehicle, ahead in list(self._ahead.items()):
            position = core.fleet.positions.get(vehicle)
            book = self.books[vehicle]
            lane = book.lane
            if not isinstance(position, OnLane) or lane is None or lane.lane != position.lane:
                del self._ahead[vehicle]
                continue
            others = self._vehicles_ahead(vehicle, position.lane)
            limit = self._leader_limit(lane, others)
            slot = lane.slot_s(len(others), service.agv.slot_m)
            target = release_target(book.released_s, slot, limit)
            gain = target - book.released_s
            to_slot = gain > EPS and target >= slot - EPS
            if len(others) < ahead or gain >= FOLLOW_STEP_M or to_slot:
                self._keep_following(vehicle, len(others))
                self._outbox.put_nowait(book.move_up(len(others), core.route_of(vehicle), limit))

    def _keep_following(self, vehicle: str, ahead: int) -> None:
        """Watch a vehicle with others ahead of it on its lane; the front one has its whole
        grant and needs no more updates."""
        if ahead:
            self._ahead[vehicle] = ahead
        else:
            self._ahead.pop(vehicle, None)

    def _vehicles_ahead(self, vehicle: str, lane: str) -> list[str]:
        """Who is physically in front on `lane`: those queued before it, and one whose tail is
        still on the lane (it has been granted on but not cleared the node at its end)."""
        core = self._service.core
        queue = core.fleet.queues.get(lane, ())
        before = list(queue[: queue.index(vehicle)]) if vehicle in queue else list(queue)
        tails = [v for v, (on, _) in core.tails.items() if on == lane and v != vehicle]
        return sorted(set(before) | set(tails))

    def _leader_limit(self, lane: LaneGeometry, others: list[str]) -> float:
        """A slot behind the rearmost of `others` as last seen along `lane` (its start for one
        not seen there yet); no limit with nobody ahead."""
        limit = math.inf
        for other in others:
            seen = self._service.poses.get(other)
            along = 0.0 if seen is None else lane.along((seen.x, seen.y))
            limit = min(limit, follow_limit(along, self._service.agv.slot_m))
        return limit

    def _unreadable_topic(self, topic: str, reason: str) -> None:
        self._unreadable(None, topic, reason)

    def _unreadable(self, vehicle: str | None, topic: str, reason: str) -> None:
        service = self._service
        detail = f"{topic}: {reason}"
        service.recorder.note(
            Note.PROTOCOL_ERROR, service.now(), vehicle=vehicle, code="vda5050", detail=detail
        )


def _vehicle_id(agv: AgvId) -> str:
    return f"{agv.manufacturer}-{agv.serial_number}"
