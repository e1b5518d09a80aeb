"""`loadmaster orders FILE... --map MAP [--json]`: check order files against a map and list
their missions in loading order, so a user can fix an order before the supervisor sees it.

Every file is checked (not just up to the first bad one); each problem is one line on stderr
and the exit status is 2 if there was any.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

from warehouse.errors import InputError, OrderError
from warehouse.model import Warehouse
from warehouse.orders.files import read_order_file
from warehouse.orders.missions import Mission, plan_missions


@dataclass(frozen=True)
class PlannedOrder:
    """One checked file: its order id, truck and mission groups in loading order."""

    path: Path
    order_id: str
    truck: str
    groups: list[list[Mission]]


def plan_file(path: Path, warehouse: Warehouse) -> PlannedOrder:
    """Read one order file and plan it; the order id defaults to the file name's stem."""
    sourced = read_order_file(path)
    order_id = sourced.order.id or path.stem
    groups = plan_missions(sourced.order, order_id, warehouse, sourced.source)
    return PlannedOrder(path, order_id, groups[0][0].truck, groups)


def plan_files(
    paths: list[Path], warehouse: Warehouse
) -> tuple[list[PlannedOrder], list[InputError]]:
    """Every file planned or its error; a second file with an order id already used is an
    error, since mission ids (and the supervisor's bookkeeping) are per order id."""
    planned: list[PlannedOrder] = []
    errors: list[InputError] = []
    seen: dict[str, Path] = {}
    for path in paths:
        try:
            result = plan_file(path, warehouse)
        except InputError as error:
            errors.append(error)
            continue
        if result.order_id in seen:
            other = seen[result.order_id]
            what = f"order id {result.order_id!r} is also used by {other}"
            errors.append(OrderError(str(path), what))
            continue
        seen[result.order_id] = path
        planned.append(result)
    return planned, errors


def format_text(planned: PlannedOrder) -> str:
    """A readable listing: one line per loading group, in the order the truck is loaded."""
    count = sum(len(group) for group in planned.groups)
    lines = [
        f"{planned.path}: order {planned.order_id} -> {planned.truck}, "
        f"{count} pallets in {len(planned.groups)} loading groups (last stop first)"
    ]
    for group in planned.groups:
        head = group[0]
        pallets = ", ".join(f"{m.pallet} from {m.loading_station}" for m in group)
        lines.append(f"  load {head.rank + 1}: stop {head.stop}: {pallets}")
    return "\n".join(lines)


def as_json(planned: PlannedOrder) -> dict[str, object]:
    return {
        "file": str(planned.path),
        "order_id": planned.order_id,
        "truck": planned.truck,
        "groups": [[asdict(mission) for mission in group] for group in planned.groups],
    }


def run(args: argparse.Namespace) -> int:
    from warehouse.mapfile import load_map

    warehouse = load_map(args.map).warehouse
    planned, errors = plan_files(list(args.files), warehouse)
    if args.json:
        print(json.dumps({"orders": [as_json(p) for p in planned]}, indent=2))
    else:
        for order in planned:
            print(format_text(order))
    for error in errors:
        print(f"loadmaster orders: {error}", file=sys.stderr)
    return 2 if errors else 0
