"""What each vehicle has been released, and who is physically on which lane (sans-I/O).

The core's abstract state moves a vehicle onto its next lane the moment it is granted; the
body follows later. This keeps the physical side the legs need: the lane a vehicle is driving,
how far it has been released and reached, and the vehicles on each lane front first (a vehicle
is on a lane from its grant until it clears the node at the lane's end or enters the station;
`server.core.motion.convoy` keeps that, as for WAREHOUSim). A follower is released no further
than one slot behind where the vehicle just ahead of it was last seen (its latest POSE on that
lane, or the lane start before one arrives). Each POSE of that vehicle moves the follower up
again, and so does the vehicle leaving the lane.

A vehicle on a new connection has forgotten what it was released (a supervisor restart, its own
restart, a dropped link): `resume` checks its first POSE against what the core says it holds
and releases the rest of its current grant from where it stands, reporting the marks it passed
while nobody listened. A pose that does not fit the claim raises `Misplaced`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from shapely.geometry import Point as ShapelyPoint

from protocol import Pose
from server.core import commands as cmd
from server.core import events as ev
from server.core.motion.convoy import Convoy, follow_limit, release_target
from server.core.motion.legs import (
    EPS,
    LaneGeometries,
    LaneGeometry,
    Leg,
    enter_leg,
    lane_legs,
    lane_marks,
    split,
)
from server.core.motion.marks import Mark, MarkKind, PlacedMark
from server.core.scheduling.fleet_state import OnLane, Position
from warehouse.agv import AgvSpec
from warehouse.model import Point, Warehouse

Release = tuple[str, Leg]
"""A leg to send to a vehicle."""

ON_LANE_M = 0.5
"""A resuming vehicle this far from the lane it holds (or a station from its centre) is off it."""

FOLLOW_STEP_M = 0.2
"""A follower held back by the vehicle ahead gets a new leg once it may go this much further
(or as far as its slot, or over a mark): one GOTO per step, not one per POSE."""


Foreign = cmd.Proceed | ev.Cleared | ev.Arrived | Pose
"""What one vehicle adapter hears of another's vehicles (`VehicleAdapter.observe_foreign`):
their grants, the nodes they clear, the stations they enter, their poses."""


@dataclass
class LaneTrack:
    geometry: LaneGeometry
    released_s: float
    open_leg: Leg | None = None  # the last leg sent and not yet DONE
    in_front_due: bool = False  # the "in_front" mark has been placed or reported
    pending: list[PlacedMark] = field(default_factory=list)  # marks past released_s
    entry: tuple[Point, ...] = ()  # where the first leg starts (a node centre), until it is sent


@dataclass(frozen=True)
class HeldLane:
    """A lane a vehicle holds, in its direction of travel (`via` and `to` are None for a tail
    lane whose direction is no longer known)."""

    via: str | None
    lane: str
    to: str | None


class Misplaced(ValueError):
    """A resuming vehicle is not where its claim allows; the message says where and why."""


@dataclass(frozen=True)
class Claim:
    """What the core holds for a vehicle, as `resume` needs it: its position, whether the
    node it last crossed (or station it left) is still uncleared, and the lane its tail is on
    (the access lane while it enters a station)."""

    position: Position
    clearing: bool = False
    tail_lane: str | None = None


@dataclass
class Outcome:
    releases: list[Release] = field(default_factory=list)
    marks: list[tuple[str, Mark]] = field(default_factory=list)  # to report to the core now


class Releases:
    def __init__(self, warehouse: Warehouse, agv: AgvSpec) -> None:
        self.warehouse = warehouse
        self.agv = agv
        self.tracks: dict[str, LaneTrack] = {}  # vehicle -> the lane it drives (convoy.lane)
        self.convoy = Convoy()
        self.seen: dict[tuple[str, str], Point] = {}  # (vehicle, lane) -> latest POSE there
        self.geometry = LaneGeometries(warehouse, agv)

    def grant(self, proceed: cmd.Proceed) -> list[Leg]:
        """The legs of one core grant (and the physical bookkeeping that goes with it)."""
        vehicle = proceed.vehicle
        if proceed.kind == "enter":
            track = self.tracks[vehicle]
            leg = enter_leg(track.geometry, track.released_s)
            track.released_s, track.open_leg = leg.end_s, leg
            return [leg]
        assert proceed.lane is not None
        geometry = self.geometry(proceed.lane, proceed.via)
        ahead = self.convoy.enter(vehicle, proceed.lane)
        limit = self._leader_limit(geometry, vehicle)
        from_node = proceed.kind == "cross"
        legs = lane_legs(geometry, ahead, self.agv.slot_m, from_node, limit)
        placed = [mark for leg in legs for mark in leg.marks]
        self.seen.pop((vehicle, proceed.lane), None)
        self.tracks[vehicle] = LaneTrack(
            geometry,
            legs[-1].end_s if legs else 0.0,
            legs[-1] if legs else None,
            ahead == 0,
            [(s, mark) for s, mark in lane_marks(geometry, ahead) if mark not in placed],
            () if legs or not from_node else (geometry.point_at(0.0),),
        )
        return legs

    def restore(
        self, tails: Mapping[str, tuple[str, str]], queues: Mapping[str, tuple[str, ...]]
    ) -> None:
        """Who is on which lane after a supervisor restart: a vehicle whose tail is still on a
        lane is ahead of everyone queued there."""
        self.convoy.restore(tails, queues)

    def resume(self, vehicle: str, claim: Claim, pose: Point, dock: str) -> Outcome:
        """Release the rest of `vehicle`'s grant from `pose`; the marks it already passed come
        back at once. Raises Misplaced if the pose does not fit the claim."""
        position = claim.position
        if isinstance(position, OnLane):
            return self._resume_on_lane(vehicle, position, claim, pose)
        if claim.tail_lane is not None:
            return self._resume_entering(vehicle, position.node, claim.tail_lane, pose)
        self.forget(vehicle)
        station = self.warehouse.nodes[position.node].position
        if _dist(pose, station) > ON_LANE_M:
            where = "in its dock" if position.node == dock else f"at {position.node}"
            raise Misplaced(
                f"{vehicle} should stand {where} but is {_dist(pose, station):.2f} m from it"
            )
        return Outcome()

    def _resume_entering(self, vehicle: str, station: str, lane: str, pose: Point) -> Outcome:
        geometry = self.geometry(lane, self.warehouse.lanes[lane].other_end(station))
        self._check_on(vehicle, geometry, pose)
        start = geometry.along(pose)
        if geometry.path.length - start <= ON_LANE_M:
            outcome = Outcome()
            self.tracks[vehicle] = LaneTrack(geometry, start)
            self.convoy.drive(vehicle, lane)
            self._reached(vehicle, [(MarkKind.ARRIVED, station)], outcome)
            return outcome
        leg = enter_leg(geometry, start)
        self.tracks[vehicle] = LaneTrack(geometry, leg.end_s, leg, True)
        self.convoy.drive(vehicle, lane)
        self.seen[(vehicle, lane)] = pose
        return Outcome(releases=[(vehicle, leg)])

    def _resume_on_lane(self, vehicle: str, position: OnLane, claim: Claim, pose: Point) -> Outcome:
        lane = self.warehouse.lanes[position.lane]
        geometry = self.geometry(lane.id, lane.other_end(position.toward))
        ahead = self.convoy.join(vehicle, lane.id)
        vehicles = self.convoy.on(lane.id)
        on_lane = geometry.path.distance(ShapelyPoint(pose)) <= ON_LANE_M
        start = geometry.along(pose) if on_lane else 0.0
        if not on_lane and not self._short_of(vehicle, geometry, pose):
            off = geometry.path.distance(ShapelyPoint(pose))
            raise Misplaced(
                f"{vehicle} holds lane {lane.id} toward {position.toward} but stands "
                f"{off:.2f} m from it and not at {geometry.via}"
            )
        self._check_order(vehicle, geometry, vehicles, start)
        marks = lane_marks(geometry, ahead)
        if not claim.clearing:
            marks = [(s, m) for s, m in marks if m[0] is not MarkKind.CLEARED]
        limit = self._leader_limit(geometry, vehicle)
        end = release_target(start, geometry.slot_s(ahead, self.agv.slot_m), limit)
        legs, passed = split(geometry, start, end, [(s, m) for s, m in marks if s <= end + EPS])
        entry: tuple[Point, ...] = () if on_lane else (geometry.point_at(0.0),)
        if legs and entry:
            legs[0].waypoints = (*entry, *legs[0].waypoints)
            entry = ()
        self.tracks[vehicle] = LaneTrack(
            geometry,
            legs[-1].end_s if legs else start,
            legs[-1] if legs else None,
            ahead == 0,
            [(s, m) for s, m in marks if s > end + EPS],
            entry,
        )
        self.convoy.drive(vehicle, lane.id)
        if on_lane:
            self.seen[(vehicle, lane.id)] = pose
        outcome = Outcome(releases=[(vehicle, leg) for leg in legs])
        self._reached(vehicle, passed, outcome)
        return outcome

    def _short_of(self, vehicle: str, geometry: LaneGeometry, pose: Point) -> bool:
        """The vehicle has not reached the start of the lane it was granted: it stands on the
        lane its tail is on, or at the station or node it is leaving."""
        via = self.warehouse.nodes[geometry.via].position
        if _dist(pose, via) <= ON_LANE_M:
            return True
        previous = self.convoy.tail.get(vehicle)
        if previous is None:
            return False
        back = self.geometry(previous, self.warehouse.lanes[previous].other_end(geometry.via))
        if back.path.distance(ShapelyPoint(pose)) > ON_LANE_M:
            return False
        self.seen[(vehicle, previous)] = pose
        return True

    def _check_on(self, vehicle: str, geometry: LaneGeometry, pose: Point) -> None:
        off = geometry.path.distance(ShapelyPoint(pose))
        if off > ON_LANE_M:
            raise Misplaced(f"{vehicle} holds lane {geometry.lane} but stands {off:.2f} m from it")

    def _check_order(
        self, vehicle: str, geometry: LaneGeometry, vehicles: list[str], start: float
    ) -> None:
        """Vehicles on one lane keep their order, at least a body length apart."""
        index = vehicles.index(vehicle)
        for other_index, other in enumerate(vehicles):
            seen = self.seen.get((other, geometry.lane))
            if other == vehicle or seen is None:
                continue
            ahead_of_me = other_index < index
            gap = geometry.along(seen) - start if ahead_of_me else start - geometry.along(seen)
            if gap < self.agv.length_m:
                order = "behind" if ahead_of_me else "ahead of"
                raise Misplaced(
                    f"{vehicle} should be {order} {other} on lane {geometry.lane} "
                    f"but is {gap:.2f} m from it along the lane"
                )

    def place(self, vehicle: str, lane: str, toward: str) -> None:
        """A vehicle found standing at the stop point in front of `toward` (after a restart)."""
        geometry = self.geometry(lane, self.warehouse.lanes[lane].other_end(toward))
        self.convoy.join(vehicle, lane)
        self.convoy.drive(vehicle, lane)
        self.tracks[vehicle] = LaneTrack(geometry, geometry.stop_s, None, True)

    def forget(self, vehicle: str) -> None:
        """The vehicle stands in a station (or its dock): it occupies no lane."""
        self.tracks.pop(vehicle, None)
        for lane in self.convoy.forget(vehicle):
            self.seen.pop((vehicle, lane), None)

    def leader_moved(self, vehicle: str, x: float, y: float) -> Outcome:
        """A POSE: where `vehicle` is on the lanes it is physically on; the vehicle right
        behind it on each may follow up to a slot behind that."""
        outcome = Outcome()
        for lane in (self.convoy.tail.get(vehicle), self.convoy.lane.get(vehicle)):
            if lane is None or vehicle not in self.convoy.on(lane):
                continue
            self.seen[(vehicle, lane)] = (x, y)
            behind = self.convoy.follower(vehicle, lane)
            follower = self.tracks.get(behind) if behind is not None else None
            if behind is not None and follower is not None and follower.geometry.lane == lane:
                self._advance(behind, follower, outcome, FOLLOW_STEP_M)
        return outcome

    def foreign_granted(self, proceed: cmd.Proceed) -> None:
        """A vehicle we do not drive (another adapter's) was granted onto a lane: it joins the
        convoy, so a follower of ours there is released only a slot behind where it is seen."""
        if proceed.kind != "enter" and proceed.lane is not None:
            self.convoy.enter(proceed.vehicle, proceed.lane)

    def foreign_passed(self, vehicle: str, mark: Mark) -> Outcome:
        """A vehicle we do not drive passed `mark` (the core heard it from its own adapter):
        leaving a lane moves our followers up."""
        outcome = Outcome()
        self._passed(vehicle, mark, outcome)
        return outcome

    def done(self, vehicle: str, leg: Leg) -> Outcome:
        """A leg's DONE arrived: its marks go to the core; a vehicle leaving a lane moves its
        followers up."""
        track = self.tracks.get(vehicle)
        if track is not None and track.open_leg is leg:
            track.open_leg = None
        outcome = Outcome()
        self._reached(vehicle, leg.marks, outcome)
        return outcome

    def _reached(self, vehicle: str, marks: list[Mark], outcome: Outcome) -> None:
        """The vehicle passed these marks: report them; leaving a lane moves followers up."""
        outcome.marks.extend((vehicle, mark) for mark in marks)
        for mark in marks:
            self._passed(vehicle, mark, outcome)

    def _passed(self, vehicle: str, mark: Mark, outcome: Outcome) -> None:
        """Leaving a lane by `mark` moves the followers there up; arriving ends the track."""
        lane = self.convoy.passed(vehicle, mark)
        if lane is not None:
            self._left(vehicle, lane, outcome)
            if mark[0] is MarkKind.ARRIVED:
                self.tracks.pop(vehicle, None)

    def lanes_of(self, vehicle: str) -> list[HeldLane]:
        """The lanes `vehicle` is on or has been granted and not yet cleared, tail first: what
        the status views report as its released lanes."""
        track = self.tracks.get(vehicle)
        ahead = track.geometry if track is not None else None
        held: list[HeldLane] = []
        for lane_id, vehicles in self.convoy.queues.items():
            if vehicle not in vehicles or (ahead is not None and lane_id == ahead.lane):
                continue
            lane = self.warehouse.lanes[lane_id]
            # a tail lane ends where the lane ahead starts; without one its direction is unknown
            if ahead is not None and ahead.via in (lane.a, lane.b):
                held.append(HeldLane(lane.other_end(ahead.via), lane_id, ahead.via))
            else:
                held.append(HeldLane(None, lane_id, None))
        if ahead is not None and vehicle in self.convoy.on(ahead.lane):
            held.append(HeldLane(ahead.via, ahead.lane, ahead.to))
        return held

    def _leader_limit(self, geometry: LaneGeometry, vehicle: str) -> float:
        """A slot behind where the vehicle ahead of `vehicle` on this lane was last seen (the
        lane's start if not yet); no limit at the front."""
        leader = self.convoy.leader(vehicle, geometry.lane)
        if leader is None:
            return math.inf
        seen = self.seen.get((leader, geometry.lane))
        return follow_limit(0.0 if seen is None else geometry.along(seen), self.agv.slot_m)

    def _left(self, vehicle: str, lane: str, outcome: Outcome) -> None:
        """`vehicle` has left `lane`: everyone behind it there moves up."""
        self.seen.pop((vehicle, lane), None)
        for ahead, follower in enumerate(self.convoy.on(lane)):
            track = self.tracks.get(follower)
            if track is not None and track.geometry.lane == lane:
                if ahead == 0 and not track.in_front_due:
                    track.in_front_due = True
                    track.pending.append(
                        (track.geometry.approach_s, (MarkKind.IN_FRONT, track.geometry.to))
                    )
                self._advance(follower, track, outcome)

    def _advance(self, vehicle: str, track: LaneTrack, outcome: Outcome, step: float = 0.0) -> None:
        """Release `vehicle` up to its slot and a slot behind the vehicle ahead, unless that
        gains less than `step` without reaching the slot or a mark."""
        geometry = track.geometry
        slot = geometry.slot_s(self.convoy.ahead(vehicle, geometry.lane), self.agv.slot_m)
        target = release_target(track.released_s, slot, self._leader_limit(geometry, vehicle))
        due = [(s, mark) for s, mark in track.pending if s <= target + EPS]
        if target - track.released_s < step and target < slot - EPS and not due:
            return
        track.pending = [(s, mark) for s, mark in track.pending if s > target + EPS]
        legs, passed = split(geometry, track.released_s, target, due)
        for mark in passed:
            if track.open_leg is not None:
                track.open_leg.marks.append(mark)  # reported once it reaches what it has
            else:
                outcome.marks.append((vehicle, mark))
        if legs:
            legs[0].waypoints = (*track.entry, *legs[0].waypoints)
            track.entry = ()
            track.released_s, track.open_leg = legs[-1].end_s, legs[-1]
            outcome.releases.extend((vehicle, leg) for leg in legs)


def _dist(a: Point, b: Point) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
