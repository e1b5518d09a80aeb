"""A virtual vehicle of WAREHOUSim: follows released lanes with an exact speed profile.

It drives only what the supervisor released, stops where a differential drive would turn on
the spot (with drive-through turns it rounds a junction bend into an arc between the stop point
before the junction and the clear point after it, at most sqrt(a_lat r) fast: the arc is on the
track only once the lane after it is granted), keeps one slot behind the vehicle ahead on its
lane (the engine sets how far, from the convoy), and tells the engine when it passes the marks
the supervisor cares about (node cleared, in front of a node, arrived). Where they lie on a
lane comes from the lane's `LaneGeometry`, as for the live service's legs. All times are
simulation seconds; the engine asks `next_wake()` and calls `wake(t)`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from server.core.motion.convoy import release_target
from server.core.motion.legs import LaneGeometry
from server.core.motion.marks import Mark, MarkKind, PlacedMark
from warehouse.agv import AgvSpec, VehicleTiming
from warehousim.kinematics import Profile
from warehousim.track import Track, turn_between

Passed = Mark | Literal["lifted", "dropped"]
"""What a wake-up reports: a mark passed, or a lift or drop finished."""


@dataclass
class SimVehicle:
    id: str
    dock: str
    track: Track
    agv: AgvSpec
    timing: VehicleTiming
    profile: Profile = field(init=False)
    release_end: float = 0.0
    release_node: str = ""  # node the released path leads to (stop in front of it / enter it)
    release_approach: float = 0.0  # where the front vehicle asks for the node it is released to
    ahead: int = 0  # vehicles physically ahead on the current lane
    leader_limit: float = math.inf  # a slot behind where the vehicle ahead was last seen
    follow_check: float | None = None  # when to look at a moving leader again
    marks: list[PlacedMark] = field(default_factory=list)  # "cleared" marks ahead, in order
    turns_taken: int = 0  # spot turns are taken in track order, never skipped
    turning: tuple[float, float, float, float] | None = None  # (t0, t1, heading from, to)
    action: tuple[str, float] | None = None  # ("lift" | "drop", end time)
    in_front_sent: bool = True
    arrived_sent: bool = True
    settled: bool = True  # the end of the current profile has been dealt with
    _lane: LaneGeometry | None = None  # the lane last released (its stop point bounds an arc)

    def __post_init__(self) -> None:
        self.profile = Profile(0.0, 0.0, 0.0, ())

    # --- state at time t ---------------------------------------------------------------
    def s(self, t: float) -> float:
        return self.profile.s(t)

    def pose(self, t: float) -> tuple[float, float, float]:
        s = self.s(t)
        x, y, heading = self.track.pose_at(s)
        if self.turning is not None:
            t0, t1, h0, h1 = self.turning
            f = min(1.0, max(0.0, (t - t0) / max(t1 - t0, 1e-9)))
            heading = h0 + f * turn_between(h0, h1)
        elif self.turns_taken and abs(self.track.turn_points[self.turns_taken - 1] - s) < 1e-6:
            heading = self.track.spot_turns[self.track.turn_points[self.turns_taken - 1]][1]
        return x, y, heading

    # --- commands ----------------------------------------------------------------------
    def release_lane(self, t: float, geometry: LaneGeometry) -> None:
        """A grant onto a lane: the track grows by it, released up to its stop point, and its
        body clears the node it leaves at the clear point."""
        start = self.track.length
        came = self._lane
        room_in = came.path.length - came.stop_s if came and came.to == geometry.via else 0.0
        start -= self.track.extend(geometry.path.coords, room_in, geometry.clear_s)
        self._lane = geometry
        mark = (start + geometry.clear_s, (MarkKind.CLEARED, geometry.via))
        self.release_approach = start + geometry.approach_s
        self._release(t, start + geometry.stop_s, geometry.to, False, [mark])

    def release_station(self, t: float, station: str) -> None:
        """An "enter" grant: on to the end of the access lane, the station's centre."""
        self._release(t, self.track.length, station, True, [])

    def _release(
        self, t: float, end: float, node: str, enters_station: bool, marks: list[PlacedMark]
    ) -> None:
        s_before = self.s(t)
        self.release_end = end
        self.release_node = node
        self.in_front_sent = enters_station
        self.arrived_sent = not enters_station
        self.marks += marks
        self.retarget(t, s_before)

    def start_action(self, t: float, kind: Literal["lift", "drop"]) -> None:
        duration = self.timing.lift_s if kind == "lift" else self.timing.drop_s
        self.action = (kind, t + duration)

    def retarget(self, t: float, s_now: float | None = None) -> None:
        """Recompute the profile from the current motion towards the nearest stop."""
        if self.turning is not None:
            return
        s_now = self.s(t) if s_now is None else s_now
        v_now = self.profile.v(t)
        target = release_target(s_now, self.release_end, self.leader_limit)
        turn = self._pending_turn()
        if turn is not None and abs(turn - s_now) < 1e-6 and v_now < 1e-6 and target > s_now:
            self._start_turn(t, turn)
            return
        if turn is not None:
            target = min(target, turn)
        vmax = self.agv.max_speed_m_s
        caps = self.track.caps(s_now, target, self.timing.lateral_accel_m_s2, vmax)
        self.profile = Profile.stop_at(t, s_now, v_now, target, vmax, self.agv.max_accel_m_s2, caps)
        self.settled = not self.profile.phases

    def _start_turn(self, t: float, at: float) -> None:
        incoming, outgoing = self.track.spot_turns[at]
        duration = abs(turn_between(incoming, outgoing)) / self.timing.turn_rate_rad_s
        self.turning = (t, t + duration, incoming, outgoing)
        self.turns_taken += 1
        self.profile = Profile(t, at, at, ())
        self.settled = True

    def _pending_turn(self) -> float | None:
        turns = self.track.turn_points
        return turns[self.turns_taken] if self.turns_taken < len(turns) else None

    # --- events ------------------------------------------------------------------------
    def next_wake(self, t: float) -> float | None:
        times: list[float] = []
        if self.follow_check is not None:
            times.append(self.follow_check)
        if self.action is not None:
            times.append(self.action[1])
        if self.turning is not None:
            times.append(self.turning[1])
        elif not self.settled:
            times.append(self.profile.end_time)
        for s, _mark in self.marks:
            at = self.profile.time_at(s)
            if at is not None:
                times.append(at)
                break
        if not self.in_front_sent and self.ahead == 0 and not self.marks:
            approach = self.release_approach
            at = t if self.s(t) >= approach - 1e-6 else self.profile.time_at(approach)
            if at is not None:
                times.append(at)
        future = [x for x in times if x >= t - 1e-9]
        return max(t, min(future)) if future else None

    def wake(self, t: float) -> list[Passed]:
        """Advance to time t; returns the marks passed (cleared, in_front, arrived) and the
        lift or drop finished, in the order they happened."""
        out: list[Passed] = []
        if self.follow_check is not None and self.follow_check <= t + 1e-9:
            self.follow_check = None
        if self.action is not None and self.action[1] <= t + 1e-9:
            kind, _ = self.action
            self.action = None
            out.append("lifted" if kind == "lift" else "dropped")
        if self.turning is not None and self.turning[1] <= t + 1e-9:
            self.turning = None
            self.retarget(t)
        s_now = self.s(t)
        while self.marks and self.marks[0][0] <= s_now + 1e-6:
            out.append(self.marks.pop(0)[1])
        stopped = not self.profile.phases or self.profile.end_time <= t + 1e-9
        if stopped:
            self.settled = True
            self.retarget(t)
        if (
            not self.arrived_sent
            and self.turning is None
            and abs(s_now - self.release_end) < 1e-6
            and not self.marks
        ):
            self.arrived_sent = True
            out.append((MarkKind.ARRIVED, self.release_node))
        close = s_now >= self.release_approach - 1e-6
        if not self.in_front_sent and self.ahead == 0 and not self.marks and close:
            self.in_front_sent = True
            out.append((MarkKind.IN_FRONT, self.release_node))
        return out
