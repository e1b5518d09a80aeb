"""A small lane graph for the VDA 5050 tests: a dock, two intersections, a loading station and
a truck, lanes long enough (8 m) that clear, approach and stop points are distinct."""

from __future__ import annotations

from warehouse.model import Lane, Node, NodeKind, Warehouse


def small_warehouse() -> Warehouse:
    """Dock-1 (0,0) -L0- n1 (8,0) -L1- n2 (16,0) -L2- Loading-A (16,8); n1 -L3- Truck-1 (8,8)."""
    nodes = {
        "Dock-1": Node("Dock-1", NodeKind.DOCK, 0.0, 0.0),
        "n1": Node("n1", NodeKind.INTERSECTION, 8.0, 0.0),
        "n2": Node("n2", NodeKind.INTERSECTION, 16.0, 0.0),
        "Loading-A": Node("Loading-A", NodeKind.LOADING, 16.0, 8.0, pallet="P"),
        "Truck-1": Node("Truck-1", NodeKind.UNLOADING, 8.0, 8.0),
    }
    lanes = {
        "L0": Lane("L0", "Dock-1", "n1", ((0.0, 0.0), (8.0, 0.0))),
        "L1": Lane("L1", "n1", "n2", ((8.0, 0.0), (16.0, 0.0))),
        "L2": Lane("L2", "n2", "Loading-A", ((16.0, 0.0), (16.0, 8.0))),
        "L3": Lane("L3", "n1", "Truck-1", ((8.0, 0.0), (8.0, 8.0))),
    }
    return Warehouse(nodes=nodes, lanes=lanes, name="vda-small")
