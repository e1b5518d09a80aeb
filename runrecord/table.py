"""The paper's Table III as text: one row per run (simulated or live), times as m:ss."""

from __future__ import annotations

from collections.abc import Sequence

from runrecord.result import Figures, status_of

COLUMNS = ("run", "distance", "time", "pallets", "idle", "waiting", "bound", "held", "status")


def clock(seconds: float) -> str:
    minutes, rest = divmod(round(seconds), 60)
    return f"{minutes}:{rest:02d}"


def row(label: str, result: Figures) -> tuple[str, ...]:
    return (
        label,
        f"{result['distance_m']:.0f} m",
        clock(result["makespan_s"]),
        f"{result['pallets_delivered']}/{result['pallets_ordered']}",
        f"{result['idle_pct']:.2f}%",
        f"{result['waiting_pct']:.2f}%",
        clock(bound) if (bound := result["lower_bound_s"]) else "-",
        str(result["moves_held"]),
        status_of(result),
    )


def render(rows: Sequence[tuple[str, ...]]) -> str:
    table = [COLUMNS, *rows]
    widths = [max(len(r[i]) for r in table) for i in range(len(COLUMNS))]
    return "\n".join(
        "  ".join(cell.ljust(w) for cell, w in zip(r, widths, strict=True)) for r in table
    )
