"""Physics throughput: AGV-steps per second and real-time factor for 1 and 4 simulated AGVs.

Each AGV has its own World (as each agent process does) and drives laps around a shelf row,
its next lap released whenever less than a lap is left, so it never stands still. Run with
`python -m bench.physics`; prints JSON.
"""

from __future__ import annotations

import json
import platform
import time

from shapely.geometry import box
from shapely.ops import unary_union

from agents.vehicle import SimulatedVehicle
from warehouse.floorplan import Floorplan

DT = 0.01
SIM_S = 60.0
LANE_Y = (1.0, 4.0, 7.0, 10.0, 13.0)  # aisle centres between the shelf rows


def _hall() -> Floorplan:
    shelves = [box(2, y + 1, 38, y + 2) for y in LANE_Y[:-1]]
    return Floorplan("bench-hall", box(0, 0, 40, 14), unary_union(shelves), ())


def _lap(i: int) -> list[tuple[float, float]]:
    """A rectangle around shelf row i: out along one aisle, back along the next."""
    low, high = LANE_Y[i], LANE_Y[i + 1]
    return [(39.0, low), (39.0, high), (1.0, high), (1.0, low)]


def measure(vehicles: int, sim_s: float = SIM_S) -> dict[str, float]:
    hall = _hall()
    fleet = [SimulatedVehicle(hall, (1.0, LANE_Y[i], 0.0), DT) for i in range(vehicles)]
    laps = [_lap(i) for i in range(vehicles)]
    steps = round(sim_s / DT)
    started = time.perf_counter()
    for _ in range(steps):
        for vehicle, lap in zip(fleet, laps, strict=True):
            if vehicle.remaining_m < 40.0:
                vehicle.release(lap)
            vehicle.step()
    wall_s = time.perf_counter() - started
    return {
        "vehicles": vehicles,
        "simulated_s": sim_s,
        "wall_s": round(wall_s, 4),
        "agv_steps_per_s": round(vehicles * steps / wall_s),
        "real_time_factor": round(sim_s / wall_s, 1),
        "distance_m": round(sum(v.distance_m for v in fleet), 1),
        "wall_contacts": sum(v.wall_contacts for v in fleet),
    }


def main() -> None:
    result = {
        "benchmark": "physics",
        "dt_s": DT,
        "python": platform.python_version(),
        "runs": [measure(1), measure(4)],
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
