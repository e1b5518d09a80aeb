"""Write the reference floorplans in maps/ (run `python maps/make_maps.py` from the repo).

The MIF/MID files are the product; this script only keeps their geometry readable and
reproducible. vmac2011 uses the NIST World Generator convention, the others ours.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent

Rect = tuple[float, float, float, float]


@dataclass(frozen=True)
class Obj:
    """One MIF object with its MID values; `rect` or `point` is set."""

    values: tuple[str, ...]
    rect: Rect | None = None
    point: tuple[float, float] | None = None


def write_mif(
    stem: str, columns: Sequence[str], bounds: Rect, objects: Sequence[Obj], units: str = "m"
) -> None:
    x0, y0, x1, y1 = bounds
    head = [
        "Version 300",
        'Charset "Neutral"',
        'Delimiter ","',
        f'CoordSys NonEarth Units "{units}" '
        f"Bounds ({x0 - 10:g}, {y0 - 10:g}) ({x1 + 10:g}, {y1 + 10:g})",
        f"Columns {len(columns)}",
        *(f"  {name} Char(32)" for name in columns),
        "Data",
        "",
    ]
    body: list[str] = []
    for obj in objects:
        if obj.rect is not None:
            a, b, c, d = obj.rect
            body += ["Region 1", "  5", f"{a:g} {b:g}", f"{c:g} {b:g}", f"{c:g} {d:g}"]
            body += [f"{a:g} {d:g}", f"{a:g} {b:g}"]
        elif obj.point is not None:
            body.append(f"Point {obj.point[0]:g} {obj.point[1]:g}")
    rows = [",".join(f'"{v}"' for v in obj.values) for obj in objects]
    (HERE / f"{stem}.mif").write_text("\n".join(head + body) + "\n")
    (HERE / f"{stem}.mid").write_text("\n".join(rows) + "\n")


def vmac2011() -> None:
    """Fig. 1 of the paper in spirit: docks bottom left, loading stations on the left wall,
    trucks behind a partition on the right, racks in between."""
    room = (0.0, 0.0, 36.0, 24.0)
    walls = [
        (6.5, 6.5, 14.0, 9.5),
        (6.5, 12.0, 14.0, 15.0),
        (6.5, 18.0, 14.0, 24.0 - 5.0),
        (17.0, 0.0, 19.5, 10.0),
        (17.0, 13.0, 19.5, 24.0 - 2.5),
        (22.5, 4.0, 27.0, 19.0),
        (29.5, 4.0, 29.8, 17.0),
    ]
    stations = {
        "Dock-1": (4.0, 0.6),
        "Dock-2": (7.0, 0.6),
        "Dock-3": (10.0, 0.6),
        "Dock-4": (13.0, 0.6),
        "Loading-A": (0.6, 11.0),
        "Loading-B": (0.6, 16.0),
        "Loading-C": (0.6, 21.0),
        "Truck-1": (35.4, 10.0),
        "Truck-2": (35.4, 19.0),
    }
    objects = [Obj(("Room", "Floor"), rect=room)]
    objects += [Obj(("Wall", f"Wall-{i}"), rect=w) for i, w in enumerate(walls, start=1)]
    objects += [Obj(("CSG", name), point=p) for name, p in stations.items()]
    write_mif("vmac2011", ["Description", "Name"], room, objects)


def narrow() -> None:
    """A grid of 1.5 m corridors between 1.5 m pillars: one AGV wide, driven both ways, with
    junctions every 3 m, so most lanes hold one AGV. Routes meet head-on, cross at every
    junction and queue at the stubs; every station sits at the end of its own 3.5 m stub."""
    room = (0.0, 0.0, 22.5, 13.5)
    blocks = [
        (1.5 + 3 * i, 1.5 + 3 * j, 3.0 + 3 * i, 3.0 + 3 * j) for i in range(7) for j in range(4)
    ]

    def stub(side: str, centre: float) -> tuple[Rect, tuple[float, float]]:
        lo, hi = centre - 0.75, centre + 0.75
        if side == "left":
            return (-3.5, lo, 0.0, hi), (-2.7, centre)
        if side == "right":
            return (22.5, lo, 26.0, hi), (25.2, centre)
        if side == "top":
            return (lo, 13.5, hi, 17.0), (centre, 16.2)
        return (lo, -3.5, hi, 0.0), (centre, -2.7)

    stubs = {
        "Loading-A": stub("left", 6.75),
        "Loading-B": stub("top", 9.75),
        "Loading-C": stub("right", 6.75),
        "Truck-1": stub("bottom", 12.75),
        "Truck-2": stub("top", 18.75),
        "Dock-1": stub("bottom", 3.75),
        "Dock-2": stub("bottom", 18.75),
        "Dock-3": stub("left", 12.75 - 3),
        "Dock-4": stub("top", 3.75),
    }
    kinds = {"Loading": "loading", "Truck": "unloading", "Dock": "dock"}
    objects = [Obj(("floor", "hall", ""), rect=room)]
    objects += [Obj(("floor", f"bay-{name}", ""), rect=r) for name, (r, _) in stubs.items()]
    objects += [Obj(("obstacle", f"rack-{i}", ""), rect=b) for i, b in enumerate(blocks, 1)]
    for name, (_, point) in stubs.items():
        prefix, suffix = name.split("-")
        pallet = suffix if prefix == "Loading" else ""
        objects.append(Obj((kinds[prefix], name, pallet), point=point))
    write_mif("narrow", ["kind", "name", "pallet"], (-3.5, -3.5, 26.0, 17.0), objects)


def large() -> None:
    """A 72 m x 44 m hall: 16 docks along the bottom, six loading stations on the left, four
    trucks on the right, a grid of racks."""
    room = (0.0, 0.0, 72.0, 44.0)
    racks = [
        (x, y, x + 8.0, y + 4.0) for x in (12.0, 24.0, 36.0, 48.0) for y in (8.0, 17.0, 26.0, 35.0)
    ]
    objects = [Obj(("floor", "hall", ""), rect=room)]
    objects += [Obj(("obstacle", f"rack-{i}", ""), rect=r) for i, r in enumerate(racks, 1)]
    for i in range(16):
        objects.append(Obj(("dock", f"Dock-{i + 1}", ""), point=(8.0 + 3.5 * i, 1.0)))
    for i, pallet in enumerate("ABCDEF"):
        objects.append(Obj(("loading", f"Loading-{pallet}", pallet), point=(1.0, 10.0 + 5.5 * i)))
    for i in range(4):
        objects.append(Obj(("unloading", f"Truck-{i + 1}", ""), point=(71.0, 10.0 + 8.0 * i)))
    write_mif("large", ["kind", "name", "pallet"], room, objects)


if __name__ == "__main__":
    vmac2011()
    narrow()
    large()
