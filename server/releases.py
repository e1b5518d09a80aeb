"""What each vehicle has been released, and who is physically on which lane (sans-I/O).

The core's abstract state moves a vehicle onto its next lane the moment it is granted; the
body follows later. This keeps the physical side the legs need: the lane a vehicle is driving,
how far it has been released and reached, and the vehicles on each lane front first (a vehicle
is on a lane from its grant until it clears the node at the lane's end or enters the station).
When a vehicle leaves a lane, the followers are released one slot further, as in WAREHOUSim.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from server.core import commands as cmd
from server.grants import LaneGeometry, Leg, Mark, enter_leg, lane_legs, split
from warehouse.agv import AgvSpec
from warehouse.model import Warehouse

Release = tuple[str, Leg]
"""A leg to send to a vehicle."""


@dataclass
class Track:
    geometry: LaneGeometry
    released_s: float
    open_leg: Leg | None = None  # the last leg sent and not yet DONE
    in_front_due: bool = False  # the "in_front" mark has been placed or reported


@dataclass
class Outcome:
    releases: list[Release] = field(default_factory=list)
    marks: list[tuple[str, Mark]] = field(default_factory=list)  # to report to the core now


class Releases:
    def __init__(self, warehouse: Warehouse, agv: AgvSpec) -> None:
        self.warehouse = warehouse
        self.agv = agv
        self.tracks: dict[str, Track] = {}
        self.previous: dict[str, str] = {}  # vehicle -> lane its tail is still on
        self.occupants: dict[str, list[str]] = {}  # lane -> vehicles on it, front first

    def grant(self, proceed: cmd.Proceed) -> list[Leg]:
        """The legs of one core grant (and the physical bookkeeping that goes with it)."""
        vehicle = proceed.vehicle
        if proceed.kind == "enter":
            track = self.tracks[vehicle]
            leg = enter_leg(track.geometry, track.released_s)
            track.released_s, track.open_leg = leg.end_s, leg
            return [leg]
        assert proceed.lane is not None
        geometry = LaneGeometry.of(self.warehouse, self.agv, proceed.lane, proceed.via)
        ahead = len(self.occupants.get(proceed.lane, []))
        legs = lane_legs(geometry, ahead, self.agv.slot_m, from_node=proceed.kind == "cross")
        old = self.tracks.get(vehicle)
        if old is not None and old.geometry.lane != proceed.lane:
            self.previous[vehicle] = old.geometry.lane
        self.occupants.setdefault(proceed.lane, []).append(vehicle)
        self.tracks[vehicle] = Track(
            geometry, legs[-1].end_s if legs else 0.0, legs[-1] if legs else None, ahead == 0
        )
        return legs

    def place(self, vehicle: str, lane: str, toward: str) -> None:
        """A vehicle found standing at the stop point in front of `toward` (after a restart)."""
        geometry = LaneGeometry.of(
            self.warehouse, self.agv, lane, self.warehouse.lanes[lane].other_end(toward)
        )
        self.occupants.setdefault(lane, []).append(vehicle)
        self.tracks[vehicle] = Track(geometry, geometry.stop_s, None, True)

    def forget(self, vehicle: str) -> None:
        """The vehicle stands in a station (or its dock): it occupies no lane."""
        self.tracks.pop(vehicle, None)
        self.previous.pop(vehicle, None)
        for vehicles in self.occupants.values():
            if vehicle in vehicles:
                vehicles.remove(vehicle)

    def done(self, vehicle: str, leg: Leg) -> Outcome:
        """A leg's DONE arrived: its marks go to the core; a vehicle leaving a lane moves its
        followers up."""
        track = self.tracks.get(vehicle)
        if track is not None and track.open_leg is leg:
            track.open_leg = None
        outcome = Outcome(marks=[(vehicle, mark) for mark in leg.marks])
        for kind, _node in leg.marks:
            if kind == "cleared" and vehicle in self.previous:
                self._leave(vehicle, self.previous.pop(vehicle), outcome)
            elif kind == "arrived" and track is not None:
                self._leave(vehicle, track.geometry.lane, outcome)
                del self.tracks[vehicle]
        return outcome

    def _leave(self, vehicle: str, lane: str, outcome: Outcome) -> None:
        vehicles = self.occupants.get(lane, [])
        if vehicle in vehicles:
            vehicles.remove(vehicle)
        for ahead, follower in enumerate(vehicles):
            track = self.tracks.get(follower)
            if track is not None and track.geometry.lane == lane:
                self._move_up(follower, track, ahead, outcome)

    def _move_up(self, vehicle: str, track: Track, ahead: int, outcome: Outcome) -> None:
        geometry = track.geometry
        marks: list[tuple[float, Mark]] = []
        if ahead == 0 and not track.in_front_due:
            track.in_front_due = True
            marks.append((geometry.approach_s, ("in_front", geometry.to)))
        target = max(track.released_s, geometry.slot_s(ahead, self.agv.slot_m))
        legs, passed = split(geometry, track.released_s, target, marks)
        for mark in passed:
            if track.open_leg is not None:
                track.open_leg.marks.append(mark)  # reported once it reaches what it has
            else:
                outcome.marks.append((vehicle, mark))
        if legs:
            track.released_s, track.open_leg = legs[-1].end_s, legs[-1]
            outcome.releases.extend((vehicle, leg) for leg in legs)
