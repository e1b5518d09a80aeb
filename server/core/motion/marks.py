"""Marks: the places along a released path that the core must hear about (sans-I/O).

A mark is what passing a point means to the core: the vehicle's body has left the node it
crossed (`Cleared`), the front vehicle is close enough to the node ahead to ask for it
(`InFront`), or it has entered the station at the end of an "enter" grant (`Arrived`). The
GoTo legs end at marks (their DONE reports them), the VDA 5050 order's waypoints carry them,
and WAREHOUSim's vehicles pass them on their track; each turns them into core events here.
"""

from __future__ import annotations

from enum import StrEnum

from server.core import events as ev


class MarkKind(StrEnum):
    """What passing a mark tells the core (the event it becomes)."""

    CLEARED = "cleared"
    IN_FRONT = "in_front"
    ARRIVED = "arrived"


Mark = tuple[MarkKind, str]
"""(kind, node id)."""

PlacedMark = tuple[float, Mark]
"""A mark and how far along the vehicle's path it lies."""

MarkEvent = ev.Cleared | ev.InFront | ev.Arrived


def mark_event(time: float, vehicle: str, mark: Mark) -> MarkEvent:
    """The core event for `vehicle` passing `mark` at `time`."""
    kind, node = mark
    return _EVENTS[kind](time, vehicle, node)


_EVENTS: dict[MarkKind, type[MarkEvent]] = {
    MarkKind.CLEARED: ev.Cleared,
    MarkKind.IN_FRONT: ev.InFront,
    MarkKind.ARRIVED: ev.Arrived,
}
