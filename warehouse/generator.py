"""Warehouse floorplans drawn at random the way halls are laid out, for tests and benchmarks.

A hall (20-150 m long) has a staging band along its bottom wall with a row of docks side by
side, a loading band on the left and a truck band on the right, and between them rack rows
(single or double deep) with aisles 1.6-4 m wide, cut by cross aisles; building columns stand
on a grid inside the racks and in the perimeter aisle. Loading stations stand on the left wall
or at the dead end of an aisle closed by a wall; trucks on the right wall. Each hall comes with
random truck orders, in random units (m, cm, mm) and either MIF convention, so a run exercises
the reader as much as the lane-graph builder. `synthetic.py` makes lane graphs without a
floorplan; this makes floorplans. Everything follows from the seed.

Docks are spaced 2.4-3.2 m apart: closer docks side by side cannot each have a bay of their
own under the lane rules (two right-angle junctions and an AGV between their zones, 2.35 m).
"""

from __future__ import annotations

import random
import string
from dataclasses import dataclass
from pathlib import Path

from warehouse.mif_writer import CONVENTIONS, UNITS, Drawing, Shape, rect, write_mif
from warehouse.orders import Stop, TruckOrder, order_to_xml

STATION_WALL_M = 0.7
"""Stations stand this far from the wall they are drawn along (0.55 m is the least)."""
PILLAR_M = 0.5


@dataclass(frozen=True)
class HallOptions:
    """Ranges the generator draws from; lengths in metres."""

    length_m: tuple[float, float] = (20.0, 150.0)
    width_m: tuple[float, float] = (16.0, 60.0)
    aisle_m: tuple[float, float] = (1.6, 4.0)
    cross_aisle_m: tuple[float, float] = (2.4, 4.0)
    dock_spacing_m: tuple[float, float] = (2.4, 3.2)
    max_docks: int = 24
    max_loading: int = 4
    max_trucks: int = 3
    max_pallets: int = 24


SMALL = HallOptions(length_m=(20.0, 32.0), width_m=(15.0, 20.0), max_docks=6, max_pallets=6)
"""Small halls for property tests: quick to build and to simulate."""


@dataclass(frozen=True)
class GeneratedHall:
    drawing: Drawing
    orders: tuple[TruckOrder, ...]
    seed: int
    units: str
    convention: str
    docks: int


def generate_hall(seed: int, options: HallOptions = HallOptions()) -> GeneratedHall:
    """The hall of `seed`: same seed and options, same drawing and orders."""
    rng = random.Random(seed)
    layout = _Layout(rng, options)
    shapes = [Shape("floor", "hall", rect(0.0, 0.0, layout.length, layout.width))]
    shapes += layout.racks()
    stations = layout.docks() + layout.loading() + layout.trucks()
    shapes += layout.pillars(stations)
    shapes += layout.dead_end_walls
    shapes += stations
    drawing = Drawing(f"hall-{seed}", tuple(shapes))
    pallets = [s.pallet for s in stations if s.kind == "loading"]
    trucks = [s.name for s in stations if s.kind == "unloading"]
    orders = _orders(rng, trucks, pallets, options.max_pallets)
    units = rng.choice(sorted(UNITS))
    convention = rng.choice(CONVENTIONS)
    docks = sum(1 for s in stations if s.kind == "dock")
    return GeneratedHall(drawing, orders, seed, units, convention, docks)


def write_hall(hall: GeneratedHall, directory: Path) -> tuple[Path, list[Path]]:
    """Write the hall's MIF/MID and one XML order file per truck into `directory`."""
    directory.mkdir(parents=True, exist_ok=True)
    mif = write_mif(hall.drawing, directory / hall.drawing.name, hall.units, hall.convention)
    paths = []
    for order in hall.orders:
        path = directory / f"{order.id}.xml"
        path.write_bytes(order_to_xml(order))
        paths.append(path)
    return mif, paths


class _Layout:
    """The bands and rack rows of one hall; methods draw one kind of object each."""

    def __init__(self, rng: random.Random, options: HallOptions) -> None:
        self.rng, self.options = rng, options
        self.length = round(rng.uniform(*options.length_m), 1)
        self.width = round(rng.uniform(*options.width_m), 1)
        self.staging = round(rng.uniform(4.4, 6.0), 2)
        self.left = round(rng.uniform(4.2, 6.0), 2)
        self.right = round(rng.uniform(4.2, 6.0), 2)
        self.top = round(rng.uniform(2.4, 4.0), 2)
        self.rows: list[tuple[float, float]] = []  # (y0, y1) of each rack row
        self.cuts: list[tuple[float, float]] = []  # (x0, x1) of each cross aisle
        self.dead_end_walls: list[Shape] = []
        self.dead_end_stations: list[tuple[float, float]] = []

    @property
    def rack_x(self) -> tuple[float, float]:
        return (self.left, self.length - self.right)

    def racks(self) -> list[Shape]:
        rng = self.rng
        x0, x1 = self.rack_x
        y, ceiling = self.staging, self.width - self.top
        while True:
            depth = rng.choice((1.1, 1.2, 2.2, 2.4))
            if y + depth > ceiling:
                break
            self.rows.append((y, y + depth))
            y += depth + round(rng.uniform(*self.options.aisle_m), 2)
        x = x0 + rng.uniform(10.0, 25.0)
        while x < x1 - 8.0:
            width = round(rng.uniform(*self.options.cross_aisle_m), 2)
            self.cuts.append((x, x + width))
            x += width + rng.uniform(10.0, 25.0)
        shapes = []
        spans = self._spans(x0, x1)
        for number, (y0, y1) in enumerate(self.rows, start=1):
            for part, (a, b) in enumerate(spans, start=1):
                shapes.append(Shape("obstacle", f"rack-{number}-{part}", rect(a, y0, b, y1)))
        self._close_an_aisle(spans)
        return shapes

    def _spans(self, x0: float, x1: float) -> list[tuple[float, float]]:
        edges = [x0, *(c for cut in self.cuts for c in cut), x1]
        return [(edges[i], edges[i + 1]) for i in range(0, len(edges), 2)]

    def _close_an_aisle(self, spans: list[tuple[float, float]]) -> None:
        """Sometimes wall off the right end of one aisle: a dead end with a loading station."""
        aisles = [(a[1], b[0]) for a, b in zip(self.rows, self.rows[1:], strict=False)]
        if not aisles or self.rng.random() < 0.5 or spans[-1][1] - spans[-1][0] < 6.0:
            return
        y0, y1 = self.rng.choice(aisles)
        x = self.rack_x[1]
        self.dead_end_walls.append(Shape("wall", "aisle-end", rect(x, y0, x + 0.2, y1)))
        self.dead_end_stations.append((x - 0.9, (y0 + y1) / 2))

    def docks(self) -> list[Shape]:
        rng = self.rng
        spacing = round(rng.uniform(*self.options.dock_spacing_m), 2)
        start, end = self.left + 1.0, self.length - self.right - 1.0
        fit = int((end - start) // spacing) + 1
        count = rng.randint(2, max(2, min(self.options.max_docks, fit)))
        first = start + rng.uniform(0.0, max(0.0, end - start - spacing * (count - 1)))
        y = round(rng.uniform(STATION_WALL_M, 0.9), 2)
        return [
            Shape("dock", f"Dock-{i + 1}", ((round(first + i * spacing, 3), y),))
            for i in range(count)
        ]

    def loading(self) -> list[Shape]:
        count = self.rng.randint(1, self.options.max_loading)
        places = [(STATION_WALL_M, y) for y in self._along_wall(count)]
        places = self.dead_end_stations + places
        letters = string.ascii_uppercase
        return [
            Shape("loading", f"Loading-{letters[i]}", ((round(x, 3), round(y, 3)),), letters[i])
            for i, (x, y) in enumerate(places[: max(count, len(self.dead_end_stations))])
        ]

    def trucks(self) -> list[Shape]:
        count = self.rng.randint(1, self.options.max_trucks)
        x = self.length - STATION_WALL_M
        return [
            Shape("unloading", f"Truck-{i + 1}", ((x, round(y, 3)),))
            for i, y in enumerate(self._along_wall(count))
        ]

    def _along_wall(self, count: int) -> list[float]:
        """Heights for up to `count` stations on a side wall, at least 2.8 m apart, above the
        dock row (the staging band's corner belongs to the docks)."""
        low, high = self.staging + 1.5, self.width - 1.5
        count = max(1, min(count, int((high - low) // 3.5)))
        step = (high - low) / count
        return [low + step * (i + 0.5) + self.rng.uniform(-0.1, 0.1) * step for i in range(count)]

    def pillars(self, stations: list[Shape]) -> list[Shape]:
        """Columns on a grid (never in a cross aisle): inside rack rows, and in the perimeter
        aisle when it is wide enough to drive round them, away from stations."""
        rng = self.rng
        spacing = rng.uniform(10.0, 16.0)
        x0, x1 = self.rack_x
        shapes: list[Shape] = []
        x = x0 + spacing / 2
        while x < x1:
            if not any(a - 0.5 <= x <= b + 0.5 for a, b in self.cuts):
                for y0, y1 in self.rows:
                    shapes.append(self._pillar(x, (y0 + y1) / 2, len(shapes)))
                near = any(abs(s.coords[0][0] - x) < 3.0 for s in stations)
                if self.top >= 3.2 and not near and rng.random() < 0.5:
                    shapes.append(self._pillar(x, self.width - self.top / 2, len(shapes)))
            x += spacing
        return shapes

    def _pillar(self, x: float, y: float, number: int) -> Shape:
        h = PILLAR_M / 2
        return Shape("obstacle", f"pillar-{number + 1}", rect(x - h, y - h, x + h, y + h))


def _orders(
    rng: random.Random, trucks: list[str], pallets: list[str], limit: int
) -> tuple[TruckOrder, ...]:
    """One order per truck while pallets last: 1-3 stops of 1-3 types, 1-2 pallets each, at
    most `limit` pallets in all."""
    orders = []
    budget = limit
    for number, truck in enumerate(trucks, start=1):
        stops = []
        for _ in range(rng.randint(1, 3)):
            kinds = rng.sample(pallets, rng.randint(1, min(3, len(pallets))))
            counts: dict[str, int] = {}
            for kind in kinds:
                count = min(rng.randint(1, 2), budget)
                if count:
                    counts[kind] = count
                    budget -= count
            if counts:
                stops.append(Stop(pallets=counts))
        if stops:
            orders.append(TruckOrder(id=f"order-{number}", truck=truck, stops=stops))
    return tuple(orders)
