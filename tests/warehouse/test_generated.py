"""Generated warehouses: each builds a lane graph that keeps every separation rule and lets
WAREHOUSim deliver its orders cleanly, or is refused naming the station and what to change."""

from __future__ import annotations

import random
import re
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import networkx as nx
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from runrecord.result import is_clean
from warehouse.errors import MapError
from warehouse.floorplan import Floorplan
from warehouse.generator import SMALL, generate_hall, write_hall
from warehouse.mapfile import load_map
from warehouse.mif import read_floorplan
from warehouse.model import Warehouse
from warehouse.quality import all_reachable
from warehousim.runner import run_simulation

Problems = Callable[[Warehouse, Floorplan], list[str]]
ACTIONABLE = re.compile(r"object \d+: station \S+ at \([^)]*\) .*; .*(move|widen|set the station)")


@settings(
    max_examples=50,
    deadline=None,
    derandomize=True,  # the same 50 halls every run: CI must not fail on a hall nobody saw
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(seed=st.integers(0, 2**31 - 1))
def test_generated_hall_drives_cleanly_or_is_refused_with_a_remedy(
    seed: int, tmp_path: Path, layout_problems: Problems
) -> None:
    hall = generate_hall(seed, SMALL)
    mif, orders = write_hall(hall, tmp_path / str(seed))
    try:
        bundle = load_map(mif)
    except MapError as error:
        assert ACTIONABLE.search(str(error)), str(error)
        return
    assert layout_problems(bundle.warehouse, bundle.floorplan) == []
    assert nx.is_connected(bundle.warehouse.graph) and all_reachable(bundle.warehouse)
    vehicles = random.Random(seed).randint(2, len(bundle.warehouse.docks))
    result = run_simulation(mif, orders, vehicles=vehicles, seed=seed)
    assert is_clean(result), (result["deadlock_detail"], result["safety_violations"][:3])


def test_same_seed_draws_the_same_hall() -> None:
    assert generate_hall(7) == generate_hall(7)
    assert generate_hall(7) != generate_hall(8)


def test_written_hall_reads_back_in_metres_in_either_convention_and_any_unit(
    tmp_path: Path,
) -> None:
    hall = generate_hall(3, SMALL)
    length = hall.drawing.shapes[0].coords[2][0]
    for units in ("m", "cm", "mm"):
        for convention in ("nist", "ours"):
            variant = replace(hall, units=units, convention=convention)
            mif, _ = write_hall(variant, tmp_path / f"{units}-{convention}")
            plan = read_floorplan(mif)
            assert abs(plan.floor.bounds[2] - length) < 1e-6
            assert {m.name for m in plan.stations} == {
                s.name for s in hall.drawing.shapes if s.kind in ("loading", "unloading", "dock")
            }


def test_docks_past_a_cross_aisle_keep_square_bays(tmp_path: Path) -> None:
    """Full-size hall 24: joined in row order, the dock before a cross aisle leaned off its
    junction and pushed every later dock further aslant until Dock-14 found no bay. The dock
    nearest the junction now takes it first."""
    mif, _ = write_hall(generate_hall(24), tmp_path / "24")
    warehouse = load_map(mif).warehouse
    leans = []
    for dock in warehouse.docks:
        (x0, y0), (x1, y1) = warehouse.access_lane(dock.id).geometry[:2]
        leans.append(abs(x1 - x0) / abs(y1 - y0))
    assert max(leans) < 0.5
