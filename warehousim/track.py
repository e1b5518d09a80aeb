"""A vehicle's driven path as one growing path of straights and arcs, addressed by distance
from its start.

Each grant appends the lane geometry it releases. Vertices where the heading turns by more than
`SPOT_TURN` are places where a differential-drive AGV stops and turns on the spot; milder bends
are driven through. With drive-through turns (`Turns.ARC`) the bend where a new lane joins is
rounded by the arc `fit` gives (`warehouse.arc_turn`): the track then is shorter than the
lanes, and `extend` says by how much so that the lane's marks keep their places.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable

from warehouse.arc_turn import Arc, turn_between
from warehouse.model import Point

SPOT_TURN = math.radians(45)

ArcFit = Callable[[Point, float, float, float, float], Arc | None]
"""(corner, heading in, heading out, room before, room after) -> the arc to drive, if any."""

__all__ = ["SPOT_TURN", "ArcFit", "Track", "heading_of", "turn_between"]


def heading_of(p: Point, q: Point) -> float:
    return math.atan2(q[1] - p[1], q[0] - p[0])


class Track:
    def __init__(self, start: Point, heading: float, fit: ArcFit | None = None) -> None:
        self.points: list[Point] = [start]
        self.cumulative: list[float] = [0.0]
        self.start_heading = heading
        self._fit = fit
        self._end_heading = heading
        # distances of the spot turns, in order, and their (heading in, heading out)
        self.turn_points: list[float] = []
        self.spot_turns: dict[float, tuple[float, float]] = {}
        self.arcs: dict[int, Arc] = {}  # index i: the piece from points[i - 1] is this arc
        # the last pose asked for, with the extension it was worked out on: a vehicle standing
        # still is asked the same distance at every check, a big fleet mostly stands still
        self._extensions = 0
        self._last_pose: tuple[float, int, tuple[float, float, float]] | None = None

    @property
    def length(self) -> float:
        return self.cumulative[-1]

    @property
    def end(self) -> Point:
        return self.points[-1]

    def end_heading(self) -> float:
        return self._end_heading

    def extend(
        self, points: tuple[Point, ...] | list[Point], room_in: float = 0.0, room_out: float = 0.0
    ) -> float:
        """Append points; the first may repeat the current end (it is then skipped).

        The bend at the current end may be rounded into an arc that starts at most `room_in`
        before it and ends at most `room_out` after it; returns how much shorter that makes the
        track than the polyline (0 without an arc)."""
        self._extensions += 1
        joint = True
        shortening = 0.0
        for point in points:
            if math.dist(point, self.end) < 1e-9:
                continue
            incoming = self.end_heading()
            outgoing = heading_of(self.end, point)
            if joint and (arc := self._arc(incoming, outgoing, room_in, room_out, point)):
                self._round(arc)
                shortening = arc.shortening_m
                joint = False
                if math.dist(point, self.end) >= 1e-9:
                    self._append(point, None, outgoing)
                continue
            joint = False
            if abs(turn_between(incoming, outgoing)) > SPOT_TURN:
                self.turn_points.append(self.length)
                self.spot_turns[self.length] = (incoming, outgoing)
            self._append(point, None, outgoing)
        return shortening

    def _arc(
        self, incoming: float, outgoing: float, room_in: float, room_out: float, point: Point
    ) -> Arc | None:
        if self._fit is None or len(self.points) < 2 or len(self.points) - 1 in self.arcs:
            return None
        last = self.cumulative[-1] - self.cumulative[-2]
        if self.turn_points and self.turn_points[-1] > self.length - 1e-9:
            return None
        room = min(room_in, last)
        return self._fit(
            self.end, incoming, outgoing, room, min(room_out, math.dist(self.end, point))
        )

    def _round(self, arc: Arc) -> None:
        """Move the end back to where the arc starts and append the arc."""
        back = arc.tangent_m
        if self.cumulative[-1] - self.cumulative[-2] <= back + 1e-9:
            self.points.pop()
            self.cumulative.pop()
        else:
            self.points[-1] = arc.start
            self.cumulative[-1] -= back
        self._append(arc.end, arc, arc.heading_in + arc.bend)

    def _append(self, point: Point, arc: Arc | None, heading: float) -> None:
        step = arc.length if arc is not None else math.dist(self.end, point)
        self.cumulative.append(self.length + step)
        self.points.append(point)
        if arc is not None:
            self.arcs[len(self.points) - 1] = arc
        self._end_heading = heading

    def caps(
        self, start: float, end: float, lateral_accel: float, vmax: float
    ) -> list[tuple[float, float, float]]:
        """(from, to, speed) of the arcs between distances `start` and `end`."""
        out = []
        for i, arc in self.arcs.items():
            lo, hi = self.cumulative[i - 1], self.cumulative[i]
            if hi > start and lo < end:
                out.append((lo, hi, arc.speed_m_s(lateral_accel, vmax)))
        return out

    def arc_at(self, s: float) -> Arc | None:
        """The arc the track follows at distance s, if it is on one."""
        if len(self.points) < 2 or not self.arcs:
            return None
        i = min(max(1, bisect.bisect_left(self.cumulative, s)), len(self.points) - 1)
        return self.arcs.get(i)

    def pose_at(self, s: float) -> tuple[float, float, float]:
        """(x, y, heading) at distance s; heading is the segment's direction or the arc's
        tangent."""
        last = self._last_pose
        if last is not None and last[0] == s and last[1] == self._extensions:
            return last[2]
        pose = self._pose_at(s)
        self._last_pose = (s, self._extensions, pose)
        return pose

    def _pose_at(self, s: float) -> tuple[float, float, float]:
        if len(self.points) < 2:
            return (*self.points[0], self.start_heading)
        s = min(max(s, 0.0), self.length)
        i = max(1, bisect.bisect_left(self.cumulative, s))
        i = min(i, len(self.points) - 1)
        arc = self.arcs.get(i)
        if arc is not None:
            return arc.pose(s - self.cumulative[i - 1])
        p, q = self.points[i - 1], self.points[i]
        seg = self.cumulative[i] - self.cumulative[i - 1]
        f = 0.0 if seg <= 0 else (s - self.cumulative[i - 1]) / seg
        x = p[0] + f * (q[0] - p[0])
        y = p[1] + f * (q[1] - p[1])
        return (x, y, heading_of(p, q))
