"""The lifelong throughput bound: what each argument allows, and never below a run."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from warehouse.agv import AGV, VehicleTiming
from warehouse.model import Lane, Node, NodeKind, Warehouse
from warehouse.orders.missions import Mission
from warehousim.leg_times import LegTimes
from warehousim.lifelong_bound import ThroughputBound, throughput_bound
from warehousim.lifelong_run import run_lifelong

VMAC = Path(__file__).resolve().parents[2] / "maps" / "vmac2011.mif"
TIMING = VehicleTiming()


def _line() -> Warehouse:
    """Dock-1 - j - Loading-A, and j - Truck-1: every leg is a straight run and one turn."""
    nodes = {
        "Dock-1": Node("Dock-1", NodeKind.DOCK, 0.0, 0.0),
        "j": Node("j", NodeKind.INTERSECTION, 10.0, 0.0),
        "Loading-A": Node("Loading-A", NodeKind.LOADING, 10.0, 10.0, pallet="A"),
        "Truck-1": Node("Truck-1", NodeKind.UNLOADING, 20.0, 0.0),
    }
    lanes = {
        "l1": Lane("l1", "Dock-1", "j", ((0.0, 0.0), (10.0, 0.0))),
        "l2": Lane("l2", "j", "Loading-A", ((10.0, 0.0), (10.0, 10.0))),
        "l3": Lane("l3", "j", "Truck-1", ((10.0, 0.0), (20.0, 0.0))),
    }
    return Warehouse(nodes, lanes)


def _missions(count: int) -> list[Mission]:
    return [Mission(f"o/s1/A/{k}", "o", "Truck-1", 1, 0, "A", "Loading-A") for k in range(count)]


def _bound(count: int, vehicles: int, span_s: float, before: int = 0) -> ThroughputBound:
    warehouse = _line()
    legs = LegTimes(warehouse, AGV, TIMING)
    return throughput_bound(
        _missions(count), before, vehicles, ["Dock-1"], span_s, legs, 5.0, 5.0, 5.0
    )


def test_one_vehicle_is_limited_by_its_cycle() -> None:
    warehouse = _line()
    legs = LegTimes(warehouse, AGV, TIMING)
    own = 5.0 + legs.seconds("Loading-A", "Truck-1") + 5.0
    cycle = legs.seconds("Truck-1", "Loading-A") + own
    from_dock = legs.seconds("Dock-1", "Loading-A", 0.0) + own  # the dock faces east
    bound = _bound(1000, 1, 3600.0)
    assert bound.limit == "fleet"
    assert bound.fleet == math.floor((3600.0 + cycle + cycle - from_dock) / cycle)


def test_many_vehicles_are_limited_by_the_one_truck_station() -> None:
    warehouse = _line()
    legs = LegTimes(warehouse, AGV, TIMING)
    bound = _bound(1000, 50, 3600.0)
    assert bound.trucks == math.floor(3600.0 / (5.0 + legs.turn_round_s("Truck-1"))) + 1
    assert bound.limit in {"trucks", "loading"}
    assert bound.pallets == min(bound.trucks, bound.loading)


def test_nothing_beyond_what_was_ordered_and_not_delivered_before() -> None:
    bound = _bound(10, 50, 3600.0, before=4)
    assert bound.ordered == 6 and bound.pallets == 6 and bound.limit == "orders"
    assert bound.per_hour == pytest.approx(6.0)


@pytest.mark.parametrize(("stream", "seed"), [(30.0, 1), (120.0, 2), (400.0, 3)])
def test_no_run_delivers_more_than_the_bound(stream: float, seed: int) -> None:
    result = run_lifelong(VMAC, 1800.0, stream=stream, warmup_s=300.0, seed=seed)
    assert result["collisions"] == 0 and not result["deadlock"]
    assert result["throughput_pallets_per_hour"] <= result["throughput_bound_pallets_per_hour"]
    assert result["bound_over_throughput"] is None or result["bound_over_throughput"] >= 1.0
