"""Who is physically on which lane, front first, and how far a follower may go (sans-I/O).

The core's abstract state moves a vehicle onto its next lane the moment it is granted; the
body follows later. A vehicle is on a lane from its grant until its body clears the node at
the lane's end (the lane is then its tail lane until the `cleared` mark) or it enters the
station the lane leads to (`arrived`). Vehicles on one lane keep their order, so the one just
ahead of a follower is its leader, and the leader only moves forward: a follower released no
further than one slot behind where its leader is (or was last seen) is safe whatever the
leader does next, whether it turns on the spot at a sharp vertex or is still accelerating.
The live service sees its leaders through POSE lines, WAREHOUSim on their exact tracks.
"""

from __future__ import annotations

from collections.abc import Mapping

from server.core.motion.marks import Mark, MarkKind


def follow_limit(leader_s: float, slot_m: float) -> float:
    """How far a follower may be released: one slot behind its leader at `leader_s` (both
    measured along the follower's path)."""
    return leader_s - slot_m


def release_target(reached_s: float, end_s: float, limit_s: float) -> float:
    """Where a vehicle is released to: the end of what it was granted, but no further than
    `limit_s` (its leader), and never back behind what it has reached or been released."""
    return max(reached_s, min(end_s, limit_s))


class Convoy:
    """The vehicles on each lane, front first; each vehicle's current lane and tail lane."""

    def __init__(self) -> None:
        self.queues: dict[str, list[str]] = {}  # lane -> vehicles on it, front first
        self.lane: dict[str, str] = {}  # vehicle -> the lane it drives
        self.tail: dict[str, str] = {}  # vehicle -> the lane its tail is still on

    def enter(self, vehicle: str, lane: str) -> int:
        """A grant onto `lane`: the vehicle joins it behind everyone there, and the lane it
        was driving becomes its tail lane (one at most: the core grants nothing to a vehicle
        still clearing the node behind it). Returns how many vehicles are ahead of it."""
        current = self.lane.get(vehicle)
        if current is not None and current != lane:
            self.tail[vehicle] = current
        self.lane[vehicle] = lane
        queue = self.queues.setdefault(lane, [])
        if vehicle in queue:
            queue.remove(vehicle)
        queue.append(vehicle)
        return len(queue) - 1

    def join(self, vehicle: str, lane: str) -> int:
        """A vehicle found on `lane` (after a restart): it keeps its place in the queue if it
        has one, else joins at the back. Returns how many vehicles are ahead of it."""
        queue = self.queues.setdefault(lane, [])
        if vehicle not in queue:
            queue.append(vehicle)
        return queue.index(vehicle)

    def drive(self, vehicle: str, lane: str) -> None:
        """The vehicle drives `lane` (found there after a restart, or entering its station
        from it), without changing who is on it."""
        self.lane[vehicle] = lane

    def passed(self, vehicle: str, mark: Mark) -> str | None:
        """The vehicle passed `mark`; returns the lane it left by that, if any: clearing a node
        leaves the tail lane, arriving in a station leaves the lane it drove in on."""
        kind, _node = mark
        if kind is MarkKind.CLEARED:
            lane = self.tail.pop(vehicle, None)
        elif kind is MarkKind.ARRIVED:
            lane = self.lane.pop(vehicle, None)
        else:
            return None
        if lane is not None:
            self._leave(vehicle, lane)
        return lane

    def forget(self, vehicle: str) -> list[str]:
        """The vehicle stands in a station (or its dock): it is on no lane. Returns the lanes
        it left."""
        self.lane.pop(vehicle, None)
        self.tail.pop(vehicle, None)
        left = [lane for lane, queue in self.queues.items() if vehicle in queue]
        for lane in left:
            self.queues[lane].remove(vehicle)
        return left

    def restore(
        self, tails: Mapping[str, tuple[str, str]], queues: Mapping[str, tuple[str, ...]]
    ) -> None:
        """Who is on which lane after a supervisor restart, from the core's queues and tails:
        a vehicle whose tail is still on a lane is ahead of everyone queued there."""
        self.queues = {lane: list(queue) for lane, queue in queues.items()}
        for vehicle, (lane, _node) in tails.items():
            self.queues.setdefault(lane, []).insert(0, vehicle)
            self.tail[vehicle] = lane

    def on(self, lane: str) -> list[str]:
        """The vehicles on `lane`, front first."""
        return self.queues.get(lane, [])

    def ahead(self, vehicle: str, lane: str) -> int:
        """How many vehicles are in front of `vehicle` on `lane` (it must be on it)."""
        return self.queues[lane].index(vehicle)

    def leader(self, vehicle: str, lane: str) -> str | None:
        """The vehicle just ahead of `vehicle` on `lane`, None at the front."""
        index = self.ahead(vehicle, lane)
        return self.queues[lane][index - 1] if index else None

    def follower(self, vehicle: str, lane: str) -> str | None:
        """The vehicle just behind `vehicle` on `lane`, None at the back."""
        queue = self.queues[lane]
        behind = queue.index(vehicle) + 1
        return queue[behind] if behind < len(queue) else None

    def _leave(self, vehicle: str, lane: str) -> None:
        queue = self.queues.get(lane, [])
        if vehicle in queue:
            queue.remove(vehicle)
