"""Orders that arrive one after another, as the live service hears them (one POST at a time).

`python -m bench.order_gap [--gaps 0.5 5 30]` prints JSON: S1-S3 in WAREHOUSim with every
order known at t = 0 (planned together), and with each next order `gap` simulated seconds after
the one before, each as a makespan and its ratio to "together". The supervisor replans every
vehicle still on its way to a pallet when an order arrives, so a short gap should cost little.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from warehouse.mapfile import load_map
from warehouse.oneway import LaneLayout
from warehousim.arrivals import Arrival
from warehousim.engine import Engine, SimConfig
from warehousim.runner import SCENARIOS, load_truck_orders, scenario_files


def makespan(scenario: str, gap: float | None) -> dict[str, Any]:
    """One default run; `gap` None: all orders at t = 0, else order k arrives at k * gap."""
    map_path, order_paths = scenario_files(scenario)
    warehouse = load_map(map_path, LaneLayout.ONE_WAY).warehouse
    orders = load_truck_orders(order_paths, warehouse)
    docks = [d.id for d in warehouse.docks]
    if gap is None:
        engine = Engine(warehouse, orders, docks, SimConfig())
    else:
        arrivals = [Arrival(k * gap, order) for k, order in enumerate(orders)]
        engine = Engine(warehouse, [], docks, SimConfig(), arrivals=arrivals)
    outcome = engine.run()
    clean = outcome.finished and not outcome.deadlock and not outcome.violations
    return {"makespan_s": round(outcome.makespan_s, 2), "clean": clean}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--gaps", type=float, nargs="+", default=[0.5, 5.0, 30.0])
    args = parser.parse_args()
    table: dict[str, Any] = {}
    for scenario in SCENARIOS:
        together = makespan(scenario, None)
        row: dict[str, Any] = {"together": together}
        for gap in args.gaps:
            apart = makespan(scenario, gap)
            apart["ratio_to_together"] = round(apart["makespan_s"] / together["makespan_s"], 3)
            row[f"gap_{gap:g}_s"] = apart
        table[scenario] = row
    print(json.dumps({"benchmark": "order_gap", "scenarios": table}, indent=2))


if __name__ == "__main__":
    main()
