"""The one error a VDA 5050 message or topic that cannot be read turns into."""

from __future__ import annotations


class DecodeError(ValueError):
    """`where` (a subtopic or topic name) could not be read, for `reason` (one line)."""

    def __init__(self, where: str, reason: str) -> None:
        super().__init__(f"{where}: {reason}")
        self.where = where
        self.reason = reason
