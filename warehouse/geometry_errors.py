"""GEOS failures on a user's geometry as a `MapError`, so odd drawings never give a traceback.

GEOS (through shapely) raises `GEOSException` when it cannot process a geometry: a topology
failure on nearly coincident edges, or a tolerance it cannot meet. For a floorplan that is bad
input, not a bug, and the user needs the file. Every other exception passes unchanged, so a
programming error still shows its traceback.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from shapely.errors import GEOSException

from warehouse.errors import MapError


@contextmanager
def geometry_errors(where: str) -> Iterator[None]:
    """Turn a `GEOSException` raised inside the block into a `MapError` at `where`."""
    try:
        yield
    except GEOSException as error:
        raise MapError(where, f"geometry GEOS cannot process ({str(error).strip()})") from None
