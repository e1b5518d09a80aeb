"""Order sources for WAREHOUSim: which truck orders arrive, and when (simulated seconds).

Three sources, each a list of `Arrival`s sorted by time, so a run records exactly what it was
given:
- `all_at_start`: every order at t = 0 (the paper's scenarios);
- `read_arrivals`: a JSON file of release times, a list of `{"at": SECONDS, "order": ORDER}`
  where ORDER is the path of an .xml or .json order file (relative to the arrivals file) or an
  inline JSON order such as `{"truck": "Truck-1", "stops": [{"pallets": {"A": 2}}]}`;
  an order without an `id` is called after its file, or `arrival-K` (K = 1-based index);
- `random_stream`: a seeded Poisson stream at a rate in orders per hour, trucks drawn from the
  map's unloading stations and pallets from its loading stations' types.

Ids must be unique across a source: mission ids are built from them. A later order for the
same truck is the next truck at that station; the engine holds it until the one before is
loaded.
"""

from __future__ import annotations

import json
import random
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from server.core.settings import LifelongSettings
from warehouse.errors import InputError
from warehouse.model import Warehouse
from warehouse.orders import plan_missions, read_order_file, read_order_json
from warehouse.orders.model import Stop, TruckOrder
from warehouse.orders.source import SourcedOrder
from warehousim.engine import SimOrder

__all__ = ["Arrival", "all_at_start", "read_arrivals", "random_stream"]


@dataclass(frozen=True)
class Arrival:
    """Order `order` becomes known at `at` seconds."""

    at: float
    order: SimOrder

    @property
    def truck(self) -> str:
        """The unloading station (node id) the order loads."""
        return self.order.groups[0][0].truck


def all_at_start(orders: Sequence[SimOrder]) -> list[Arrival]:
    return [Arrival(0.0, order) for order in orders]


def _plan(sourced: SourcedOrder, order_id: str, warehouse: Warehouse) -> SimOrder:
    groups = plan_missions(sourced.order, order_id, warehouse, sourced.source)
    return SimOrder(order_id, tuple(tuple(g) for g in groups))


def _entry(item: Any, index: int, base: Path, where: str) -> tuple[float, SourcedOrder, str]:
    if not isinstance(item, dict) or set(item) != {"at", "order"}:
        raise InputError(where, 'each arrival must be {"at": seconds, "order": file or order}')
    at = item["at"]
    if isinstance(at, bool) or not isinstance(at, int | float) or not at >= 0:
        raise InputError(where, f"arrival {index}: 'at' must be a number of seconds >= 0")
    order = item["order"]
    if isinstance(order, str):
        path = base / order
        sourced = read_order_file(path)
        return float(at), sourced, sourced.order.id or path.stem
    if isinstance(order, dict):
        sourced = read_order_json(order, f"{where}[{index - 1}].order")
        return float(at), sourced, sourced.order.id or f"arrival-{index}"
    raise InputError(where, f"arrival {index}: 'order' must be a file path or a JSON order")


def read_arrivals(path: Path, warehouse: Warehouse) -> list[Arrival]:
    """The arrivals listed in `path`, checked against the map, sorted by time (stable)."""
    where = str(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise InputError(where, f"cannot read arrivals: {error}") from None
    if not isinstance(data, list):
        raise InputError(where, "arrivals must be a JSON list")
    arrivals: list[Arrival] = []
    seen: set[str] = set()
    for index, item in enumerate(data, start=1):
        at, sourced, order_id = _entry(item, index, path.parent, where)
        if order_id in seen:
            raise InputError(where, f"arrival {index}: order id {order_id!r} is used twice")
        seen.add(order_id)
        arrivals.append(Arrival(at, _plan(sourced, order_id, warehouse)))
    return sorted(arrivals, key=lambda a: a.at)


def random_stream(
    warehouse: Warehouse,
    orders_per_hour: float,
    horizon_s: float,
    seed: int = 0,
    mix: LifelongSettings | None = None,
) -> list[Arrival]:
    """A Poisson stream of random orders from t = 0 up to `horizon_s` (same seed, same stream).

    Gaps between arrivals are exponential with mean 3600 / `orders_per_hour` seconds; the
    truck and each pallet's type are drawn uniformly from what the map has.
    """
    if not orders_per_hour > 0:
        raise InputError(
            "--stream", f"the arrival rate must be > 0 orders/h, got {orders_per_hour}"
        )
    trucks = [n.id for n in warehouse.trucks]
    pallets = sorted({n.pallet for n in warehouse.loading_stations if n.pallet is not None})
    if not trucks or not pallets:
        raise InputError(warehouse.name, "a stream needs a truck and a loading station")
    mix = mix or LifelongSettings()
    rng = random.Random(seed)
    arrivals: list[Arrival] = []
    at = rng.expovariate(orders_per_hour / 3600.0)
    while at < horizon_s:
        order_id = f"R{len(arrivals) + 1:05d}"
        order = _random_order(rng, order_id, trucks, pallets, mix)
        groups = plan_missions(order, order_id, warehouse)
        arrivals.append(Arrival(at, SimOrder(order_id, tuple(tuple(g) for g in groups))))
        at += rng.expovariate(orders_per_hour / 3600.0)
    return arrivals


def _random_order(
    rng: random.Random, order_id: str, trucks: list[str], pallets: list[str], mix: LifelongSettings
) -> TruckOrder:
    stops: list[Stop] = []
    for _ in range(rng.randint(*mix.stops)):
        counts: dict[str, int] = {}
        for _ in range(rng.randint(*mix.pallets_per_stop)):
            pallet = rng.choice(pallets)
            counts[pallet] = counts.get(pallet, 0) + 1
        stops.append(Stop(pallets=counts))
    return TruckOrder(id=order_id, truck=rng.choice(trucks), stops=stops)
