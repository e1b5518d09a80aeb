"""The order stations are joined in: names compared with their numbers as numbers."""

from __future__ import annotations

from warehouse.access import _attach_order
from warehouse.floorplan import StationMark
from warehouse.model import NodeKind


def _dock(name: str) -> StationMark:
    return StationMark(name, NodeKind.DOCK, 0.0, 0.0, None, 1)


def test_docks_are_joined_one_neighbour_after_the_other() -> None:
    names = ["Dock-10", "Dock-2", "Dock-1", "Dock-002x", "Dock-02"]
    ordered = sorted(names, key=lambda name: _attach_order(_dock(name)))
    assert ordered == ["Dock-1", "Dock-2", "Dock-02", "Dock-002x", "Dock-10"]


def test_a_name_with_thousands_of_digits_is_ordered_too() -> None:
    huge = "Dock-" + "9" * 5000  # int() refuses strings this long
    ordered = sorted(
        ["Dock-" + "1" + "0" * 4999, huge, "Dock-3"], key=lambda n: _attach_order(_dock(n))
    )
    assert ordered == ["Dock-3", "Dock-" + "1" + "0" * 4999, huge]
