"""The run log's shapes: the header, the kinds of timed record, and the fields readers need.

Events and outputs are the core's own dataclasses as dicts (`server.core.records`), so their
kind is the class name; a pose sample carries `poses`, a shell's observation a `note`, and the
result line a `result`. The header's `version` says which shapes a log holds: a reader refuses
a newer one instead of misreading it (a log without one is version 1, the first shapes).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

HEADER = "loadmaster-run"
VERSION = 1


class Family(StrEnum):
    """What a timed record is: which key names it."""

    EVENT = "event"  # a core event, `event` its class name
    OUTPUT = "output"  # a core output, `output` its class name
    POSES = "poses"  # every vehicle's pose: {vehicle: [x, y, heading]}
    NOTE = "note"  # a fact a shell observed (alarm, safety finding, halt)
    RESULT = "result"  # the run's own figures, last


NEEDS: dict[str, tuple[str, ...]] = {
    "VehicleRegistered": ("vehicle", "dock"),
    "Arrived": ("vehicle",),
    "Lifted": ("vehicle",),
    "Dropped": ("vehicle",),
    "WaitingToDrop": ("vehicle", "mission"),
    "DropReleased": ("vehicle", "mission"),
    "Cleared": ("vehicle", "node"),
    "Proceed": ("vehicle", "via", "lane", "to"),
    "Hold": ("vehicle", "node"),
    "MissionAssigned": ("vehicle", "mission", "route"),
    "Rerouted": ("vehicle", "route"),
    "Parked": ("vehicle",),
    "Delivered": ("vehicle", "mission", "order_id"),
    "VehicleLost": ("vehicle",),
    "VehicleBack": ("vehicle",),
    "OrderAdded": ("order_id", "groups"),
    "OrderCompleted": ("order_id",),
    "OrderWithdrawn": ("order_id",),
}
"""Fields the folds (`fold`, `views`) read from each kind of record; other fields are carried
along unread."""


@dataclass(frozen=True)
class Record:
    """One timed line of a log; `line` is its 1-based line number, for error messages (0 for
    a record that never was in a file)."""

    line: int
    t: float
    data: dict[str, Any]

    @property
    def kind(self) -> str:
        """The event or output class name, "poses" for a pose sample, "" otherwise."""
        if Family.EVENT in self.data:
            return str(self.data[Family.EVENT])
        if Family.OUTPUT in self.data:
            return str(self.data[Family.OUTPUT])
        return Family.POSES if Family.POSES in self.data else ""
