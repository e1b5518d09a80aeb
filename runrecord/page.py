"""The report page: one self-contained HTML file that links the PNGs written next to it.

Every figure cell carries `id="run<i>-<metric>"` and `data-value` with the unrounded number, so
tests (and scripts) can read the figures back and check them against the run's own metrics.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from html import escape
from typing import Any

from runrecord.table import clock

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em; color: #222; max-width: 1300px; }
table { border-collapse: collapse; margin: 0.8em 0; }
th, td { border: 1px solid #bbb; padding: 0.3em 0.7em; text-align: right; }
th { background: #eee; } td.text { text-align: left; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
.note { color: #8a4b00; } code { background: #f4f4f4; padding: 0 0.2em; }
"""
TABLE_III = (
    ("distance_m", "distance"),
    ("makespan_s", "time (m:ss)"),
    ("pallets_delivered", "pallets"),
    ("idle_pct", "idle"),
    ("waiting_pct", "waiting"),
    ("drop_gate_pct", "at drop gate"),
)


@dataclass(frozen=True)
class RunPage:
    """What the page shows for one run; `figures` are the Table III numbers."""

    index: int
    label: str
    log_path: str
    figures: Mapping[str, float]
    figures_source: str
    pallets_ordered: int | None
    reproduce: Mapping[str, Any]
    held_top: Sequence[tuple[str, float]]
    plots: Sequence[tuple[str, str]]  # (caption, PNG file name)
    notes: Sequence[str]


def render_page(runs: Sequence[RunPage], comparison_png: str | None) -> str:
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>Loadmaster run report</title>",
        f"<style>{_STYLE}</style></head><body>",
        "<h1>Loadmaster run report</h1>",
    ]
    if len(runs) > 1:
        parts += ["<h2>Comparison</h2>", _comparison_table(runs)]
        if comparison_png:
            parts.append(_img(comparison_png, "makespan, idle and waiting per run"))
    for run in runs:
        parts.append(_run_section(run))
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _cell(run: RunPage, key: str, ordered: int | None = None) -> str:
    value = run.figures[key]
    if key == "distance_m":
        shown = f"{value:.1f} m"
    elif key == "makespan_s":
        shown = clock(value)
    elif key == "pallets_delivered":
        shown = f"{value:.0f}" + (f"/{ordered}" if ordered is not None else "")
    else:
        shown = f"{value:.2f}%"
    return f'<td id="run{run.index}-{key}" data-value="{value!r}">{shown}</td>'


def _table_iii(run: RunPage) -> str:
    head = "".join(f"<th>{name}</th>" for _, name in TABLE_III)
    cells = "".join(_cell(run, key, run.pallets_ordered) for key, _ in TABLE_III)
    return f"<table><tr>{head}</tr><tr>{cells}</tr></table>"


def _comparison_table(runs: Sequence[RunPage]) -> str:
    head = "<tr><th>#</th><th>run</th><th>planner</th><th>policy</th><th>seed</th>"
    head += "".join(f"<th>{name}</th>" for _, name in TABLE_III) + "<th>figures</th></tr>"
    rows = []
    for run in runs:
        text = "".join(
            f'<td class="text">{escape(str(run.reproduce.get(key, "-")))}</td>'
            for key in ("planner", "policy", "seed")
        )
        figures = "".join(
            _cell(run, key, run.pallets_ordered).replace(' id="', ' id="cmp-', 1)
            for key, _ in TABLE_III
        )
        rows.append(
            f'<tr><td>{run.index + 1}</td><td class="text">{escape(run.label)}</td>{text}'
            f'{figures}<td class="text">{escape(run.figures_source)}</td></tr>'
        )
    return f"<table>{head}{''.join(rows)}</table>"


def _run_section(run: RunPage) -> str:
    parts = [
        f'<section id="run{run.index}"><h2>Run {run.index + 1}: {escape(run.label)}</h2>',
        f"<p>Log <code>{escape(run.log_path)}</code>. Table III figures "
        f"{escape(run.figures_source)}.</p>",
        _table_iii(run),
    ]
    parts += [f'<p class="note">{escape(note)}</p>' for note in run.notes]
    parts.append("<h3>To reproduce</h3>" + _reproduce(run.reproduce))
    for caption, png in run.plots:
        parts.append(f"<h3>{escape(caption)}</h3>" + _img(png, caption))
    if run.held_top:
        rows = "".join(
            f'<tr><td class="text">{escape(node)}</td><td>{seconds:.1f}</td></tr>'
            for node, seconds in run.held_top
        )
        parts.append(
            "<h3>Nodes where vehicles were held longest</h3>"
            f"<table><tr><th>node</th><th>held (s)</th></tr>{rows}</table>"
        )
    parts.append("</section>")
    return "\n".join(parts)


def _reproduce(values: Mapping[str, Any]) -> str:
    rows = "".join(
        f'<tr><th>{escape(key)}</th><td class="text">{escape(_text(value))}</td></tr>'
        for key, value in values.items()
    )
    return f"<table>{rows}</table>"


def _text(value: Any) -> str:
    if isinstance(value, list):
        return ", ".join(str(v) for v in value)
    return str(value)


def _img(png: str, alt: str) -> str:
    return f'<img src="{escape(png)}" alt="{escape(alt)}">'
