"""Reading a run log: the header, the time-sorted records and the closing result, checked.

Every problem is an `InputError` naming the file and line, so `loadmaster replay` can report
a bad log in one line instead of a traceback.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from warehouse.errors import InputError


@dataclass(frozen=True)
class RunLog:
    """A parsed run log. `records` excludes the header and result and is sorted by `t`
    (stably, so records with the same time keep the order they were written in)."""

    source: str
    header: dict[str, Any]
    records: list[dict[str, Any]]
    result: dict[str, Any] | None

    @property
    def end_s(self) -> float:
        """The time of the last record: where the replay clock stops."""
        return float(self.records[-1]["t"]) if self.records else 0.0


def read_log(path: Path) -> RunLog:
    """Parse a run log; `InputError` names the file and line of anything unreadable."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(str(path), f"cannot read the run log ({error})") from None
    header: dict[str, Any] | None = None
    records: list[dict[str, Any]] = []
    result: dict[str, Any] | None = None
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        record = _parse_line(path, number, line)
        if number == 1 or header is None:
            if record.get("header") != "loadmaster-run":
                raise InputError(f"{path}:{number}", "not a loadmaster run log (no header line)")
            header = record
        elif "result" in record:
            result = record["result"]
        else:
            records.append(record)
    if header is None:
        raise InputError(str(path), "the run log is empty")
    records.sort(key=lambda r: r["t"])
    return RunLog(str(path), header, records, result)


def _parse_line(path: Path, number: int, line: str) -> dict[str, Any]:
    try:
        record = json.loads(line)
    except json.JSONDecodeError as error:
        raise InputError(f"{path}:{number}", f"not JSON ({error.msg})") from None
    if not isinstance(record, dict):
        raise InputError(f"{path}:{number}", "a record must be a JSON object")
    if "header" not in record and not isinstance(record.get("t"), int | float):
        raise InputError(f"{path}:{number}", "record has no numeric time 't'")
    return record
