"""Reading a run log: the header, the time-ordered records and the result line, all checked.

The one reader of the format, for the report, the replay and the benchmarks alike. Records
come sorted by `t`, stably, so records stamped with the same time keep the order they were
written in (a live log's shells may stamp a record a moment before one written earlier). The
result line is not a record: it is `RunLog.result`, checked for the Table III figures. Every
problem is an `InputError` naming the file and line, so a command reports a bad log in one
line instead of a traceback.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

from runrecord.result import LIFELONG, TABLE_III, RunResult
from runrecord.schema import HEADER, NEEDS, VERSION, Family, Record
from warehouse.errors import InputError


@dataclass(frozen=True)
class RunLog:
    path: Path
    header: dict[str, Any]
    records: tuple[Record, ...]
    result: RunResult | None  # the run's own figures, when the log has a result line

    @property
    def end_s(self) -> float:
        """The time of the last record: where the run's timelines (and the replay) end."""
        return self.records[-1].t if self.records else 0.0


def read_run_log(path: Path) -> RunLog:
    """Parse and check `path`; raise InputError naming the file and line of the first fault."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(str(path), f"cannot read the run log ({error})") from None
    return parse_run_log(text.splitlines(), path)


def parse_run_log(lines: Iterable[str], path: Path) -> RunLog:
    """The run log in `lines` (read from `path`, which error messages name)."""
    header: dict[str, Any] | None = None
    records: list[Record] = []
    result: RunResult | None = None
    for number, raw in enumerate(lines, start=1):
        if not raw.strip():
            continue
        where = f"{path}:{number}"
        data = _parse(raw, where)
        if header is None:
            header = _header(data, where)
        elif Family.RESULT in data:
            _time(data, where)
            result = _result(data[Family.RESULT], where)
        else:
            records.append(_record(data, number, where))
    if header is None:
        raise InputError(str(path), "empty file: not a loadmaster run log")
    records.sort(key=lambda record: record.t)
    return RunLog(path, header, tuple(records), result)


def _parse(raw: str, where: str) -> dict[str, Any]:
    try:
        data = json.loads(raw)
    except json.JSONDecodeError as error:
        raise InputError(where, f"not JSON ({error.msg} at column {error.colno})") from None
    if not isinstance(data, dict):
        raise InputError(where, "not a JSON object")
    return data


def _header(data: dict[str, Any], where: str) -> dict[str, Any]:
    if data.get("header") != HEADER:
        raise InputError(where, f'not a loadmaster run log (no {{"header": "{HEADER}"}} line)')
    version = data.get("version", 1)
    if not isinstance(version, int) or not 1 <= version <= VERSION:
        raise InputError(where, f"run log version {version!r}; this reader knows 1 to {VERSION}")
    return data


def _time(data: dict[str, Any], where: str) -> float:
    t = data.get("t")
    if isinstance(t, bool) or not isinstance(t, int | float):
        raise InputError(where, 'record has no numeric time "t"')
    return float(t)


def _record(data: dict[str, Any], number: int, where: str) -> Record:
    record = Record(number, _time(data, where), data)
    missing = [key for key in NEEDS.get(record.kind, ()) if key not in data]
    if missing:
        raise InputError(where, f"{record.kind} record lacks {', '.join(missing)}")
    if record.kind == Family.POSES:
        _check_poses(data[Family.POSES], where)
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


def _result(result: object, where: str) -> RunResult:
    if not isinstance(result, dict):
        raise InputError(where, "result must be an object")
    needed = LIFELONG if "throughput_pallets_per_hour" in result else TABLE_III
    missing = [key for key in needed if not isinstance(result.get(key), int | float)]
    if missing:
        raise InputError(where, f"result lacks numeric {', '.join(missing)}")
    return cast(RunResult, result)
