"""A vehicle's driven path as one growing polyline, addressed by distance from its start.

Each grant appends the lane geometry it releases. Vertices where the heading turns by more than
`SPOT_TURN` are places where a differential-drive AGV stops and turns on the spot; milder bends
are driven through.
"""

from __future__ import annotations

import bisect
import math

from warehouse.model import Point

SPOT_TURN = math.radians(45)


def heading_of(p: Point, q: Point) -> float:
    return math.atan2(q[1] - p[1], q[0] - p[0])


def turn_between(a: float, b: float) -> float:
    """Signed smallest rotation from heading a to heading b, in (-pi, pi]."""
    d = (b - a + math.pi) % (2 * math.pi) - math.pi
    return math.pi if d == -math.pi else d


class Track:
    def __init__(self, start: Point, heading: float) -> None:
        self.points: list[Point] = [start]
        self.cumulative: list[float] = [0.0]
        self.start_heading = heading
        # distances of the spot turns, in order, and their (heading in, heading out)
        self.turn_points: list[float] = []
        self.spot_turns: dict[float, tuple[float, float]] = {}

    @property
    def length(self) -> float:
        return self.cumulative[-1]

    @property
    def end(self) -> Point:
        return self.points[-1]

    def end_heading(self) -> float:
        if len(self.points) < 2:
            return self.start_heading
        return heading_of(self.points[-2], self.points[-1])

    def extend(self, points: tuple[Point, ...] | list[Point]) -> None:
        """Append points; the first may repeat the current end (it is then skipped)."""
        for point in points:
            if math.dist(point, self.end) < 1e-9:
                continue
            incoming = self.end_heading()
            outgoing = heading_of(self.end, point)
            if abs(turn_between(incoming, outgoing)) > SPOT_TURN:
                self.turn_points.append(self.length)
                self.spot_turns[self.length] = (incoming, outgoing)
            self.cumulative.append(self.length + math.dist(self.end, point))
            self.points.append(point)

    def pose_at(self, s: float) -> tuple[float, float, float]:
        """(x, y, heading) at distance s; heading is the segment's direction."""
        if len(self.points) < 2:
            return (*self.points[0], self.start_heading)
        s = min(max(s, 0.0), self.length)
        i = max(1, bisect.bisect_left(self.cumulative, s))
        i = min(i, len(self.points) - 1)
        p, q = self.points[i - 1], self.points[i]
        seg = self.cumulative[i] - self.cumulative[i - 1]
        f = 0.0 if seg <= 0 else (s - self.cumulative[i - 1]) / seg
        x = p[0] + f * (q[0] - p[0])
        y = p[1] + f * (q[1] - p[1])
        return (x, y, heading_of(p, q))
