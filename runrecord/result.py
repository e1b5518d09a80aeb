"""A run's figures, typed: what WAREHOUSim's `--json` prints, what `/status` answers live, and
what a log's result line holds, with the one reading of them (clean, safe, status word).

Each is a TypedDict, so the JSON stays exactly the dict that is built (keys in the order
written) while every module that builds or reads one is checked against the same key names.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NotRequired, TypedDict

TABLE_III = ("distance_m", "makespan_s", "idle_pct", "waiting_pct", "pallets_delivered")
"""The figures a result line must carry as numbers (the report's Table III)."""
LIFELONG = ("throughput_pallets_per_hour", "idle_pct", "waiting_pct", "pallets_delivered")
"""What a lifelong run's result line must hold instead (it runs to a horizon: no makespan)."""


class Figures(TypedDict):
    """What a Table III row and the run's status read, from a simulated or a live run."""

    distance_m: float
    makespan_s: float
    idle_pct: float
    waiting_pct: float
    drop_gate_pct: float
    pallets_delivered: int
    pallets_ordered: int
    collisions: int
    deadlock: bool
    order_violations: int
    lower_bound_s: float | None
    moves_held: int
    safety_violations: NotRequired[list[dict[str, Any]]]


class WindowFigures(TypedDict):
    """A lifelong run's steady-state figures over [warm-up, horizon] (`WindowStats`)."""

    warmup_s: float
    horizon_s: float
    throughput_pallets_per_hour: float
    pallets_in_window: int
    orders_loaded_in_window: int
    lead_time_p50_s: float | None
    lead_time_p95_s: float | None
    lead_time_max_s: float | None
    utilisation_pct: float
    idle_pct: float
    waiting_pct: float
    distance_in_window_m: float
    orders_released: int
    orders_loaded: int
    orders_open_at_horizon: int


class SimulatedRun(TypedDict):
    """What every WAREHOUSim result carries to be reproduced and judged, whatever its kind."""

    map: str
    vehicles: int
    planner: str
    policy: str
    seed: int
    deadlock_detail: str | None
    decisions: int
    min_center_distance_m: float
    simulated_end_s: float
    wall_s: float
    parameters: dict[str, Any]
    timing: dict[str, Any]
    settings: dict[str, Any]  # the whole settings tree (`server.core.settings.Settings.recorded`)


class LifelongResult(WindowFigures, SimulatedRun):
    """One lifelong WAREHOUSim run (`loadmaster sim --stream/--arrivals --json`)."""

    arrivals: dict[str, Any]
    throughput_bound_pallets_per_hour: float
    throughput_bound_limit: str
    bound_over_throughput: float | None
    pallets_delivered: int
    collisions: int
    deadlock: bool
    order_violations: int
    safety_violations: list[dict[str, Any]]
    moves_held: int


class Bounds(TypedDict):
    work_s: float | None
    chain_s: float | None
    longest_mission_s: float | None


class RunResult(Figures, SimulatedRun):
    """One WAREHOUSim run (`loadmaster sim --json`), with all it needs to be reproduced."""

    orders: list[str]
    lanes: str
    gap_to_lower_bound_pct: float | None
    distance_bound_m: float | None
    gap_to_distance_bound_pct: float | None
    bounds: Bounds
    missions_handed_over: int
    pallets_lost: int
    scenario: NotRequired[str]


class LiveStatus(Figures):
    """The live service's `/status`: the keys of a run result measured so far, `live: true`."""

    map: str
    orders: list[str]
    vehicles: int
    planner: str
    policy: str
    seed: int
    footprint_overlaps: int
    near_misses: int
    lane_violations: int
    halted: str | None
    recovering: list[str]
    decisions: int
    missions_handed_over: int
    pallets_lost: int
    wall_s: float
    sim_s: float
    live: bool
    throughput_pallets_per_hour: float | None  # over the last simulated hour
    lead_time_p50_s: float | None  # order arrival to truck loaded
    lead_time_p95_s: float | None
    orders_loaded: int
    orders_open: int


def status_of(result: Figures) -> str:
    """One word for the run: DEADLOCK, UNSAFE, OUT OF ORDER, INCOMPLETE or ok."""
    if result["deadlock"]:
        return "DEADLOCK"
    if result["collisions"] or result.get("safety_violations"):
        return "UNSAFE"
    if result["order_violations"]:
        return "OUT OF ORDER"
    if result["pallets_delivered"] < result["pallets_ordered"]:
        return "INCOMPLETE"
    return "ok"


def is_safe(result: Mapping[str, object]) -> bool:
    """No collision, deadlock or loading-order violation (a lifelong run, whose result is not
    a `RunResult`, may end with orders still open at its horizon)."""
    return (
        not result["deadlock"]
        and not result.get("collisions")
        and not result.get("safety_violations")
        and result["order_violations"] == 0
    )


def is_clean(result: RunResult) -> bool:
    """Every pallet delivered, in order, without a collision, deadlock or other violation."""
    return is_safe(result) and result["pallets_delivered"] == result["pallets_ordered"]
