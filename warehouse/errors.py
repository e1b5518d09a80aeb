"""Input errors that say where and what, so a user can fix the file instead of reading a trace."""

from __future__ import annotations


def printable(text: str) -> str:
    """`text` with every unprintable character escaped (a tab as `\\t`, U+2028 as `\\u2028`):
    names from a file and messages from GDAL or GEOS may hold line breaks or control bytes."""
    if text.isprintable():
        return text
    return "".join(char if char.isprintable() else ascii(char)[1:-1] for char in text)


class InputError(Exception):
    """A user-supplied file or body is unusable.

    `where` names the file and, where known, the line or object; `what` says what is wrong.
    Both are printable (see `printable`), so `str()` gives one readable line for a CLI or an
    HTTP problem detail.
    """

    def __init__(self, where: str, what: str) -> None:
        where, what = printable(where), printable(what)
        super().__init__(f"{where}: {what}")
        self.where = where
        self.what = what


class MapError(InputError):
    """A floorplan that cannot become a drivable lane graph."""


class OrderError(InputError):
    """A truck order that is malformed or does not fit the warehouse."""
