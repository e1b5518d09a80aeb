"""The least time any WAREHOUSim vehicle can take to drive from one station to another.

A lower bound, not a simulation: whatever walk over the lanes the scheduler makes a vehicle
take, and wherever it is held, the leg takes at least `LegTimes.seconds(a, b)`. The argument,
for WAREHOUSim's kinematics (top speed v, acceleration a, spot turns at track vertices that bend
by more than 45 degrees, at `timing.turn_rate_rad_s`):

- A vehicle stops at least at every spot turn and at the end. Between two stops it drives a
  run of length L in at least t(L) = L / v + o(L): the stop-to-stop profile, where the
  overhead o(L) = v / a for L >= v^2 / a and 2 sqrt(L / a) - L / v below, grows with L. Being
  held only adds stops, and t is subadditive, so extra stops never make a run shorter.
- So a walk takes at least its length / v, plus its spot turns' rotation times, plus o(L) once
  per run. Each run ends at a forced stop and contains at least the polyline piece just before
  that stop (back to the previous spot-turn vertex or the start of the lane), so o(piece)
  charged at every forced stop undercounts nothing.
- That cost is additive over lanes and the turns between them, so Dijkstra over states
  (node, lane arrived by) finds the least of it over all walks, U-turns at junctions included.

With drive-through turns (`timing`, `Turns.ARC`) a junction bend WAREHOUSim drives as an arc
(the same `warehouse.arc_turn.fit_arc` from the same two lanes) is no forced stop and costs no
turn; the arc only shortens the walk, by exactly its `shortening_m`. The arc's speed cap is
left out (a relaxation), and a run piece that starts at a lane's start is charged as if an arc
had shortened it by the most one can (twice the room the arc has on that lane), so o() never
counts more than the real run.

A leg starts standing at a station with the heading the vehicle arrived with (a dock at time 0:
facing out along its access lane), so turning round after a lift or drop is counted, while the
run that brought it there was charged to the leg before.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

from server.core.motion.legs import LaneGeometry
from warehouse.agv import AgvSpec, Turns, VehicleTiming
from warehouse.arc_turn import Arc, fit_arc
from warehouse.model import Lane, Point, Warehouse
from warehousim.track import SPOT_TURN, heading_of, turn_between

_State = tuple[str, str]  # (node, lane arrived by); "" for a vehicle standing at a start
_Steps = tuple[tuple[_State, float], ...]  # the states one lane on, each with its cost


@dataclass(frozen=True)
class _DirectedLane:
    """A lane driven away from one end: what it costs inside, and how it starts and ends."""

    lane: Lane
    to: str
    first_heading: float
    last_heading: float
    inner_s: float  # length / v plus the spot turns inside the lane, each with its overhead
    tail_m: float  # polyline piece after the last spot turn inside the lane (less an arc's most)
    room_in: float  # room an arc has at the lane's start (to its clear point)
    room_out: float  # room an arc has at its end (from its stop point)
    start: Point


@dataclass
class LegTimes:
    """Least driving times between nodes, in seconds; lifts and drops are not included."""

    warehouse: Warehouse
    agv: AgvSpec
    timing: VehicleTiming  # spot turn rate, and whether junction bends are arcs
    _out: dict[str, list[_DirectedLane]] = field(default_factory=dict, init=False, repr=False)
    _from: dict[tuple[str, float], dict[str, float]] = field(
        default_factory=dict, init=False, repr=False
    )

    _into: dict[_State, _DirectedLane] = field(default_factory=dict, init=False, repr=False)
    _after: dict[_State, tuple[float, _Steps]] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        for lane in self.warehouse.lanes.values():
            for start in (lane.a, lane.b):
                directed = self._directed(lane, start)
                self._out.setdefault(start, []).append(directed)
                self._into[(directed.to, lane.id)] = directed

    def overhead_s(self, run_m: float) -> float:
        """Time a stop-to-stop run of `run_m` takes beyond run_m / v (0 for no run)."""
        v, a = self.agv.max_speed_m_s, self.agv.max_accel_m_s2
        if run_m >= v * v / a:
            return v / a
        return 2.0 * math.sqrt(max(0.0, run_m) / a) - run_m / v

    def arrival_heading(self, station: str) -> float:
        """Heading of a vehicle that has just driven into `station` along its access lane."""
        path = _distinct(self.warehouse.access_lane(station).path_from(station))
        return heading_of(path[1], path[0])

    def turn_round_s(self, station: str) -> float:
        """Spot turn a vehicle makes at `station` before it can leave the way it came in."""
        path = _distinct(self.warehouse.access_lane(station).path_from(station))
        return self._turn_s(self.arrival_heading(station), heading_of(path[0], path[1]))

    def seconds(self, source: str, target: str, heading: float | None = None) -> float:
        """Least time from standing at `source` (facing `heading`; by default as if it had just
        arrived there) to standing at `target`; `math.inf` if unreachable."""
        if source == target:
            return 0.0
        if heading is None:
            heading = self.arrival_heading(source)
        key = (source, heading)
        if key not in self._from:
            self._from[key] = self._dijkstra(source, heading)
        return self._from[key].get(target, math.inf)

    def _turn_s(self, incoming: float, outgoing: float) -> float:
        angle = abs(turn_between(incoming, outgoing))
        return angle / self.timing.turn_rate_rad_s if angle > SPOT_TURN else 0.0

    def _dijkstra(self, source: str, heading: float) -> dict[str, float]:
        best: dict[_State, float] = {(source, ""): 0.0}
        arrival: dict[str, float] = {}
        heap: list[tuple[float, _State]] = [(0.0, (source, ""))]
        while heap:
            cost, state = heapq.heappop(heap)
            if cost > best[state]:
                continue
            node, came_by = state
            stop, steps = self._leaving(state) if came_by else (0.0, self._starting(node, heading))
            arrival[node] = min(arrival.get(node, math.inf), cost + stop)
            for nxt, step in steps:
                if cost + step < best.get(nxt, math.inf):
                    best[nxt] = cost + step
                    heapq.heappush(heap, (cost + step, nxt))
        return arrival

    def _leaving(self, state: _State) -> tuple[float, _Steps]:
        """(the stop charged on arriving in `state`, the steps on from it). They depend on the
        lane arrived by only, so each search after the first reuses them instead of fitting
        every junction's arcs again."""
        known = self._after.get(state)
        if known is None:
            came = self._into[state]
            stop = self.overhead_s(came.tail_m)
            steps = []
            for lane in self._out.get(came.to, ()):
                arc = self._arc(came, lane)
                turn = 0.0 if arc else self._turn_s(came.last_heading, lane.first_heading)
                step = lane.inner_s + (turn + stop if turn else 0.0)
                if arc is not None:
                    step -= arc.shortening_m / self.agv.max_speed_m_s
                steps.append(((lane.to, lane.lane.id), step))
            known = self._after[state] = (stop, tuple(steps))
        return known

    def _starting(self, node: str, heading: float) -> _Steps:
        """The steps away from standing at `node` facing `heading`: no arc, no stop before."""
        steps = []
        for lane in self._out.get(node, ()):
            turn = self._turn_s(heading, lane.first_heading)
            steps.append(((lane.to, lane.lane.id), lane.inner_s + turn))
        return tuple(steps)

    def _arc(self, came: _DirectedLane, lane: _DirectedLane) -> Arc | None:
        """The arc WAREHOUSim drives from `came` onto `lane`, if any."""
        return fit_arc(
            lane.start,
            came.last_heading,
            lane.first_heading,
            came.room_out,
            lane.room_in,
            self.agv,
            self.timing,
        )

    def _directed(self, lane: Lane, start: str) -> _DirectedLane:
        path = _distinct(lane.path_from(start))
        headings = [heading_of(p, q) for p, q in zip(path, path[1:], strict=False)]
        inner = lane.length_m / self.agv.max_speed_m_s
        piece = math.dist(path[0], path[1])
        turned = False
        for k in range(1, len(headings)):
            turn = self._turn_s(headings[k - 1], headings[k])
            if turn:
                inner += turn + self.overhead_s(piece)
                piece, turned = 0.0, True
            piece += math.dist(path[k], path[k + 1])
        to = lane.other_end(start)
        marks = LaneGeometry.of(self.warehouse, self.agv, lane.id, start)
        room_in = min(math.dist(path[0], path[1]), marks.clear_s)
        room_out = min(math.dist(path[-2], path[-1]), marks.path.length - marks.stop_s)
        if self.timing.turns == Turns.ARC and not turned:
            piece = max(0.0, piece - 2 * room_in)
        return _DirectedLane(
            lane, to, headings[0], headings[-1], inner, piece, room_in, room_out, path[0]
        )


def _distinct(points: tuple[Point, ...]) -> list[Point]:
    """The polyline without repeated points, as `Track.extend` drives it."""
    out = [points[0]]
    for p in points[1:]:
        if math.dist(p, out[-1]) >= 1e-9:
            out.append(p)
    return out
