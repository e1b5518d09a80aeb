"""The replay's views (`runrecord.views`): a WAREHOUSim log folded to what the live service's
status endpoints would say at a time, phases in the core's names."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from runrecord.reader import read_run_log
from runrecord.views import ReplayState
from server.core.supervisor import Phase
from warehouse.model import Warehouse

StateAt = Callable[[float], ReplayState]
END = float("inf")


@pytest.fixture
def log_path(run_log: Path) -> Path:
    return run_log


@pytest.fixture
def state_at(log_path: Path) -> StateAt:
    """The views folded from every record up to a time (a fresh fold each call)."""
    log = read_run_log(log_path)
    data = json.loads((log_path.parent / log.header["map"]).read_text(encoding="utf-8"))
    warehouse = Warehouse.from_geojson(data)

    def fold_to(t: float) -> ReplayState:
        state = ReplayState(warehouse, str(log_path))
        for record in log.records:
            if record.t > t:
                break
            state.apply(record)
        state.advance(min(t, log.end_s))
        return state

    return fold_to


def records(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]


def test_whole_log_folds_to_every_pallet_loaded_and_every_vehicle_parked(
    state_at: StateAt,
) -> None:
    state = state_at(END)
    status = state.status_json()
    assert status["pallets_delivered"] == status["pallets_ordered"] == 4
    assert {v["phase"] for v in state.vehicles_json()} == {"parked"}
    assert all(not v["released"] for v in state.vehicles_json())
    orders = {o["id"]: o for o in state.orders_json()}
    assert orders["T1"]["state"] == "completed"
    assert [d["stop"] for d in orders["T1"]["loaded"]] == [2, 2, 1]  # last stop loaded first
    assert [d["sequence"] for d in orders["T1"]["loaded"]] == [1, 2, 3]


def test_distance_counts_granted_lanes_as_the_supervisor_does(
    state_at: StateAt, log_path: Path
) -> None:
    granted = [
        r["lane"] for r in records(log_path) if r.get("output") == "Proceed" and r.get("lane")
    ]
    expected = sum(state_at(0).warehouse.lanes[lane].length_m for lane in granted)
    status = state_at(END).status_json()
    assert status["distance_m"] == pytest.approx(expected, abs=0.01)


def test_vehicle_at_a_hold_reports_the_reason_until_it_may_proceed(
    state_at: StateAt, log_path: Path
) -> None:
    hold = next(r for r in records(log_path) if r.get("output") == "Hold")
    view = {v["id"]: v for v in state_at(hold["t"]).vehicles_json()}[hold["vehicle"]]
    assert view["held"] == hold["reason"]
    assert state_at(hold["t"]).status_json()["held"] >= 1


def test_released_lanes_are_freed_when_the_vehicle_clears_the_node_ahead(
    state_at: StateAt, log_path: Path
) -> None:
    log = records(log_path)
    grant = next(r for r in log if r.get("output") == "Proceed" and r["kind"] == "cross")
    vehicle = grant["vehicle"]
    cleared = next(
        r
        for r in log
        if r.get("event") == "Cleared" and r["vehicle"] == vehicle and r["node"] == grant["to"]
    )
    held = {v["id"]: v for v in state_at(grant["t"]).vehicles_json()}[vehicle]
    assert grant["lane"] in held["released"]
    later = {v["id"]: v for v in state_at(cleared["t"]).vehicles_json()}[vehicle]
    assert grant["lane"] not in later["released"]


def test_a_vehicle_is_loading_from_its_arrival_at_the_loading_station(
    state_at: StateAt, log_path: Path
) -> None:
    log = records(log_path)
    lift = next(r for r in log if r.get("output") == "Lift")
    arrivals = [
        r
        for r in log
        if r.get("event") == "Arrived" and r["vehicle"] == lift["vehicle"] and r["t"] <= lift["t"]
    ]
    view = {v["id"]: v for v in state_at(arrivals[-1]["t"]).vehicles_json()}[lift["vehicle"]]
    assert view["phase"] == Phase.LOADING and view["carrying"] is None
    lifted = next(
        r
        for r in log
        if r.get("event") == "Lifted" and r["vehicle"] == lift["vehicle"] and r["t"] >= lift["t"]
    )
    view = {v["id"]: v for v in state_at(lifted["t"]).vehicles_json()}[lift["vehicle"]]
    carrying = (Phase.TO_DROP, Phase.WAITING_TO_DROP)  # the latter: an earlier stop is still out
    assert view["phase"] in carrying and view["carrying"] is not None
