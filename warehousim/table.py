"""The paper's Table III as text: one row per run, times as m:ss."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

COLUMNS = ("run", "distance", "time", "pallets", "idle", "waiting", "bound", "held", "status")


def clock(seconds: float) -> str:
    minutes, rest = divmod(round(seconds), 60)
    return f"{minutes}:{rest:02d}"


def status_of(result: dict[str, Any]) -> str:
    if result["deadlock"]:
        return "DEADLOCK"
    if result["collisions"] or result["safety_violations"]:
        return "UNSAFE"
    if result["order_violations"]:
        return "OUT OF ORDER"
    if result["pallets_delivered"] < result["pallets_ordered"]:
        return "INCOMPLETE"
    return "ok"


def row(label: str, result: dict[str, Any]) -> tuple[str, ...]:
    return (
        label,
        f"{result['distance_m']:.0f} m",
        clock(result["makespan_s"]),
        f"{result['pallets_delivered']}/{result['pallets_ordered']}",
        f"{result['idle_pct']:.2f}%",
        f"{result['waiting_pct']:.2f}%",
        clock(result["lower_bound_s"]) if result.get("lower_bound_s") else "-",
        str(result["moves_held"]),
        status_of(result),
    )


def render(rows: Sequence[tuple[str, ...]]) -> str:
    table = [COLUMNS, *rows]
    widths = [max(len(r[i]) for r in table) for i in range(len(COLUMNS))]
    return "\n".join(
        "  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)) for r in table
    )
