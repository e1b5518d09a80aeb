"""Writing a run log: the header line, timed records, and the result line, one JSON a line.

The live service's recorder and WAREHOUSim both write through `RecordWriter`, so the two logs
differ only in what happened, never in shape.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import IO, Any

from runrecord.schema import HEADER, VERSION, Family


def header_line(**fields: Any) -> dict[str, Any]:
    """The first line: what produced the run and what it needs to be reproduced."""
    return {"header": HEADER, "version": VERSION, **jsonable(fields)}


def jsonable(value: Any) -> Any:
    """`value` as plain JSON types (paths, enums and the like by their text)."""
    return json.loads(json.dumps(value, default=str))


@dataclass
class RecordWriter:
    stream: IO[str]

    def header(self, **fields: Any) -> None:
        self.record(header_line(**fields))

    def record(self, record: Mapping[str, Any]) -> None:
        self.stream.write(json.dumps(record) + "\n")

    def result(self, t: float, result: Mapping[str, Any]) -> None:
        """The closing line: the run's own figures at its end `t`."""
        self.record({"t": round(t, 3), Family.RESULT: jsonable(result)})
