"""Shared fixtures for the order tests: the repo's order files and a tiny star-shaped map."""

from __future__ import annotations

from pathlib import Path

import pytest

from warehouse.model import Lane, Node, NodeKind, Warehouse

REPO = Path(__file__).resolve().parents[3]
ORDERS = REPO / "orders"


def star_warehouse() -> Warehouse:
    """One intersection with every station a leaf on its own access lane (as the model wants)."""
    stations = [
        Node("Loading-A", NodeKind.LOADING, 0.0, 5.0, name="Loading-A", pallet="A"),
        Node("Loading-B", NodeKind.LOADING, 5.0, 5.0, name="Loading-B", pallet="B"),
        Node("Loading-C", NodeKind.LOADING, 5.0, 0.0, name="Loading-C", pallet="C"),
        Node("Truck-1", NodeKind.UNLOADING, -5.0, 0.0, name="Truck-1"),
        Node("Truck-2", NodeKind.UNLOADING, -5.0, -5.0, name="Truck-2"),
        Node("Dock-1", NodeKind.DOCK, 0.0, -5.0, name="Dock-1"),
    ]
    hub = Node("X", NodeKind.INTERSECTION, 0.0, 0.0)
    nodes = {node.id: node for node in [hub, *stations]}
    lanes = {
        f"L-{node.id}": Lane(f"L-{node.id}", node.id, hub.id, (node.position, hub.position))
        for node in stations
    }
    return Warehouse(nodes=nodes, lanes=lanes, name="star")


@pytest.fixture
def warehouse() -> Warehouse:
    return star_warehouse()
