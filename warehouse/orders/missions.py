"""Turn a truck order into pallet missions, grouped in the order the truck must be loaded.

The truck is loaded last stop first (paper, Table II): every pallet for stop k must be on the
truck before any pallet for stop k-1; within a stop any order will do. So group 0 holds the
last stop's missions and the supervisor releases group r+1 only when group r is delivered.
"""

from __future__ import annotations

from dataclasses import dataclass

from warehouse.model import Node, Warehouse
from warehouse.orders.model import TruckOrder
from warehouse.orders.source import OrderSource, Place


@dataclass(frozen=True)
class Mission:
    """One pallet from `loading_station` to `truck` (both node ids of the Warehouse).

    `stop` is the 1-based stop number of the order file (stop 1 is delivered first);
    `rank` is the loading group (0 = loaded first = the last stop). `pallet` is spelled as the
    map's loading station spells it. `id` is f"{order_id}/s{stop}/{pallet}/{k}", k = 1, 2, ...
    within the stop, so the same order always gives the same ids.
    """

    id: str
    order_id: str
    truck: str
    stop: int
    rank: int
    pallet: str
    loading_station: str


def find_truck(warehouse: Warehouse, name: str) -> Node | None:
    """The unloading station called `name` (case-insensitive, by node id or station name)."""
    key = name.casefold()
    for node in warehouse.trucks:
        if node.id.casefold() == key or (node.name is not None and node.name.casefold() == key):
            return node
    return None


def _truck_node(order: TruckOrder, warehouse: Warehouse, place: Place) -> Node:
    truck = find_truck(warehouse, order.truck)
    if truck is None:
        known = ", ".join(node.id for node in warehouse.trucks) or "none"
        raise place.error(f"unknown truck {order.truck!r} (trucks on this map: {known})")
    return truck


def _loading_node(pallet: str, warehouse: Warehouse, place: Place) -> Node:
    station = warehouse.loading_station_for(pallet)
    if station is None:
        known = sorted({n.pallet for n in warehouse.loading_stations if n.pallet is not None})
        raise place.error(
            f"no loading station produces pallet type {pallet!r} "
            f"(this map produces: {', '.join(known) or 'none'})"
        )
    return station


def plan_missions(
    order: TruckOrder, order_id: str, warehouse: Warehouse, source: OrderSource | None = None
) -> list[list[Mission]]:
    """The order's missions grouped by stop, in loading order (last stop first).

    Raises OrderError for a truck or pallet type the map does not have; `source` (from the
    readers) makes the error point at the file and line, otherwise it names the order id.
    """
    places = source or OrderSource(Place(f"order {order_id}"))
    truck = _truck_node(order, warehouse, places.truck)
    groups: list[list[Mission]] = []
    for rank, index in enumerate(reversed(range(len(order.stops)))):
        group: list[Mission] = []
        for pallet, count in order.stops[index].pallets.items():
            station = _loading_node(pallet, warehouse, places.pallet(index, pallet))
            name = station.pallet or pallet
            group.extend(
                Mission(
                    id=f"{order_id}/s{index + 1}/{name}/{k}",
                    order_id=order_id,
                    truck=truck.id,
                    stop=index + 1,
                    rank=rank,
                    pallet=name,
                    loading_station=station.id,
                )
                for k in range(1, count + 1)
            )
        groups.append(group)
    return groups
