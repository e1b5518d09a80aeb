"""A VDA 5050 vehicle's order logic on top of a `VehicleDriver`, sans-I/O and clock-free.

`receive(subtopic, payload)` takes what master control sent on `order` or `instantActions`;
`advance(until_s)` steps the physics and says whether something happened that master control
should hear of at once (a node reached, an action's status changed, driving started or
stopped); `state()` is the vehicle's `state` message, unstamped. Whoever owns it (the MQTT
client `agents.vda_client`, a test) decides when time moves and when states go out.

The order becomes the driver's GoTo commands: each released edge is one GOTO through its
trajectory's points (straight to its end node's position if it has none), so the vehicle
drives through the base without stopping and stops at its end. A junction bend at a node is
rounded into an arc when the next edge is released before the vehicle gets there (the GOTO
rounds the join, as the GoTo agent's grants do), an arc that passes within the node's
`allowedDeviationXy` (none allowed: no arc), else it is a stop; a `pick` or `drop` on a node
becomes a LIFT or DROP queued after the GOTO that reaches it, so the vehicle stops there for
it. A DONE of a GOTO is its node reached, a DONE of a LIFT or DROP its action FINISHED.

Rules of VDA 5050 2.0 that master control relies on, kept here:
- a new orderId is a new order when the last one is done (every base node reached, no
  action waiting or running): its first node must be where the vehicle stands (within
  `allowedDeviationXy`), else `orderError`; while the last one is still under way it must
  stitch to it like an update (start at the end of the base), else `orderUpdateError`;
- an update (same orderId) must have a higher orderUpdateId (an equal one is a duplicate and
  ignored, a lower one stale: `orderUpdateError`) and start at the current end of the base
  with its sequenceId; the stitching node's actions are added to it, the rest extends the
  base and replaces the horizon; an update that comes after the vehicle stopped at the old
  base end just sends it on;
- `cancelOrder` brakes now, drops every node and action not yet done (actions FAILED) and is
  FINISHED once the vehicle stands; with no order to cancel it FAILS (`noOrderToCancel`);
- a payload that cannot be read is a `validationError` in `errors` and changes nothing.
Errors stay in the state until the next order is accepted (at most `MAX_ERRORS`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from agents.driver import REST_M_S, VehicleDriver
from agents.nurbs import trajectory_points
from protocol.messages import Done, Drop, Fail, GoTo, Lift, Stop, VehicleMessage
from protocol.vda5050 import (
    Action,
    ActionState,
    AgvId,
    DecodeError,
    Edge,
    InstantActions,
    Node,
    Order,
    State,
    decode,
)
from protocol.vda5050.messages import (
    AgvPosition,
    BatteryState,
    EdgeState,
    Error,
    ErrorReference,
    NodeState,
    SafetyState,
    StateNodePosition,
    Velocity,
)

DEFAULT_DEVIATION_M = 0.5
"""How far from a new order's first node the vehicle may stand when the node gives no
`allowedDeviationXy`."""

MAX_ERRORS = 10
LOAD_ACTIONS: dict[str, type[Lift] | type[Drop]] = {"pick": Lift, "drop": Drop}
INSTANT_ACTIONS = ("cancelOrder", "stateRequest", "factsheetRequest")


@dataclass(frozen=True)
class _Cancel:
    """The STOP a cancelOrder became: its DONE finishes the action."""

    action_id: str


class VdaVehicle:
    """One vehicle's VDA 5050 side: feed it messages, advance it, read its state."""

    def __init__(self, agv: AgvId, driver: VehicleDriver, map_id: str, last_node_id: str) -> None:
        """The vehicle stands at node `last_node_id` (sequenceId 0) with no order."""
        self.agv = agv
        self.driver = driver
        self.map_id = map_id
        self.factsheet_requested = False  # set by a factsheetRequest; the owner clears it
        self._order_id = ""
        self._update_id = 0
        self._last_node = last_node_id
        self._last_seq = 0
        self._nodes: list[Node] = []  # not reached yet: rest of the base, then the horizon
        self._edges: list[Edge] = []  # not left yet
        self._base_end: Node | None = None  # the last released node: where an update stitches
        self._commands: dict[int, Node | Action | _Cancel] = {}  # driver seq -> its meaning
        self._next_seq = 1
        self._actions: dict[str, ActionState] = {}
        self._errors: list[Error] = []
        self._events = False
        self._was_driving = False

    # --- input -----------------------------------------------------------------------------
    def receive(self, subtopic: str, payload: bytes) -> None:
        """An `order` or `instantActions` payload; anything unreadable becomes an error."""
        try:
            message = decode(subtopic, payload)
        except DecodeError as error:
            self._error("validationError", f"{subtopic}: {error.reason}", topic=subtopic)
            return
        if (message.manufacturer, message.serial_number) != (
            self.agv.manufacturer,
            self.agv.serial_number,
        ):
            self._error("validationError", f"{subtopic} for {message.serial_number}, not us")
        elif isinstance(message, Order):
            self._order(message)
        elif isinstance(message, InstantActions):
            for action in message.actions:
                self._instant(action)
        else:
            self._error("validationError", f"a vehicle does not take {subtopic} messages")

    def advance(self, until_s: float) -> bool:
        """Step the physics towards simulated time `until_s`; True if master control should
        get a state now. Returns early after a step that finished a command, like the driver,
        so the owner can report it before driving on."""
        self._reported(self.driver.advance(until_s))
        driving = self.driving
        if driving != self._was_driving:
            self._was_driving = driving
            self._events = True
        events, self._events = self._events, False
        return events

    # --- output ----------------------------------------------------------------------------
    @property
    def driving(self) -> bool:
        return abs(self.driver.vehicle.speed) >= REST_M_S

    @property
    def order_id(self) -> str:
        return self._order_id

    @property
    def errors(self) -> tuple[Error, ...]:
        return tuple(self._errors)

    def state(self) -> State:
        """The state now, with headerId 0 and no timestamp (the owner stamps it as it sends)."""
        vehicle = self.driver.vehicle
        x, y, theta = vehicle.pose
        load = self.driver.load
        return State(
            header_id=0,
            timestamp="",
            version="2.0.0",
            manufacturer=self.agv.manufacturer,
            serial_number=self.agv.serial_number,
            order_id=self._order_id,
            order_update_id=self._update_id,
            last_node_id=self._last_node,
            last_node_sequence_id=self._last_seq,
            driving=self.driving,
            paused=False,
            operating_mode="AUTOMATIC",
            node_states=tuple(self._node_state(n) for n in self._nodes),
            edge_states=tuple(
                EdgeState(edge_id=e.edge_id, sequence_id=e.sequence_id, released=e.released)
                for e in self._edges
            ),
            agv_position=AgvPosition(
                x=x,
                y=y,
                theta=math.remainder(theta, math.tau),
                map_id=self.map_id,
                position_initialized=True,
            ),
            velocity=Velocity(vx=vehicle.speed, vy=0.0),
            loads=({"loadId": load},) if load is not None else (),
            action_states=tuple(self._actions.values()),
            battery_state=BatteryState(battery_charge=100.0, charging=False),
            errors=tuple(self._errors),
            safety_state=SafetyState(e_stop="NONE", field_violation=False),
        )

    def _node_state(self, node: Node) -> NodeState:
        position = node.node_position
        shown = None
        if position is not None:
            shown = StateNodePosition(
                x=position.x, y=position.y, theta=position.theta, map_id=position.map_id
            )
        return NodeState(
            node_id=node.node_id,
            sequence_id=node.sequence_id,
            released=node.released,
            node_position=shown,
        )

    # --- orders ----------------------------------------------------------------------------
    def _order(self, order: Order) -> None:
        problem = self._check(order)
        if problem is not None:
            kind = "orderUpdateError" if order.order_id == self._order_id else "orderError"
            self._error(kind, problem, order=order)
        elif order.order_id == self._order_id:
            self._update(order)
        else:
            self._new(order)

    def _check(self, order: Order) -> str | None:
        """Why the order's shape is wrong for this vehicle, or None."""
        nodes, edges = order.nodes, order.edges
        if not nodes or len(edges) != len(nodes) - 1:
            return f"{len(nodes)} nodes need {max(len(nodes) - 1, 0)} edges, not {len(edges)}"
        first = nodes[0].sequence_id
        for i, node in enumerate(nodes):
            if node.sequence_id != first + 2 * i:
                return f"node {node.node_id}: sequenceId {node.sequence_id}, not {first + 2 * i}"
            if node.released and node.node_position is None:
                return f"node {node.node_id} has no nodePosition (this vehicle has no map)"
            if node.node_position is not None and node.node_position.map_id != self.map_id:
                return f"node {node.node_id} is on map {node.node_position.map_id!r}"
        for i, edge in enumerate(edges):
            ends = (nodes[i].node_id, nodes[i + 1].node_id)
            if (edge.start_node_id, edge.end_node_id) != ends:
                return f"edge {edge.edge_id} does not join {ends[0]} and {ends[1]}"
            if edge.sequence_id != nodes[i].sequence_id + 1:
                return f"edge {edge.edge_id}: sequenceId {edge.sequence_id}"
            if edge.trajectory is not None:
                try:
                    trajectory_points(edge.trajectory)
                except ValueError as error:
                    return f"edge {edge.edge_id}: trajectory: {error}"
        released = [n.released for n in nodes]
        if not released[0] or released != sorted(released, reverse=True):
            return "released nodes must come first (the base), then the horizon"
        if any(e.released and not nodes[i + 1].released for i, e in enumerate(edges)):
            return "a released edge leads to a node that is not released"
        return None

    def _busy(self) -> bool:
        """The order still has base nodes to reach or actions to do."""
        return bool(self._commands)

    def _new(self, order: Order) -> None:
        first = order.nodes[0]
        if self._busy():
            self._stitch(order)  # a new orderId may go on from the end of an active base
            return
        assert first.node_position is not None
        x, y, _ = self.driver.vehicle.pose
        off = math.hypot(first.node_position.x - x, first.node_position.y - y)
        allowed = first.node_position.allowed_deviation_xy
        allowed = DEFAULT_DEVIATION_M if allowed is None else allowed
        if off > allowed:
            self._error(
                "orderError",
                f"first node {first.node_id} is {off:.2f} m away (allowed {allowed:.2f} m)",
                order=order,
            )
            return
        self._order_id, self._update_id = order.order_id, order.order_update_id
        self._errors.clear()
        self._actions.clear()
        self._nodes, self._edges = list(order.nodes[1:]), list(order.edges)
        self._last_node, self._last_seq = first.node_id, first.sequence_id
        self._base_end = first
        self._queue_actions(first, reached=True)
        self._release(order)
        self._events = True

    def _update(self, order: Order) -> None:
        if order.order_update_id == self._update_id:
            return  # a duplicate: the same update again
        if order.order_update_id < self._update_id:
            self._error(
                "orderUpdateError",
                f"update {order.order_update_id} is older than {self._update_id}",
                order=order,
            )
            return
        self._stitch(order)

    def _stitch(self, order: Order) -> None:
        """Go on from the end of the base: an update, or a new order stitched to the active
        one (VDA 5050 allows both; the new one's id and update id replace the old ones)."""
        first, end = order.nodes[0], self._base_end
        if end is None or (first.node_id, first.sequence_id) != (end.node_id, end.sequence_id):
            where = f"{end.node_id}/{end.sequence_id}" if end is not None else "nowhere"
            self._error(
                "orderUpdateError",
                f"order starts at {first.node_id}/{first.sequence_id}; the base ends at {where}",
                order=order,
            )
            return
        self._order_id, self._update_id = order.order_id, order.order_update_id
        self._nodes = [n for n in self._nodes if n.released] + list(order.nodes[1:])
        self._edges = [e for e in self._edges if e.released] + list(order.edges)
        self._queue_actions(first, reached=self._last_seq == first.sequence_id)
        self._release(order)
        self._events = True

    def _release(self, order: Order) -> None:
        """GOTOs for the released edges after the order's first node, and their actions."""
        for start, edge, node in zip(order.nodes, order.edges, order.nodes[1:], strict=False):
            if not (edge.released and node.released):
                break
            seq = self._command(node)
            goto = GoTo(seq, tuple(_points(edge, node)))
            self._reported(self.driver.accept(goto, round_join=_join_deviation(start)))
            self._base_end = node
            self._queue_actions(node, reached=False)

    def _queue_actions(self, node: Node, reached: bool) -> None:
        for action in node.actions:
            status = "RUNNING" if reached else "WAITING"
            kind = LOAD_ACTIONS.get(action.action_type)
            if kind is None:
                status = "FAILED"
            self._set_action(action, status, None if kind else "not supported by this vehicle")
            if kind is not None:
                self._reported(self.driver.accept(kind(self._command(action))))

    def _command(self, meaning: Node | Action | _Cancel) -> int:
        seq = self._next_seq
        self._next_seq += 1
        self._commands[seq] = meaning
        return seq

    # --- instant actions -------------------------------------------------------------------
    def _instant(self, action: Action) -> None:
        if action.action_type == "cancelOrder":
            self._cancel(action)
        elif action.action_type == "stateRequest":
            self._set_action(action, "FINISHED")
        elif action.action_type == "factsheetRequest":
            self.factsheet_requested = True
            self._set_action(action, "FINISHED")
        else:
            self._set_action(action, "FAILED", "not supported by this vehicle")

    def _cancel(self, action: Action) -> None:
        if not self._busy() and not self._nodes:
            self._set_action(action, "FAILED", "no order to cancel")
            self._error("noOrderToCancel", "cancelOrder without an active order")
            return
        self._set_action(action, "RUNNING")
        seq = self._command(_Cancel(action.action_id))
        self._reported(self.driver.accept(Stop(seq)))
        self._nodes.clear()
        self._edges.clear()
        self._base_end = None

    # --- what the driver reports -----------------------------------------------------------
    def _reported(self, messages: list[VehicleMessage]) -> None:
        for message in messages:
            if isinstance(message, Done):
                self._done(message.seq)
            elif isinstance(message, Fail):
                self._failed(message.seq, message.reason)

    def _done(self, seq: int) -> None:
        meaning = self._commands.pop(seq, None)
        if isinstance(meaning, Node):
            self._last_node, self._last_seq = meaning.node_id, meaning.sequence_id
            self._nodes = [n for n in self._nodes if n.sequence_id > meaning.sequence_id]
            self._edges = [e for e in self._edges if e.sequence_id > meaning.sequence_id]
            for action in meaning.actions:
                if self._actions[action.action_id].action_status == "WAITING":
                    self._set_action(action, "RUNNING")
        elif isinstance(meaning, Action):
            self._set_action(meaning, "FINISHED", f"{meaning.action_type} finished")
        elif isinstance(meaning, _Cancel):
            state = self._actions[meaning.action_id]
            self._actions[meaning.action_id] = state.model_copy(
                update={"action_status": "FINISHED"}
            )
        self._events = True

    def _failed(self, seq: int, reason: str) -> None:
        meaning = self._commands.pop(seq, None)
        if isinstance(meaning, Action):
            self._set_action(meaning, "FAILED", reason)
        self._events = True

    def _set_action(self, action: Action, status: str, result: str | None = None) -> None:
        self._actions[action.action_id] = ActionState.model_validate(
            {
                "actionId": action.action_id,
                "actionType": action.action_type,
                "actionStatus": status,
                "resultDescription": result,
            }
        )
        self._events = True

    def _error(
        self, kind: str, description: str, *, order: Order | None = None, topic: str = ""
    ) -> None:
        references = []
        if order is not None:
            references = [
                ErrorReference(reference_key="orderId", reference_value=order.order_id),
                ErrorReference(
                    reference_key="orderUpdateId", reference_value=str(order.order_update_id)
                ),
            ]
        elif topic:
            references = [ErrorReference(reference_key="topic", reference_value=topic)]
        self._errors.append(
            Error(
                error_type=kind,
                error_references=tuple(references),
                error_description=description,
                error_level="WARNING",
            )
        )
        del self._errors[:-MAX_ERRORS]
        self._events = True


def _join_deviation(node: Node) -> float:
    """How far from `node` the vehicle may round the bend there: its `allowedDeviationXy`
    (VDA 5050 counts the node as traversed only that near), none where it has actions to do
    (the vehicle stops there) or gives none (no deviation allowed)."""
    position = node.node_position
    if node.actions or position is None or position.allowed_deviation_xy is None:
        return 0.0
    return position.allowed_deviation_xy


def _points(edge: Edge, end: Node) -> list[tuple[float, float]]:
    """Where the vehicle drives along `edge`: its trajectory, else straight to `end`."""
    assert end.node_position is not None
    target = (end.node_position.x, end.node_position.y)
    if edge.trajectory is None:
        return [target]
    points = trajectory_points(edge.trajectory)[1:]
    return [*points, target]
