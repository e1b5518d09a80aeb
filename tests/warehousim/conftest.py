"""Small synthetic warehouses and truck orders for WAREHOUSim tests."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from warehouse.model import Warehouse
from warehouse.orders.missions import plan_missions
from warehouse.orders.model import Stop, TruckOrder
from warehouse.synthetic import GridSpec, grid_warehouse
from warehousim.engine import SimOrder

OrderMaker = Callable[[Warehouse, str, str, list[dict[str, int]]], SimOrder]


def _make_order(
    warehouse: Warehouse, order_id: str, truck: str, stops: list[dict[str, int]]
) -> SimOrder:
    order = TruckOrder(id=order_id, truck=truck, stops=[Stop(pallets=p) for p in stops])
    groups = plan_missions(order, order_id, warehouse)
    return SimOrder(order_id, tuple(tuple(g) for g in groups))


@pytest.fixture
def make_order() -> OrderMaker:
    return _make_order


@pytest.fixture
def grid() -> Warehouse:
    return grid_warehouse(GridSpec(columns=4, rows=3, spacing_m=8, capacity=2, seed=1))


@pytest.fixture
def scenario_s2_orders(grid: Warehouse) -> list[SimOrder]:
    return [
        _make_order(grid, "T1", "Truck-1", [{"A": 2, "B": 3, "C": 1}]),
        _make_order(grid, "T2", "Truck-2", [{"A": 1, "B": 1}, {"A": 1, "C": 2}, {"A": 1}]),
    ]
