"""One vehicle's VDA 5050 order, kept in step with what the core grants it (sans-I/O).

The core releases a vehicle one lane at a time (`Proceed`) and knows the rest of its route.
The book mirrors that as one order per route: every grant is an order update (same orderId,
orderUpdateId + 1) that extends the base, the released nodes and edges, up to where the grant
lets the vehicle go; the rest of the route follows as the horizon (released = false). A new
route (`MissionAssigned`, `Rerouted`) starts a new orderId at the next grant. Every order and
update starts with the current end of the base, the stitching node, with the sequenceId it
had: sequenceIds run on over the vehicle's whole life (even for nodes, odd for edges), which
is what lets the tracker compare progress across orders. `Lift` and `Drop` become an update
whose stitching node, the station the vehicle stands at, carries a `pick` or `drop` action
(blockingType HARD).

An order that takes the vehicle into a station ends there, without a horizon, and so does
the update that carries the pick or drop: the vehicle works at the station, and the route on
from it may change with what happens there. That is also what lets the vehicle run the
action: while a horizon is open the order is still active, and an update's actions for a
stitching node the vehicle has already reached are appended to it but never run
(vda-5050-lib does exactly that).

The book remembers what reaching each released node means to the core (`milestones`) and
which core event each action stands for (`actions`): `StateTracker` reads both.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Literal

from protocol.vda5050 import (
    Action,
    ActionParameter,
    AgvId,
    ControlPoint,
    Edge,
    InstantActions,
    Node,
    NodePosition,
    Order,
    Outgoing,
    Trajectory,
)
from server.core import commands as cmd
from server.core.motion.legs import LaneGeometry
from server.core.motion.marks import Mark, MarkKind
from server.vda5050.layout import Layout, Waypoint

Route = tuple[str, ...]
"""The vehicle's remaining route as the core holds it (`Supervisor.route_of`)."""

LOAD_PARAMETERS = (
    ActionParameter(key="stationType", value="floor"),
    ActionParameter(key="loadType", value="EPAL"),
)
"""Parameters of our pick and drop actions: pallets stand on the floor, and they are EUR
pallets. VDA 5050 names both parameters for pick/drop; vehicles may require them."""


@dataclass(frozen=True)
class Milestone:
    """A released node and the core events reaching it stands for."""

    sequence_id: int
    node_id: str
    marks: tuple[Mark, ...]


@dataclass(frozen=True)
class LoadAction:
    """A pick or drop action we sent: FINISHED is `Lifted` or `Dropped`."""

    kind: Literal["lift", "drop"]
    station: str


class OrderBook:
    """Feed it this vehicle's core outputs (`command`); send what it returns."""

    def __init__(
        self,
        vehicle: str,
        agv: AgvId,
        layout: Layout,
        start: str,
        *,
        map_id: str,
        order_prefix: str | None = None,
        deviation_xy_m: float = 0.25,
        load_parameters: tuple[ActionParameter, ...] = LOAD_PARAMETERS,
    ) -> None:
        """`start` is the graph node the vehicle stands at (its dock, usually). Order ids are
        `<order_prefix>-<n>`: give each supervisor run its own prefix, since a vehicle rejects
        an order whose id it knows with an update id lower than the last it saw."""
        self.vehicle = vehicle
        self.agv = agv
        self.layout = layout
        self.map_id = map_id
        self.deviation_xy_m = deviation_xy_m
        self.load_parameters = load_parameters
        self._prefix = order_prefix or vehicle
        self._end = layout.node(start)
        self._end_seq = 0
        self._lane: LaneGeometry | None = None  # the lane the base ends on (None: at a node)
        self._lane_s = 0.0  # how far along that lane the base goes
        self._in_front_placed = False  # the InFront mark of that lane has been released
        self._order_id = ""
        self._update_id = 0
        self._orders = 0
        self._actions = 0
        self._new_order = True
        self._cancelled = False
        self._issued: dict[int, tuple[Waypoint, LaneGeometry | None, float]] = {}
        self.milestones: dict[int, Milestone] = {}
        self.actions: dict[str, LoadAction] = {}
        self.order_ids: set[str] = set()

    # --- what the core says ------------------------------------------------------------
    def command(
        self, output: cmd.Output, route: Route, ahead: int = 0, limit_s: float = math.inf
    ) -> list[Outgoing]:
        """The messages one core output for this vehicle needs (most need none). `route` is
        `Supervisor.route_of(vehicle)` after the output; `ahead` is how many vehicles are on
        a granted lane in front of this one (the live service's lane bookkeeping knows), and
        `limit_s` how far along that lane it may go for now (a slot behind the one ahead)."""
        if getattr(output, "vehicle", None) != self.vehicle:
            return []
        match output:
            case cmd.Proceed():
                return [self.grant(output, route, ahead, limit_s)]
            case cmd.Lift():
                return [self.load(LoadAction("lift", output.station))]
            case cmd.Drop():
                return [self.load(LoadAction("drop", output.station))]
            case cmd.MissionAssigned() | cmd.Rerouted():
                self._new_order = True
        return []

    def grant(
        self, proceed: cmd.Proceed, route: Route, ahead: int = 0, limit_s: float = math.inf
    ) -> Order:
        """Extend the base by one grant, on a lane no further than `limit_s` along it."""
        if route[:1] != (proceed.to,):
            raise ValueError(f"route {route} of {self.vehicle} does not start at {proceed.to}")
        if proceed.kind == "enter":
            lane = self._lane_to(proceed.to)
            released = [self.layout.lane_end(lane, self._end.s, ((MarkKind.ARRIVED, proceed.to),))]
            self._lane = None
            return self._order(released, ())
        assert proceed.lane is not None
        released = []
        if proceed.kind == "cross":
            released.append(self.layout.lane_end(self._lane_to(proceed.via), self._end.s, ()))
        elif self._lane is not None or self._end.node_id != proceed.via:
            raise ValueError(f"{self.vehicle} is not standing at {proceed.via}")
        self._lane, self._lane_s = self.layout.geometry(proceed.lane, proceed.via), 0.0
        self._in_front_placed = ahead == 0
        released += self.layout.lane_points(self._lane, 0.0, ahead, True, limit_s)
        return self._order(released, route)

    def move_up(self, ahead: int, route: Route, limit_s: float = math.inf) -> Order:
        """A follower may close up: now `ahead` vehicles are in front of it on its lane (0:
        it is the front one and gets its InFront mark), and it may go `limit_s` along it."""
        lane = self._lane_to(route[0])
        in_front = not self._in_front_placed
        released = self.layout.lane_points(lane, self._lane_s, ahead, in_front, limit_s)
        self._in_front_placed = self._in_front_placed or ahead == 0
        return self._order(released, route)

    @property
    def lane(self) -> LaneGeometry | None:
        """The lane the base ends on (None: the base ends at a node or station)."""
        return self._lane

    @property
    def released_s(self) -> float:
        """How far along `lane` the base goes."""
        return self._lane_s

    def load(self, action: LoadAction) -> Order:
        """Pick or drop at the station the vehicle stands at (the order ends there)."""
        if self._lane is not None or self._end.node_id != action.station:
            raise ValueError(f"{self.vehicle} is not standing at {action.station}")
        self._actions += 1
        action_id = f"{self._prefix}-{'pick' if action.kind == 'lift' else 'drop'}-{self._actions}"
        vda = Action(
            action_type="pick" if action.kind == "lift" else "drop",
            action_id=action_id,
            blocking_type="HARD",
            action_parameters=self.load_parameters,
        )
        self.actions[action_id] = action
        return self._order([], (), (vda,))

    def cancel(self) -> InstantActions:
        """Withdraw the order: the vehicle stops as soon as it can. The next grant starts a
        new order at the last node the vehicle then reports standing at (see VDA5050.md)."""
        self._actions += 1
        self._new_order, self._cancelled = True, True
        action = Action(
            action_type="cancelOrder",
            action_id=f"{self._prefix}-cancel-{self._actions}",
            blocking_type="HARD",
        )
        return InstantActions(
            manufacturer=self.agv.manufacturer,
            serial_number=self.agv.serial_number,
            actions=(action,),
        )

    # --- what the vehicle says (from StateTracker) -------------------------------------
    def vehicle_at(self, node_id: str, sequence_id: int, standing: bool) -> None:
        """The vehicle's last node; after a cancel, where the next order starts."""
        issued = self._issued.get(sequence_id)
        if not (self._cancelled and standing and issued and issued[0].node_id == node_id):
            return
        self._end, self._lane, self._lane_s = issued
        self._end_seq, self._cancelled = sequence_id, False

    def passed(self, sequence_id: int) -> None:
        """The vehicle has reported everything up to this node of our orders: forget it."""
        self.milestones = {s: m for s, m in self.milestones.items() if s > sequence_id}
        self._issued = {s: i for s, i in self._issued.items() if s >= sequence_id}

    def settled(self, action_id: str) -> LoadAction | None:
        """The vehicle finished or failed this action of ours: forget it."""
        return self.actions.pop(action_id, None)

    # --- building orders ---------------------------------------------------------------
    def _lane_to(self, node: str) -> LaneGeometry:
        if self._lane is None or self._lane.to != node:
            raise ValueError(f"{self.vehicle} is not on a lane to {node}")
        return self._lane

    def _order(
        self, released: list[Waypoint], route: Route, actions: tuple[Action, ...] = ()
    ) -> Order:
        if self._new_order:
            self._orders += 1
            self._order_id, self._update_id = f"{self._prefix}-{self._orders}", 0
            self._new_order = False
            self.order_ids.add(self._order_id)
        else:
            self._update_id += 1
        seq = self._end_seq
        nodes = [self._node(self._end, seq, True, actions)]
        edges: list[Edge] = []
        previous = self._end
        for point in released:
            edges.append(self._edge(previous, point, seq + 1, True))
            seq += 2
            nodes.append(self._node(point, seq, True))
            lane = self._lane
            if lane is not None and point.lane == lane.lane and point.node_id != lane.via:
                self._lane_s = point.s  # a waypoint on the lane, not the node it starts at
            self._issued[seq] = (point, self._lane, self._lane_s)
            if point.marks:
                self.milestones[seq] = Milestone(seq, point.node_id, point.marks)
            previous = point
        self._end, self._end_seq = previous, seq
        for point in self._horizon(route):
            edges.append(self._edge(previous, point, seq + 1, False))
            seq += 2
            nodes.append(self._node(point, seq, False))
            previous = point
        return Order(
            manufacturer=self.agv.manufacturer,
            serial_number=self.agv.serial_number,
            order_id=self._order_id,
            order_update_id=self._update_id,
            nodes=tuple(nodes),
            edges=tuple(edges),
        )

    def _horizon(self, route: Route) -> list[Waypoint]:
        """The route beyond the base end, as far as the route goes (nothing for `()`)."""
        if not route:
            return []
        if self._lane is None:
            return self.layout.route(route)
        rest = self.layout.lane_points(self._lane, self._lane_s, 0, in_front=True)
        start = rest[-1].s if rest else self._lane_s
        plain = [Waypoint(p.node_id, p.x, p.y, p.theta, p.lane, p.edge_length, p.s) for p in rest]
        return [*plain, self.layout.lane_end(self._lane, start, ()), *self.layout.route(route)]

    def _node(
        self, point: Waypoint, seq: int, released: bool, actions: tuple[Action, ...] = ()
    ) -> Node:
        position = NodePosition(
            x=round(point.x, 4),
            y=round(point.y, 4),
            theta=point.theta,
            allowed_deviation_xy=self.deviation_xy_m,
            map_id=self.map_id,
        )
        return Node(
            node_id=point.node_id,
            sequence_id=seq,
            released=released,
            node_position=position,
            actions=actions,
        )

    def _edge(self, start: Waypoint, end: Waypoint, seq: int, released: bool) -> Edge:
        return Edge(
            edge_id=end.lane or f"{start.node_id}-{end.node_id}",
            sequence_id=seq,
            released=released,
            start_node_id=start.node_id,
            end_node_id=end.node_id,
            length=round(end.edge_length, 4),
            trajectory=self._trajectory(start, end) if released else None,
        )

    def _trajectory(self, start: Waypoint, end: Waypoint) -> Trajectory | None:
        """A degree-1 NURBS (the polyline itself) where the lane bends between the two nodes;
        None on a straight stretch, which the edge's straight line already describes. Only
        released edges carry one: a horizon edge comes again, released, before it is driven."""
        points = self.layout.path_between(start, end)
        if len(points) <= 2:
            return None
        along = [0.0, *itertools.accumulate(math.dist(a, b) for a, b in itertools.pairwise(points))]
        inner = [round(s / (along[-1] or 1.0), 6) for s in along[:-1]]
        knots = [0.0, *inner, 1.0, 1.0]
        return Trajectory(
            degree=1,
            knot_vector=tuple(knots),
            control_points=tuple(ControlPoint(x=round(x, 4), y=round(y, 4)) for x, y in points),
        )
