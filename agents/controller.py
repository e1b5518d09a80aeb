"""Motion control for a differential-drive AGV following a released polyline.

Pure and clock-free: `command(pose, speed, dt)` turns a pose and a measured speed into wheel
speeds, so the same controller drives the pymunk AGV, a test double or a real robot.

- Speed: a trapezoidal profile limited by `max_accel_m_s2`. Every vertex of the path has a
  speed it may be passed at (full speed on a straight, less at a bend, zero at a sharp corner
  and at the final released waypoint); the vehicle brakes so it never exceeds any of them, which
  makes it stop exactly at the final waypoint and never pass it.
- Heading: pure pursuit towards a point one lookahead ahead along the path. The lookahead never
  rounds a corner the vehicle must stop at (it runs on straight past it instead), so the vehicle
  drives into such a corner on the lane, stops, turns on the spot and drives on.
- `extend()` only adds vertices ahead; the profile is recomputed every step, so an extension
  that arrives before braking had to start causes no slow-down at the old end.
- Drive-through turns (`VehicleTiming.turns` = arc): the bend at the first waypoint of an
  extension, between the last waypoint released before and the second one of the extension,
  is rounded into the arc `warehouse.arc_turn` fits there, sampled as a fine polyline whose
  vertices may be passed at most at the arc's sqrt(a_lat r); the lookahead shrinks near an arc
  so that pure pursuit keeps to it. That is the junction a "cross" grant starts at (its first
  leg begins at the node, the leg before ended at the stop point), so the corner is cut only
  once the lane after it is granted, as in WAREHOUSim; bends inside a release (inside a lane)
  and at its last waypoint stay corners, as do sharper bends. `extend(..., round_join=d)`
  rounds the bend at the last waypoint released before as well, while the vehicle can still
  slow to the arc, with the radius cut so that the arc passes within d of that waypoint: a
  VDA 5050 release ends at the junction node, the next edge starts one, and the node counts
  as traversed only if the vehicle comes within its `allowedDeviationXy`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import replace
from itertools import pairwise

from warehouse.agv import AGV, AgvSpec, VehicleTiming
from warehouse.arc_turn import MIN_RADIUS_M, Arc, fit_arc

TURN_ON_SPOT_RAD = math.radians(45)  # heading error above which the vehicle turns in place
# from rest a smaller error is turned out on the spot too: an arc started standing still would
# leave a short path off its line (0.75 rad over 1 m ended 7 cm off the last waypoint)
TURN_FROM_REST_RAD = math.radians(15)
ALIGNED_RAD = math.radians(1)  # a turn on the spot ends when the error is below this
GENTLE_RAD = math.radians(2)  # bends below this are passed at full speed
MIN_BEND_SPEED_FRACTION = 0.15  # of max speed, for a bend just under TURN_ON_SPOT_RAD
ARRIVED_M = 0.005  # a vertex counts as reached this close (along the path)
STOPPED_M_S = 0.01
SAME_POINT_M = 1e-3  # consecutive waypoints closer than this are one waypoint
START_SNAP_M = 0.05  # a first waypoint this close to the vehicle is where it already is
LOOKAHEAD_MIN_M = 0.3
LOOKAHEAD_S = 0.4  # lookahead grows by this many seconds of travel
ARC_STEP_RAD = math.radians(5)  # an arc is sampled every this much of turning
ARC_LOOKAHEAD_M = 0.25  # lookahead on and just before an arc

Point = tuple[float, float]
Vertex = tuple[Point, float]  # a waypoint and the speed it may be passed at (inf: any)


class PathFollower:
    """Follows released waypoints (metres) and answers wheel speeds (rad/s) for each step."""

    def __init__(self, agv: AgvSpec = AGV, timing: VehicleTiming | None = None) -> None:
        self._agv = agv
        self._timing = timing or VehicleTiming()
        self._path: _Path | None = None
        self._pending: list[Vertex] = []
        self._last: Point | None = None  # the last waypoint released, while it is still ahead
        self._seg = 0
        self._s = 0.0
        self._speed = 0.0
        self._omega = 0.0
        self._spin_dir = 0.0  # 0 while driving; +-1 while turning on the spot
        self._stopping = False  # stop() called; the path is cut at the next command()
        self._at: Point | None = None  # where the vehicle was at the last command()
        self._dt = 0.0  # the step of the last command()

    def set_path(self, waypoints: Iterable[Point]) -> None:
        """Drive from wherever the vehicle is through `waypoints`, dropping any earlier path."""
        self._path = None
        self._last = None
        self._pending = self._rounded(_points(waypoints))
        self._seg = 0
        self._s = 0.0
        self._spin_dir = 0.0
        self._stopping = False

    def extend(self, waypoints: Iterable[Point], round_join: float = 0.0) -> float:
        """Append newly released waypoints to the path being driven (or start one); returns
        how much longer that makes the path beyond the last waypoint released before (its
        corners rounded into arcs). `round_join` > 0: the bend at that last waypoint may be
        rounded too, by an arc passing within `round_join` metres of it, if the vehicle can
        still slow to the arc before it (VDA 5050 releases end at nodes, so the lane after a
        junction starts a release of its own)."""
        points = _points(waypoints)
        joined = self._round_join(points, round_join) if round_join > 0 else 0.0
        before = self._last
        vertices = self._rounded(points)
        if self._path is None or self._stopping:
            self._pending.extend(vertices)
        else:
            self._path.append(vertices)
        points = [p for p, _ in vertices] if before is None else [before, *(p for p, _ in vertices)]
        return sum(math.dist(a, b) for a, b in pairwise(points)) + joined

    def _round_join(self, points: list[Point], within_m: float) -> float:
        """Replace the last waypoint released by the arc through its bend towards `points`,
        where one fits within `within_m` of it and the vehicle has not come too near to drive
        it; returns how much longer the path to the arc's end is than it was to the corner."""
        corner = self._last
        nxt = next((p for p in points if corner and math.dist(p, corner) >= SAME_POINT_M), None)
        if corner is None or nxt is None or self._stopping:
            return 0.0
        path, pending = self._path, self._pending
        if path is None and pending:
            earlier = pending[-2][0] if len(pending) > 1 else self._at
        elif path is not None and not pending and len(path.points) > 1:
            earlier = path.points[-2]
        else:
            return 0.0
        if earlier is None or math.dist(earlier, corner) < SAME_POINT_M:
            return 0.0
        fitted = self._arc_through(earlier, corner, nxt, within_m)
        if fitted is None:
            return 0.0
        arc, samples = fitted
        cap = samples[0][1]
        if path is None:
            pending[-1:] = samples
        else:
            start = path.length - arc.tangent_m
            # braking room, less the step the measured speed still drives (see _current_path)
            gap = start - self._s - 1.5 * max(self._speed, 0.0) * self._dt
            if gap < 0 or self._speed**2 > cap**2 + 2 * self._agv.max_accel_m_s2 * gap:
                return 0.0  # too near or too fast to slow to the arc: the corner stays a stop
            path.truncate(start)
            path.append(samples)
        self._last = samples[-1][0]
        sampled = sum(math.dist(a, b) for (a, _), (b, _) in pairwise(samples))
        return sampled - arc.tangent_m

    def stop(self) -> None:
        """Brake at the acceleration limit now and forget the rest of the path."""
        self._pending = []
        self._last = None
        self._stopping = self._path is not None

    def _rounded(self, points: list[Point]) -> list[Vertex]:
        """`points` as vertices, the bend at the first of them (coming from the last waypoint
        released before) replaced by the sampled arc where one fits."""
        out: list[Vertex] = []
        prev = self._last
        for k, point in enumerate(points):
            if prev is not None and math.dist(prev, point) < SAME_POINT_M:
                continue
            nxt = points[k + 1] if k + 1 < len(points) else None
            fitted = None
            if (
                k == 0
                and prev is not None
                and nxt is not None
                and math.dist(point, nxt) >= SAME_POINT_M
            ):
                fitted = self._arc_through(prev, point, nxt)
            if fitted is None:
                out.append((point, math.inf))
                prev = point
                continue
            out.extend(fitted[1])
            prev = out[-1][0]
        if out:
            self._last = out[-1][0]
        return out

    def _arc_through(
        self, prev: Point, corner: Point, nxt: Point, within_m: float = math.inf
    ) -> tuple[Arc, list[Vertex]] | None:
        """The arc `warehouse.arc_turn` fits into the bend prev-corner-nxt, narrowed so that
        the vehicle is within `within_m` of the corner from the arc's middle (its nearest
        point) to where it counts as having reached the corner (`tangent_m` into the arc, as
        far as the corner was), or None where no arc fits; and it sampled as a fine polyline
        passed at most at the arc's speed."""
        arc = fit_arc(
            corner,
            math.atan2(corner[1] - prev[1], corner[0] - prev[0]),
            math.atan2(nxt[1] - corner[1], nxt[0] - corner[0]),
            math.dist(prev, corner),
            math.dist(corner, nxt),
            self._agv,
            self._timing,
        )
        if arc is None:
            return None
        # tangent_m into an arc of radius 1 the vehicle has turned by t = tan(phi / 2) radians
        t = math.tan(abs(arc.bend) / 2)
        widest = within_m / math.hypot(math.sin(t) - t, 1 - math.cos(t))
        if arc.radius > widest:
            if widest < MIN_RADIUS_M:
                return None
            arc = replace(arc, radius=widest)
        cap = arc.speed_m_s(self._timing.lateral_accel_m_s2, self._agv.max_speed_m_s)
        steps = max(2, math.ceil(abs(arc.bend) / ARC_STEP_RAD))
        return arc, [(arc.pose(arc.length * i / steps)[:2], cap) for i in range(steps + 1)]

    @property
    def done(self) -> bool:
        """Nothing left to drive and the vehicle stands still."""
        return self._path is None and not self._pending and abs(self._speed) < STOPPED_M_S

    @property
    def remaining_m(self) -> float:
        """Distance along the path to the final released waypoint."""
        if self._path is not None:
            return max(self._path.length - self._s, 0.0)
        return sum(math.dist(a, b) for (a, _), (b, _) in pairwise(self._pending))

    def command(
        self, pose: tuple[float, float, float], speed: float, dt: float
    ) -> tuple[float, float]:
        """Wheel speeds (left, right) in rad/s for the next `dt` seconds."""
        x, y, theta = pose
        self._speed = speed
        self._at = (x, y)
        self._dt = dt
        path = self._current_path(x, y, speed, dt)
        if path is None:
            return self._wheels(max(speed - self._agv.max_accel_m_s2 * dt, 0.0), 0.0)
        if path.length - self._s < ARRIVED_M and abs(speed) < STOPPED_M_S:
            self._path = None
            self._spin_dir = 0.0
            return self._wheels(0.0, 0.0)
        lookahead = LOOKAHEAD_MIN_M + LOOKAHEAD_S * abs(speed)
        if path.capped_within(self._s, self._seg, lookahead):
            lookahead = ARC_LOOKAHEAD_M
        tx, ty = path.lookahead(self._s, self._seg, lookahead)
        alpha = _wrap(math.atan2(ty - y, tx - x) - theta)
        resting = abs(speed) < STOPPED_M_S
        if self._spin_dir == 0.0 and abs(alpha) > (
            TURN_FROM_REST_RAD if resting else TURN_ON_SPOT_RAD
        ):
            self._spin_dir = math.copysign(1.0, alpha)
        if self._spin_dir != 0.0 and abs(alpha) < ALIGNED_RAD:
            self._spin_dir = 0.0
        if self._spin_dir != 0.0:
            return self._turn_on_spot(alpha, speed, dt)
        return self._pursue(path, alpha, math.hypot(tx - x, ty - y), speed, dt)

    def _current_path(self, x: float, y: float, speed: float, dt: float) -> _Path | None:
        """The path to drive this step: started, located on, cut short by a stop, extended."""
        if self._path is None and self._pending:
            self._start_path(x, y)
        path = self._path
        if path is None:
            return None
        self._seg, self._s = path.locate(x, y, self._seg)
        if self._stopping:
            # cut where braking from `speed` ends, counting the step the measured speed still
            # drives before the next command acts (see _Path.speed_limit)
            self._stopping = False
            v = max(speed, 0.0)
            path.truncate(self._s + 1.5 * v * dt + v * v / (2 * self._agv.max_accel_m_s2))
            path.append(self._pending)
            self._pending = []
        if len(path.points) < 2:
            self._path = None
            return None
        self._seg = min(self._seg, len(path.points) - 2)
        return path

    def _start_path(self, x: float, y: float) -> None:
        points = self._pending
        self._pending = []
        while points and math.dist(points[0][0], (x, y)) < START_SNAP_M:
            points = points[1:]
        self._path = _Path([((x, y), math.inf), *points], self._agv) if points else None
        self._seg = 0
        self._s = 0.0

    def _pursue(
        self, path: _Path, alpha: float, distance: float, speed: float, dt: float
    ) -> tuple[float, float]:
        """Pure pursuit: an arc through the lookahead point, at the speed the profile allows."""
        agv = self._agv
        curvature = 2 * math.sin(alpha) / max(distance, 1e-6)
        wheel_cap = agv.max_speed_m_s / (1 + abs(curvature) * agv.track_width_m / 2)
        # the speed measured now still carries the vehicle one step before a new one acts
        ahead = self._s + max(speed, 0.0) * dt
        target = min(path.speed_limit(ahead, self._seg, dt), wheel_cap) * math.cos(alpha)
        v = max(min(target, max(speed, 0.0) + agv.max_accel_m_s2 * dt), 0.0)
        return self._wheels(v, self._ramp_omega(v * curvature, dt))

    def _turn_on_spot(self, alpha: float, speed: float, dt: float) -> tuple[float, float]:
        """Brake to a halt while turning towards the path, the turn rate ramped both ways."""
        agv = self._agv
        error = alpha if abs(alpha) < math.pi / 2 else self._spin_dir * abs(alpha)
        angular_accel = 2 * agv.max_accel_m_s2 / agv.track_width_m
        rate = min(
            agv.max_turn_rate_rad_s, math.sqrt(2 * angular_accel * abs(error)), abs(error) / dt
        )
        v = max(speed - agv.max_accel_m_s2 * dt, 0.0)
        return self._wheels(v, self._ramp_omega(math.copysign(rate, error), dt))

    def _ramp_omega(self, omega: float, dt: float) -> float:
        step = 2 * self._agv.max_accel_m_s2 / self._agv.track_width_m * dt
        self._omega = max(self._omega - step, min(self._omega + step, omega))
        return self._omega

    def _wheels(self, v: float, omega: float) -> tuple[float, float]:
        """Differential drive: both wheels scaled down together if one would exceed its limit."""
        agv = self._agv
        if omega == 0.0:
            self._omega = 0.0
        half_track = agv.track_width_m / 2
        left = (v - omega * half_track) / agv.wheel_radius_m
        right = (v + omega * half_track) / agv.wheel_radius_m
        scale = max(abs(left), abs(right)) / agv.max_wheel_speed_rad_s
        if scale > 1.0:
            left, right = left / scale, right / scale
        return (left, right)


class _Path:
    """A polyline with arc lengths and, per vertex, the speed it may be passed at."""

    def __init__(self, points: list[Vertex], agv: AgvSpec) -> None:
        self._agv = agv
        self.points: list[Point] = [points[0][0]]
        self.arc: list[float] = [0.0]
        self.vmax: list[float] = [agv.max_speed_m_s]
        self.cap: list[float] = [math.inf]  # an arc's speed limit at its vertices
        self.append(points[1:])

    @property
    def length(self) -> float:
        return self.arc[-1]

    def append(self, points: list[Vertex]) -> None:
        first_new = len(self.points)
        for p, cap in points:
            if math.dist(p, self.points[-1]) >= SAME_POINT_M:
                self.arc.append(self.arc[-1] + math.dist(p, self.points[-1]))
                self.points.append(p)
                self.vmax.append(0.0)
                self.cap.append(cap)
        for j in range(max(first_new - 1, 1), len(self.points) - 1):
            self.vmax[j] = self._bend_speed(j)

    def capped_within(self, s: float, seg: int, distance: float) -> bool:
        """Whether an arc's vertex lies ahead within `distance` (or the vehicle is on one)."""
        j = seg
        while j < len(self.points) and self.arc[j] <= s + distance:
            if math.isfinite(self.cap[j]) and self.arc[j] >= s - distance:
                return True
            j += 1
        return False

    def truncate(self, s: float) -> None:
        """End the path at arc length `s` (no-op beyond its end)."""
        if s >= self.length:
            return
        j = next(i for i in range(1, len(self.arc)) if self.arc[i] > s)
        point = self.point_on(j - 1, s)
        cap = self.cap[j]
        del self.points[j:], self.arc[j:], self.vmax[j:], self.cap[j:]
        if s - self.arc[-1] >= SAME_POINT_M:
            self.points.append(point)
            self.arc.append(s)
            self.vmax.append(0.0)
            self.cap.append(cap)
        self.vmax[-1] = 0.0

    def locate(self, x: float, y: float, seg: int) -> tuple[int, float]:
        """(segment, arc length) of the vehicle, moving only forward from segment `seg`.

        A vertex the vehicle must stop at is only passed once reached, so a path that doubles
        back on itself (a U-turn at a station) is never short-cut by the nearer return leg.
        """
        last = len(self.points) - 2
        if last < 0:
            return 0, 0.0
        while seg < last:
            t, d = self._project(seg, x, y)
            if (1 - t) * self._seg_len(seg) <= ARRIVED_M:
                seg += 1
                continue
            if self.vmax[seg + 1] > 0:
                t_next, d_next = self._project(seg + 1, x, y)
                if d_next < d and t_next > 0:
                    seg += 1
                    continue
            break
        t, _ = self._project(seg, x, y)
        t = max(t, 0.0) if seg == last else min(max(t, 0.0), 1.0)
        return seg, self.arc[seg] + t * self._seg_len(seg)

    def speed_limit(self, s: float, seg: int, dt: float) -> float:
        """Fastest speed from which every vertex ahead can still be met at its own limit.

        `s` is where the vehicle will be when the commanded speed takes effect.
        """
        accel = self._agv.max_accel_m_s2
        half_step = accel * dt / 2
        best = self._agv.max_speed_m_s
        horizon = best**2 / (2 * accel)
        for j in range(seg + 1, len(self.points)):
            gap = max(self.arc[j] - s, 0.0)
            # the discrete-time braking curve: slowing by accel*dt per step from here meets
            # vmax[j] exactly at the vertex (the continuous sqrt(2 a d) overshoots at the end)
            limit = math.sqrt(half_step**2 + self.vmax[j] ** 2 + 2 * accel * gap) - half_step
            best = min(best, limit)
            if self.vmax[j] == 0.0:
                break
            if gap > horizon:
                break
        return best

    def lookahead(self, s: float, seg: int, distance: float) -> Point:
        """The point `distance` ahead along the path, but straight on past a stop vertex."""
        target = s + distance
        j = seg + 1
        while j < len(self.points) - 1 and self.vmax[j] > 0 and self.arc[j] < target:
            j += 1
        if self.arc[j] >= target:
            return self.point_on(j - 1, target)
        (ax, ay), (bx, by) = self.points[j - 1], self.points[j]
        over = (target - self.arc[j]) / self._seg_len(j - 1)
        return (bx + (bx - ax) * over, by + (by - ay) * over)

    def point_on(self, seg: int, s: float) -> Point:
        (ax, ay), (bx, by) = self.points[seg], self.points[seg + 1]
        t = (s - self.arc[seg]) / self._seg_len(seg)
        return (ax + (bx - ax) * t, ay + (by - ay) * t)

    def _seg_len(self, seg: int) -> float:
        return self.arc[seg + 1] - self.arc[seg]

    def _project(self, seg: int, x: float, y: float) -> tuple[float, float]:
        """Unclamped parameter of the foot point on segment `seg`, and distance to the segment."""
        (ax, ay), (bx, by) = self.points[seg], self.points[seg + 1]
        dx, dy = bx - ax, by - ay
        t = ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)
        c = min(max(t, 0.0), 1.0)
        return t, math.hypot(x - ax - c * dx, y - ay - c * dy)

    def _bend_speed(self, j: int) -> float:
        (ax, ay), (bx, by), (cx, cy) = self.points[j - 1], self.points[j], self.points[j + 1]
        bend = abs(_wrap(math.atan2(cy - by, cx - bx) - math.atan2(by - ay, bx - ax)))
        top = min(self._agv.max_speed_m_s, self.cap[j])
        if bend > TURN_ON_SPOT_RAD:
            return 0.0
        if bend < GENTLE_RAD or math.isfinite(self.cap[j]):
            return top
        return top * max(MIN_BEND_SPEED_FRACTION, 1 - bend / TURN_ON_SPOT_RAD)


def _points(waypoints: Iterable[Point]) -> list[Point]:
    points = [(float(x), float(y)) for x, y in waypoints]
    for p in points:
        if not all(math.isfinite(c) for c in p):
            raise ValueError(f"waypoint {p!r} is not two finite numbers")
    return points


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))
