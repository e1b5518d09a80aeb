"""Order files on disk: the reader is chosen by suffix; unreadable files are input errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from warehouse.errors import OrderError
from warehouse.orders import MAX_BYTES, Stop, TruckOrder, load_order_file, order_to_xml

ORDER = TruckOrder(id="x", truck="Truck-1", stops=[Stop(pallets={"A": 1})])


@pytest.mark.parametrize("suffix", [".xml", ".XML", ".json"])
def test_reader_is_chosen_by_suffix(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"order{suffix}"
    data = ORDER.model_dump_json().encode() if suffix == ".json" else order_to_xml(ORDER)
    path.write_bytes(data)
    assert load_order_file(path) == ORDER


def test_unknown_suffix_is_rejected(tmp_path: Path) -> None:
    path = tmp_path / "order.txt"
    path.write_text("A, B")
    with pytest.raises(OrderError, match="unknown order file type '.txt'"):
        load_order_file(path)


def test_missing_file_is_an_order_error_naming_it(tmp_path: Path) -> None:
    with pytest.raises(OrderError) as caught:
        load_order_file(tmp_path / "nope.xml")
    assert caught.value.where.endswith("nope.xml")
    assert "cannot read the file" in caught.value.what


def test_file_over_the_size_limit_is_rejected(tmp_path: Path) -> None:
    path = tmp_path / "big.json"
    path.write_bytes(b" " * (MAX_BYTES + 10))
    with pytest.raises(OrderError, match="larger than"):
        load_order_file(path)


def test_xml_errors_name_the_file_path(tmp_path: Path) -> None:
    path = tmp_path / "bad.xml"
    path.write_bytes(b'<truck-order truck="T">\n<stop/>\n</truck-order>')
    with pytest.raises(OrderError) as caught:
        load_order_file(path)
    assert caught.value.where == f"{path}:2"
