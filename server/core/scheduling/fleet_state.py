"""The discrete state the safety policies reason about: where each vehicle is and what it claims.

A vehicle is either standing at a station (`AtStation`) or on a lane heading to a node
(`OnLane`). Intersections are never held in this abstraction: crossing one is a short,
unconditional manoeuvre guarded by a transient node lock in the supervisor, which can delay but
never deadlock anybody. Each vehicle's claim is its remaining route `path`, a tuple of node ids
whose first element is its head node: the station it stands at, or the node its lane leads to.
A route always ends at the vehicle's own dock, which nobody else ever enters.

Lanes are FIFO queues: all vehicles on a lane drive the same way, nobody overtakes, and at most
`capacity` fit. The state is a value: `advanced()` returns a new state and leaves this one as it
was, so policies can look ahead freely.
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

from warehouse.model import Warehouse


@dataclass(frozen=True)
class AtStation:
    node: str


@dataclass(frozen=True)
class OnLane:
    lane: str
    toward: str


Position = AtStation | OnLane


def node_of(position: Position) -> str:
    """The node a vehicle stands at or drives to: the head of its route."""
    return position.node if isinstance(position, AtStation) else position.toward


@dataclass(frozen=True)
class FleetState:
    """Positions, claims and lane queues of the vehicles that are out of their docks.

    `queues[lane]` lists the vehicles on that lane, front first; they all head to the same node.
    Vehicles idle in their own dock are not part of the state: nobody can ever need their dock.
    """

    warehouse: Warehouse
    positions: Mapping[str, Position]
    paths: Mapping[str, tuple[str, ...]]
    queues: Mapping[str, tuple[str, ...]]
    # the state this one was made from by changing one vehicle, so a policy can update what it
    # derived instead of computing it anew; weak, so a history of states is never kept alive
    _origin: tuple[weakref.ref[FleetState], str] | None = field(
        default=None, compare=False, repr=False
    )
    # vehicle -> its next step, worked out once: the policies ask whether a step is possible
    # and then take it, often many times along one route
    _next: dict[str, Position | None] = field(
        default_factory=dict, init=False, compare=False, repr=False
    )

    def origin(self) -> tuple[FleetState, str] | None:
        """(the state this one was made from, the vehicle that changed), if still around."""
        if self._origin is None:
            return None
        parent = self._origin[0]()
        return None if parent is None else (parent, self._origin[1])

    def _changed(
        self,
        vehicle: str,
        positions: Mapping[str, Position],
        paths: Mapping[str, tuple[str, ...]],
        queues: Mapping[str, tuple[str, ...]],
    ) -> FleetState:
        return FleetState(self.warehouse, positions, paths, queues, (weakref.ref(self), vehicle))

    @classmethod
    def build(
        cls,
        warehouse: Warehouse,
        positions: Mapping[str, Position],
        paths: Mapping[str, tuple[str, ...]],
        lane_order: Mapping[str, tuple[str, ...]] | None = None,
    ) -> FleetState:
        """Make a state; `lane_order` gives the front-first order where several share a lane."""
        queues: dict[str, tuple[str, ...]] = dict(lane_order or {})
        for vehicle, position in sorted(positions.items()):
            if isinstance(position, OnLane):
                _join(queues, position.lane, vehicle)
        state = cls(warehouse, dict(positions), dict(paths), queues)
        state.check()
        return state

    # --- reading -------------------------------------------------------------------------
    @property
    def vehicles(self) -> list[str]:
        return sorted(self.positions)

    def head(self, vehicle: str) -> str:
        return self.paths[vehicle][0]

    @property
    def station_occupants(self) -> dict[str, str]:
        """Station -> the vehicle standing at it."""
        return self._occupancy[0]

    @cached_property
    def _occupancy(self) -> tuple[dict[str, str], bool]:
        """(station -> occupant, whether nobody shares a station). Made from the origin's when
        it has worked them out and nobody shared there: only the vehicle that changed can
        have left or taken a station."""
        origin = self.origin()
        if origin is not None and origin[0].__dict__.get("_occupancy", ({}, False))[1]:
            parent, vehicle = origin
            occupants = dict(parent.station_occupants)
            before, now = parent.positions.get(vehicle), self.positions.get(vehicle)
            if isinstance(before, AtStation):
                del occupants[before.node]
            if not isinstance(now, AtStation):
                return occupants, True
            if now.node not in occupants:
                occupants[now.node] = vehicle
                return occupants, True
        standing = [(p.node, v) for v, p in self.positions.items() if isinstance(p, AtStation)]
        occupants = dict(standing)
        return occupants, len(occupants) == len(standing)

    def station_occupant(self, node: str) -> str | None:
        return self.station_occupants.get(node)

    def is_front(self, vehicle: str) -> bool:
        position = self.positions[vehicle]
        return isinstance(position, AtStation) or self.queues[position.lane][0] == vehicle

    def is_finished(self, vehicle: str) -> bool:
        return len(self.paths[vehicle]) == 1 and isinstance(self.positions[vehicle], AtStation)

    def can_enter_lane(self, lane_id: str, toward: str, ignoring: str | None = None) -> bool:
        """Room on the lane and nobody on it driving the other way."""
        queue = [v for v in self.queues.get(lane_id, ()) if v != ignoring]
        if not queue:
            return True
        first = self.positions[queue[0]]
        assert isinstance(first, OnLane)
        capacity = self.warehouse.lanes[lane_id].capacity
        return first.toward == toward and len(queue) < capacity

    # --- moving --------------------------------------------------------------------------
    def next_step(self, vehicle: str) -> Position | None:
        """Where the vehicle's next move along its path would take it (None: path ends)."""
        if vehicle not in self._next:
            self._next[vehicle] = self._next_step(vehicle)
        return self._next[vehicle]

    def _next_step(self, vehicle: str) -> Position | None:
        position = self.positions[vehicle]
        path = self.paths[vehicle]
        if isinstance(position, OnLane) and self.warehouse.nodes[position.toward].is_station:
            return AtStation(position.toward)
        if len(path) < 2:
            return None
        lane = self.warehouse.lane_between(path[0], path[1])
        return OnLane(lane.id, path[1])

    def step_is_possible(self, vehicle: str) -> bool:
        """The next move is physically allowed now: front of its lane, room where it goes."""
        target = self.next_step(vehicle)
        if target is None or not self.is_front(vehicle):
            return False
        if isinstance(target, AtStation):
            return self.station_occupant(target.node) is None
        return self.can_enter_lane(target.lane, target.toward, ignoring=vehicle)

    def advanced(self, vehicle: str) -> FleetState:
        """The state after `vehicle` makes its next move. The caller checks it is possible."""
        target = self.next_step(vehicle)
        if target is None:
            raise ValueError(f"{vehicle} has nowhere to go")
        position = self.positions[vehicle]
        queues = dict(self.queues)
        if isinstance(position, OnLane):
            _leave(queues, position.lane, vehicle)
        path = self.paths[vehicle]
        if isinstance(target, OnLane):
            _join(queues, target.lane, vehicle)
            path = path[1:]
        positions = {**self.positions, vehicle: target}
        paths = {**self.paths, vehicle: path}
        return self._changed(vehicle, positions, paths, queues)

    def with_path(self, vehicle: str, path: tuple[str, ...], position: Position) -> FleetState:
        """The state with `vehicle` placed at `position` and claiming `path` (a new route)."""
        queues = dict(self.queues)
        old = self.positions.get(vehicle)
        if isinstance(old, OnLane) and old != position:
            _leave(queues, old.lane, vehicle)
        if isinstance(position, OnLane):
            _join(queues, position.lane, vehicle)
        positions = {**self.positions, vehicle: position}
        paths = {**self.paths, vehicle: path}
        return self._changed(vehicle, positions, paths, queues)

    def without(self, vehicle: str) -> FleetState:
        """The state once `vehicle` is parked in its dock and out of everybody's way."""
        queues = dict(self.queues)
        position = self.positions[vehicle]
        if isinstance(position, OnLane):
            _leave(queues, position.lane, vehicle)
        positions = {v: p for v, p in self.positions.items() if v != vehicle}
        paths = {v: p for v, p in self.paths.items() if v != vehicle}
        return self._changed(vehicle, positions, paths, queues)

    # --- integrity -----------------------------------------------------------------------
    def check(self) -> None:
        """Raise ValueError if the state breaks the lane, station or path rules."""
        seen_stations: dict[str, str] = {}
        for vehicle, position in self.positions.items():
            path = self.paths[vehicle]
            if not path:
                raise ValueError(f"{vehicle} has an empty path")
            if isinstance(position, AtStation):
                if path[0] != position.node:
                    raise ValueError(f"{vehicle} stands at {position.node} but heads to {path[0]}")
                if position.node in seen_stations:
                    raise ValueError(
                        f"{vehicle} and {seen_stations[position.node]} share a station"
                    )
                seen_stations[position.node] = vehicle
            else:
                if path[0] != position.toward:
                    raise ValueError(f"{vehicle} drives to {position.toward}, heads to {path[0]}")
                lane = self.warehouse.lanes[position.lane]
                if position.toward not in (lane.a, lane.b):
                    raise ValueError(f"{vehicle}'s lane {lane.id} does not reach {position.toward}")
                if vehicle not in self.queues.get(position.lane, ()):
                    raise ValueError(f"{vehicle} is on lane {lane.id} but not in its queue")
            for u, v in zip(path, path[1:], strict=False):
                self.warehouse.lane_between(u, v)
        for lane_id, queue in self.queues.items():
            lane = self.warehouse.lanes[lane_id]
            if len(queue) > lane.capacity:
                raise ValueError(f"lane {lane_id} holds {len(queue)} > capacity {lane.capacity}")
            heads: set[str] = set()
            for v in queue:
                on = self.positions.get(v)
                if not isinstance(on, OnLane) or on.lane != lane_id:
                    raise ValueError(f"lane {lane_id}'s queue names {v}, who is not on it")
                heads.add(on.toward)
            if len(heads) > 1:
                raise ValueError(f"lane {lane_id} has vehicles driving both ways")


def _join(queues: dict[str, tuple[str, ...]], lane: str, vehicle: str) -> None:
    """Put `vehicle` at the back of the lane's queue (once)."""
    if vehicle not in queues.get(lane, ()):
        queues[lane] = (*queues.get(lane, ()), vehicle)


def _leave(queues: dict[str, tuple[str, ...]], lane: str, vehicle: str) -> None:
    """Take `vehicle` out of the lane's queue; an emptied lane has no entry."""
    remaining = tuple(v for v in queues[lane] if v != vehicle)
    if remaining:
        queues[lane] = remaining
    else:
        del queues[lane]
