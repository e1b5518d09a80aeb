"""Reading a run log (JSON lines) for `loadmaster report`, checking every line it relies on.

A log opens with a `{"header": "loadmaster-run", ...}` line; then come records stamped with
simulation seconds `t`: core events, core outputs, pose samples, and, from WAREHOUSim, a last
`result` line. The live service writes the same shapes, possibly without the result. Bad input
raises `InputError` naming the file and line, so the report never fails with a traceback.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from warehouse.errors import InputError

HEADER = "loadmaster-run"
# Fields the report reads from each kind of record; others are carried along unread.
_NEEDS: dict[str, tuple[str, ...]] = {
    "VehicleRegistered": ("vehicle",),
    "Arrived": ("vehicle",),
    "Lifted": ("vehicle",),
    "Dropped": ("vehicle",),
    "Proceed": ("vehicle", "lane"),
    "Hold": ("vehicle", "node"),
    "MissionAssigned": ("vehicle",),
    "Rerouted": ("vehicle",),
    "Parked": ("vehicle",),
    "Delivered": ("vehicle",),
}
RESULT_KEYS = ("distance_m", "makespan_s", "idle_pct", "waiting_pct", "pallets_delivered")


@dataclass(frozen=True)
class Record:
    """One timed line of the log; `line` is its 1-based line number, for error messages."""

    line: int
    t: float
    data: dict[str, Any]

    @property
    def kind(self) -> str:
        """The event or output class name, "poses" for a pose sample, "" otherwise."""
        if "event" in self.data:
            return str(self.data["event"])
        if "output" in self.data:
            return str(self.data["output"])
        return "poses" if "poses" in self.data else ""


@dataclass(frozen=True)
class RunLog:
    path: Path
    header: dict[str, Any]
    records: tuple[Record, ...]
    result: dict[str, Any] | None  # the run's own metrics, when the log has a result line

    @property
    def end_s(self) -> float:
        return self.records[-1].t if self.records else 0.0


def read_run_log(path: Path) -> RunLog:
    """Parse and check `path`; raise InputError naming the file and line of the first fault."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(str(path), f"cannot read the run log: {error}") from None
    header: dict[str, Any] | None = None
    records: list[Record] = []
    result: dict[str, Any] | None = None
    for number, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip():
            continue
        where = f"{path}:{number}"
        data = _parse(raw, where)
        if header is None:
            if data.get("header") != HEADER:
                raise InputError(where, f'no run-log header (expected {{"header": "{HEADER}"}})')
            header = data
            continue
        record = _record(data, number, where)
        if "result" in data:
            result = _result(data["result"], where)
        records.append(record)
    if header is None:
        raise InputError(str(path), "empty file: not a run log")
    return RunLog(path, header, tuple(records), result)


def _parse(raw: str, where: str) -> dict[str, Any]:
    try:
        data = json.loads(raw)
    except json.JSONDecodeError as error:
        raise InputError(where, f"not JSON ({error.msg} at column {error.colno})") from None
    if not isinstance(data, dict):
        raise InputError(where, "not a JSON object")
    return data


def _record(data: dict[str, Any], number: int, where: str) -> Record:
    t = data.get("t")
    if isinstance(t, bool) or not isinstance(t, int | float):
        raise InputError(where, 'record has no numeric time "t"')
    record = Record(number, float(t), data)
    missing = [key for key in _NEEDS.get(record.kind, ()) if key not in data]
    if missing:
        raise InputError(where, f"{record.kind} record lacks {', '.join(missing)}")
    if record.kind == "poses":
        _check_poses(data["poses"], where)
    return record


def _check_poses(poses: object, where: str) -> None:
    if not isinstance(poses, dict):
        raise InputError(where, "poses must be an object of vehicle -> [x, y, heading]")
    for vehicle, pose in poses.items():
        if not (
            isinstance(pose, list)
            and len(pose) == 3
            and all(isinstance(c, int | float) and not isinstance(c, bool) for c in pose)
        ):
            raise InputError(where, f"pose of {vehicle} is not [x, y, heading]")


def _result(result: object, where: str) -> dict[str, Any]:
    if not isinstance(result, dict):
        raise InputError(where, "result must be an object")
    missing = [key for key in RESULT_KEYS if not isinstance(result.get(key), int | float)]
    if missing:
        raise InputError(where, f"result lacks numeric {', '.join(missing)}")
    return result
