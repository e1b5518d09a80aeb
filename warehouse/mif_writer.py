"""Write a floorplan drawing as MapInfo MIF/MID, in either convention and any of three units.

The generator (`warehouse.generator`) and the test fixtures draw in metres; this module writes
what a user's CAD export would look like: `CoordSys NonEarth Units "cm"` with coordinates in
centimetres, the NIST World Generator's `Description`/`Name` columns or our `kind`/`name`/
`pallet` columns (maps/README.md). `warehouse.mif` reads the files back into metres.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from warehouse.model import Point

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
"""Metres per file unit of the units the writer knows."""
CONVENTIONS = ("nist", "ours")
STATION_KINDS = ("loading", "unloading", "dock")
_NIST_DESCRIPTION = {"floor": "Room", "wall": "Wall", "obstacle": "Shelf", "lane": "Lane"}


@dataclass(frozen=True)
class Shape:
    """One object: `kind` as in our convention (floor, wall, obstacle, loading, unloading,
    dock, lane); a Region ring for floor/wall/obstacle (not closed), one point for a station,
    a polyline for a lane. Metres. A lane's `oneway` and `capacity` are written as given
    (maps/README.md, "Explicit lanes"); the columns exist only if some shape has a value."""

    kind: str
    name: str
    coords: tuple[Point, ...]
    pallet: str = ""
    oneway: str = ""
    capacity: str = ""


@dataclass(frozen=True)
class Drawing:
    name: str
    shapes: tuple[Shape, ...]


def rect(x0: float, y0: float, x1: float, y1: float) -> tuple[Point, ...]:
    """The ring of an axis-aligned rectangle."""
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def write_mif(drawing: Drawing, stem: Path, units: str = "m", convention: str = "ours") -> Path:
    """Write `stem`.mif and `stem`.mid; returns the .mif path. Station names must follow the
    NIST pattern (`Loading-<pallet>`, `Truck-<n>`, `Dock-<n>`) for `convention="nist"`."""
    if units not in UNITS:
        raise ValueError(f"unknown units {units!r}; choose one of {', '.join(UNITS)}")
    if convention not in CONVENTIONS:
        raise ValueError(f"unknown convention {convention!r}")
    scale = 1.0 / UNITS[units]
    points = [c for shape in drawing.shapes for c in shape.coords]
    xs, ys = [x * scale for x, _ in points], [y * scale for _, y in points]
    margin = 10.0 * scale
    columns = ["Description", "Name"] if convention == "nist" else ["kind", "name", "pallet"]
    rules = any(shape.oneway or shape.capacity for shape in drawing.shapes)
    if rules:
        columns += ["oneway", "capacity"]
    head = [
        "Version 300",
        'Charset "Neutral"',
        'Delimiter ","',
        f'CoordSys NonEarth Units "{units}" Bounds ({_n(min(xs) - margin)}, '
        f"{_n(min(ys) - margin)}) ({_n(max(xs) + margin)}, {_n(max(ys) + margin)})",
        f"Columns {len(columns)}",
        *(f"  {column} Char(32)" for column in columns),
        "Data",
        "",
    ]
    body: list[str] = []
    rows: list[str] = []
    for shape in drawing.shapes:
        body.extend(_object(shape, scale))
        values = [*_values(shape, convention), *((shape.oneway, shape.capacity) if rules else ())]
        rows.append(",".join(f'"{value}"' for value in values))
    mif = stem.with_suffix(".mif")
    mif.write_text("\n".join(head + body) + "\n", encoding="utf-8")
    stem.with_suffix(".mid").write_text("\n".join(rows) + "\n", encoding="utf-8")
    return mif


def _object(shape: Shape, scale: float) -> list[str]:
    coords = [(x * scale, y * scale) for x, y in shape.coords]
    if shape.kind in STATION_KINDS:
        ((x, y),) = coords
        return [f"Point {_n(x)} {_n(y)}"]
    if shape.kind == "lane":
        return [f"Pline {len(coords)}", *(f"{_n(x)} {_n(y)}" for x, y in coords)]
    ring = [*coords, coords[0]]
    return ["Region 1", f"  {len(ring)}", *(f"{_n(x)} {_n(y)}" for x, y in ring)]


def _values(shape: Shape, convention: str) -> Sequence[str]:
    if convention == "ours":
        return (shape.kind, shape.name, shape.pallet)
    return (_NIST_DESCRIPTION.get(shape.kind, "CSG"), shape.name)


def _n(value: float) -> str:
    return f"{value:.10g}"
