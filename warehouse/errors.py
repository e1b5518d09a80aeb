"""Input errors that say where and what, so a user can fix the file instead of reading a trace."""

from __future__ import annotations


class InputError(Exception):
    """A user-supplied file or body is unusable.

    `where` names the file and, where known, the line or object; `what` says what is wrong.
    `str()` gives one readable line for a CLI or an HTTP problem detail.
    """

    def __init__(self, where: str, what: str) -> None:
        super().__init__(f"{where}: {what}")
        self.where = where
        self.what = what


class MapError(InputError):
    """A floorplan that cannot become a drivable lane graph."""


class OrderError(InputError):
    """A truck order that is malformed or does not fit the warehouse."""
