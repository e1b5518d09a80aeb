"""Read an order file from disk, choosing the reader by suffix (.xml or .json)."""

from __future__ import annotations

from pathlib import Path

from warehouse.errors import OrderError
from warehouse.orders.json_reader import read_order_json
from warehouse.orders.model import MAX_BYTES, TruckOrder
from warehouse.orders.source import SourcedOrder
from warehouse.orders.xml_reader import read_order_xml

SUFFIXES = (".xml", ".json")


def read_order_file(path: Path) -> SourcedOrder:
    """The order in `path` with the place of each part; never reads more than MAX_BYTES + 1."""
    source = str(path)
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise OrderError(source, f"unknown order file type {path.suffix!r}, expected .xml or .json")
    try:
        with path.open("rb") as stream:
            data = stream.read(MAX_BYTES + 1)
    except OSError as error:
        raise OrderError(source, f"cannot read the file: {error.strerror or error}") from None
    if len(data) > MAX_BYTES:
        raise OrderError(source, f"the file is larger than {MAX_BYTES} bytes")
    if suffix == ".xml":
        return read_order_xml(data, source)
    return read_order_json(data, source)


def load_order_file(path: Path) -> TruckOrder:
    """The truck order in an .xml or .json file."""
    return read_order_file(path).order
