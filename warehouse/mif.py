"""Read a MapInfo MIF/MID floorplan into a `Floorplan` in metres.

GDAL's "MapInfo File" driver (through pyogrio) parses the files; this module only interprets
the objects. Two conventions are recognised by their columns (see maps/README.md):

- NIST USARSim World Generator: columns `Description` and `Name`. Regions described `Room` are
  the floor, every other Region/Line is an obstacle (`Wall`, shelves, ...). Points named
  `Loading-<pallet>`, `Truck-<n>` or `Dock-<n>` (any case) are stations.
- Ours: a column `kind` (`floor`, `wall`, `obstacle`, `loading`, `unloading`, `dock`, `lane`),
  a column `name` and an optional column `pallet`.

In both, explicit lanes (kind `lane`, or a Line/Pline described `Lane`) may carry the columns
`oneway` (yes: one way in vertex order, -1: against it, no: two-way) and `capacity`.

Every problem becomes a `MapError` naming the file and, where known, the object number
(1-based, equal to the MID row). GDAL messages and warnings never reach stderr. Coordinates
must be finite and within MAX_COORDINATE_M of the origin, and the drawing may span at most
MAX_EXTENT_M, before any geometry operation runs (GEOS fails on infinities, and a huge plan
would make the lane-graph builder run out of memory).
"""

from __future__ import annotations

import csv
import io
import logging
import re
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pyogrio.raw
import shapely
from shapely.geometry.base import BaseGeometry

from warehouse.errors import MapError
from warehouse.floorplan import Floorplan, LaneRule, StationMark
from warehouse.geometry_errors import geometry_errors
from warehouse.model import NodeKind

WALL_LINE_HALF_THICKNESS_M = 0.05
"""A wall drawn as a Line/Pline has no thickness; we give it 10 cm."""

MAX_COORDINATE_M = 1e6
"""Largest |x| or |y| in metres. Doubles at 1e6 resolve 1.2e-10 m, finer than the 1e-9 m
tolerances of the lane-graph builder; at 1e7 (a UTM northing) they resolve only 1.9e-9 m."""

GRID_PER_M = 1_000_000
"""Coordinates are rounded to 1/GRID_PER_M m (a micrometre), far finer than any drawing:
vertices closer than that coincide exactly, so no distance between two of them is a denormal
such as 4.9e-324 (which made GEOS divide by zero). Decimals of up to 6 places stay as read."""

MAX_EXTENT_M = 2000.0
"""Largest width or height of the drawing in metres. The biggest warehouse buildings are about
1 km long; building the lane graph of an empty 1 km hall takes about 8 s, of a 3 km one 32 s."""

_NIST_STATION = re.compile(r"^(loading|truck|dock)-(.+)$", re.IGNORECASE)
_NIST_KIND = {"loading": NodeKind.LOADING, "truck": NodeKind.UNLOADING, "dock": NodeKind.DOCK}
_PREFIX = {NodeKind.LOADING: "Loading", NodeKind.UNLOADING: "Truck", NodeKind.DOCK: "Dock"}
_OUR_KINDS = {"floor", "wall", "obstacle", "loading", "unloading", "dock", "lane"}
_OUR_STATION = {"loading": NodeKind.LOADING, "unloading": NodeKind.UNLOADING, "dock": NodeKind.DOCK}
_ONEWAY = {"yes": True, "true": True, "1": True, "no": False, "false": False, "0": False}
"""`oneway` values (any case); `-1` is one-way against the vertex order (as in OpenStreetMap)."""
_NIST_LANE = "lane"


def normalise(value: object) -> str:
    """A MID value without the stray spaces and quotes GDAL keeps (` "CSG"` -> `CSG`)."""
    if value is None:
        return ""
    return str(value).strip().strip('"').strip()


def read_floorplan(path: Path) -> Floorplan:
    """Read `path` (.mif, or its .mid) into metres; raise `MapError` for anything unusable."""
    where = str(path)
    meta, geometries, rows = _read_raw(path)
    scale = _unit_scale(meta.get("crs"), where)
    columns = [normalise(c).casefold() for c in meta["fields"]]
    ours = "kind" in columns
    if not ours and not ("description" in columns and "name" in columns):
        raise MapError(
            where,
            "not a floorplan: needs a column 'kind' (our convention) or columns "
            "'Description' and 'Name' (NIST World Generator), see maps/README.md",
        )
    geoms = _geometries(geometries, scale, where)
    with geometry_errors(where):
        if ours:
            objects = _our_objects(columns, rows, geoms, where)
        else:
            objects = _nist_objects(columns, rows, geoms, where)
        return _assemble(where, *objects)


# --- GDAL --------------------------------------------------------------------------------
@contextmanager
def _gdal_quiet() -> Iterator[list[str]]:
    """Collect pyogrio's log records and Python warnings instead of letting them print."""
    messages: list[str] = []

    class _Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            if record.levelno >= logging.WARNING:
                messages.append(record.getMessage())

    logger = logging.getLogger("pyogrio")
    handler = _Collect()
    old_propagate = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            yield messages
        messages.extend(str(w.message) for w in caught)
    finally:
        logger.removeHandler(handler)
        logger.propagate = old_propagate


def _read_raw(path: Path) -> tuple[dict, Sequence[bytes | None], list[list[object]]]:
    where = str(path)
    if not path.is_file():
        raise MapError(where, "no such file")
    with _gdal_quiet() as messages:
        try:
            meta, _fids, geometries, fields = pyogrio.raw.read(str(path))
        except Exception as error:  # GDAL reports through many exception types
            raise MapError(where, _gdal_reason(error, path)) from None
    if messages:
        raise MapError(where, f"GDAL: {messages[0].strip()}")
    if geometries is None:
        raise MapError(where, "has no geometry")
    count = len(geometries)
    rows = [[col[i] for col in fields] for i in range(count)]
    _check_mid_rows(path, count)
    return meta, geometries, rows


def _gdal_reason(error: Exception, path: Path) -> str:
    text = " ".join(str(error).replace(str(path), "").split()).strip(" :;'")
    if "reading Record" in text:
        mid = _mid_path(path)
        rows = _count_mid_rows(mid) if mid else None
        if rows is not None:
            return f"unreadable: the MID has {rows} rows, so object {rows + 1} has no row ({text})"
    return f"unreadable MIF/MID: {text}"


def _mid_path(path: Path) -> Path | None:
    for suffix in (".mid", ".MID", ".Mid"):
        candidate = path.with_suffix(suffix)
        if candidate.is_file():
            return candidate
    return None


def _delimiter(path: Path) -> str:
    mif = path.with_suffix(".mif") if path.suffix.lower() == ".mid" else path
    try:
        with mif.open("rb") as stream:
            header = stream.read(4096).decode("latin-1")
    except OSError:
        return "\t"
    found = re.search(r'^\s*delimiter\s+"(.)"', header, re.IGNORECASE | re.MULTILINE)
    return found.group(1) if found else "\t"


def _count_mid_rows(mid: Path) -> int:
    """Rows of a MID file; a quoted value may span lines. Trailing blank lines are padding."""
    text = mid.read_bytes().decode("latin-1")
    records = list(csv.reader(io.StringIO(text, newline=""), delimiter=_delimiter(mid)))
    while records and not records[-1]:
        records.pop()
    return len(records)


def _check_mid_rows(path: Path, objects: int) -> None:
    """GDAL silently ignores surplus MID rows; a surplus row means the files do not match."""
    mid = _mid_path(path)
    if mid is None:
        return
    rows = _count_mid_rows(mid)
    if rows > objects:
        raise MapError(str(path), f"the MID has {rows} rows but the MIF has {objects} objects")


_TOP_UNIT = re.compile(r'UNIT\["([^"]*)",\s*([0-9.eE+-]+)')


def _unit_scale(crs: str | None, where: str) -> float:
    """Metres per file unit, from the CRS GDAL derived from `CoordSys` (none: metres)."""
    if not crs:
        return 1.0
    if crs.startswith("EPSG:") or crs.startswith("GEOGCS") or crs.startswith("GEOGCRS"):
        if crs.startswith("EPSG:"):
            return 1.0
        raise MapError(where, 'coordinates are in degrees; use CoordSys NonEarth Units "m"')
    depth = 0
    for i, char in enumerate(crs):
        if char == "[":
            depth += 1
        elif char == "]":
            depth -= 1
        elif depth == 1 and crs.startswith("UNIT[", i):
            found = _TOP_UNIT.match(crs, i)
            if found:
                return _positive_scale(found.group(1), found.group(2), where)
    return 1.0


def _positive_scale(unit: str, text: str, where: str) -> float:
    try:
        scale = float(text)
    except ValueError:
        scale = float("nan")
    if not (np.isfinite(scale) and scale > 0):
        raise MapError(where, f"unit {unit!r} has no usable size in metres ({text})")
    return scale


# --- coordinates -------------------------------------------------------------------------
def _geometries(
    wkbs: Sequence[bytes | None], scale: float, where: str
) -> list[BaseGeometry | None]:
    """Each object's geometry in metres, its coordinates checked before any GEOS operation."""
    geoms: list[BaseGeometry | None] = []
    for number, wkb in enumerate(wkbs, start=1):
        if wkb is None:
            geoms.append(None)
            continue
        # NaN coordinates make GEOS's decoder warn; they are refused just below.
        with geometry_errors(f"{where}, object {number}"), np.errstate(invalid="ignore"):
            geom = shapely.from_wkb(wkb)
        _check_coordinates(shapely.get_coordinates(geom), scale, f"{where}, object {number}")
        geoms.append(
            shapely.transform(geom, lambda xy: np.round(xy * scale * GRID_PER_M) / GRID_PER_M)
        )
    _check_extent(geoms, where)
    return geoms


def _check_coordinates(coords: np.ndarray, scale: float, where: str) -> None:
    """Refuse infinities, NaN (GDAL reads `inf`, `nan` and 400-digit numbers as such) and
    coordinates beyond MAX_COORDINATE_M, in file units before scaling so nothing overflows."""
    finite = np.isfinite(coords).all(axis=1)
    if not finite.all():
        x, y = coords[int(np.argmin(finite))]
        raise MapError(where, f"vertex ({x:g}, {y:g}) is not a finite number")
    largest = np.abs(coords).max(axis=1, initial=0.0)
    beyond = largest > MAX_COORDINATE_M / scale
    if beyond.any():
        index = int(np.argmax(beyond))
        x, y = coords[index]
        reach = float(largest[index]) * scale  # a Python float: inf, not a numpy overflow
        raise MapError(
            where,
            f"vertex ({x:g}, {y:g}) reaches {reach:.3g} m, beyond the "
            f"{MAX_COORDINATE_M:g} m allowed from the origin (see maps/README.md)",
        )


def _check_extent(geoms: list[BaseGeometry | None], where: str) -> None:
    """The whole drawing fits MAX_EXTENT_M in x and in y; the error names the two objects
    farthest apart."""
    drawn = [(n, g) for n, g in enumerate(geoms, start=1) if g is not None and not g.is_empty]
    if not drawn:
        return
    bounds = np.array([g.bounds for _, g in drawn])
    for axis in (0, 1):
        low, high = int(np.argmin(bounds[:, axis])), int(np.argmax(bounds[:, axis + 2]))
        span = bounds[high, axis + 2] - bounds[low, axis]
        if span > MAX_EXTENT_M:
            first, last = sorted((drawn[low][0], drawn[high][0]))
            which = f"object {first} spans" if first == last else f"objects {first} and {last} span"
            raise MapError(
                where,
                f"{which} {span:.6g} m in {'xy'[axis]}; a floorplan may span at most "
                f"{MAX_EXTENT_M:g} m (see maps/README.md)",
            )


# --- the two conventions -----------------------------------------------------------------
Objects = tuple[list[BaseGeometry], list[BaseGeometry], list[StationMark], list[LaneRule]]


def _column(columns: list[str], rows: list[list[object]], name: str) -> list[str]:
    if name not in columns:
        return ["" for _ in rows]
    index = columns.index(name)
    return [normalise(row[index]) for row in rows]


def _nist_objects(
    columns: list[str], rows: list[list[object]], geoms: list[BaseGeometry | None], where: str
) -> Objects:
    floors: list[BaseGeometry] = []
    obstacles: list[BaseGeometry] = []
    stations: list[StationMark] = []
    lanes: list[LaneRule] = []
    names = _column(columns, rows, "name")
    descriptions = _column(columns, rows, "description")
    rules = _lane_columns(columns, rows)
    for number, (geom, name, description, rule) in enumerate(
        zip(geoms, names, descriptions, rules, strict=True), start=1
    ):
        if geom is None or geom.is_empty:
            continue
        station = _NIST_STATION.match(name)
        is_lane = description.casefold() == _NIST_LANE
        if not is_lane:
            _no_lane_values(rule, description or "an", number, where)
        if is_lane:
            lanes.extend(_lane(geom, rule, number, where))
        elif geom.geom_type in ("Point", "MultiPoint"):
            if station:
                kind = _NIST_KIND[station.group(1).casefold()]
                suffix = station.group(2).strip()
                pallet = suffix if kind == NodeKind.LOADING else None
                stations.append(
                    _mark(f"{_PREFIX[kind]}-{suffix}", kind, geom, pallet, number, where)
                )
        elif description.casefold() == "room":
            floors.append(_area(geom, number, where))
        else:
            obstacles.append(_solid(geom))
    return floors, obstacles, stations, lanes


def _our_objects(
    columns: list[str], rows: list[list[object]], geoms: list[BaseGeometry | None], where: str
) -> Objects:
    floors: list[BaseGeometry] = []
    obstacles: list[BaseGeometry] = []
    stations: list[StationMark] = []
    lanes: list[LaneRule] = []
    kinds = _column(columns, rows, "kind")
    names = _column(columns, rows, "name")
    pallets = _column(columns, rows, "pallet")
    rules = _lane_columns(columns, rows)
    for number, (geom, kind, name, pallet, rule) in enumerate(
        zip(geoms, kinds, names, pallets, rules, strict=True), start=1
    ):
        kind = kind.casefold()
        if kind not in _OUR_KINDS:
            raise MapError(f"{where}, object {number}", f"unknown kind {kind!r}")
        if geom is None or geom.is_empty:
            raise MapError(f"{where}, object {number}", f"a {kind} object without geometry")
        if kind != "lane":
            _no_lane_values(rule, f"a {kind}", number, where)
        if kind == "floor":
            floors.append(_area(geom, number, where))
        elif kind in ("wall", "obstacle"):
            obstacles.append(_solid(geom))
        elif kind == "lane":
            lanes.extend(_lane(geom, rule, number, where))
        else:
            station_kind = _OUR_STATION[kind]
            if not name:
                raise MapError(f"{where}, object {number}", f"{kind} station without a name")
            if station_kind == NodeKind.LOADING and not pallet:
                found = _NIST_STATION.match(name)
                pallet = found.group(2) if found else name
            stations.append(_mark(name, station_kind, geom, pallet or None, number, where))
    return floors, obstacles, stations, lanes


def _lane_columns(columns: list[str], rows: list[list[object]]) -> list[tuple[str, str]]:
    """Each row's (oneway, capacity) values, empty where the column is missing."""
    return list(
        zip(_column(columns, rows, "oneway"), _column(columns, rows, "capacity"), strict=True)
    )


def _no_lane_values(values: tuple[str, str], what: str, number: int, where: str) -> None:
    for column, value in zip(("oneway", "capacity"), values, strict=True):
        if value:
            raise MapError(
                f"{where}, object {number}",
                f"{what} object has {column} {value!r}; only lanes take a {column}",
            )


def _lane(geom: BaseGeometry, values: tuple[str, str], number: int, where: str) -> list[LaneRule]:
    """The lane's parts with its direction and capacity (maps/README.md, "Explicit lanes")."""
    here = f"{where}, object {number}"
    if geom.geom_type not in ("LineString", "MultiLineString"):
        raise MapError(here, "a lane must be a Line or Pline")
    oneway_text, capacity_text = values
    reverse = oneway_text == "-1"
    oneway = True if reverse else _ONEWAY.get(oneway_text.casefold())
    if oneway_text and oneway is None:
        raise MapError(
            here,
            f"lane oneway {oneway_text!r} is not yes (vertex order), -1 (against it) or no "
            "(two-way); leave it empty to let the layout choose",
        )
    capacity = _capacity(capacity_text, here) if capacity_text else None
    parts = list(shapely.get_parts(geom))
    if reverse:
        parts = [shapely.reverse(part) for part in reversed(parts)]
    return [LaneRule(part, oneway, capacity, number) for part in parts]


def _capacity(text: str, where: str) -> int:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (np.isfinite(value) and value.is_integer() and 1 <= value <= 1000):
        raise MapError(
            where, f"lane capacity {text!r} is not a whole number of AGVs from 1 to 1000"
        )
    return int(value)


def _mark(
    name: str, kind: NodeKind, geom: BaseGeometry, pallet: str | None, number: int, where: str
) -> StationMark:
    if geom.geom_type != "Point":
        raise MapError(f"{where}, object {number}", f"station {name} must be a Point")
    return StationMark(name, kind, float(geom.x), float(geom.y), pallet, number)


def _area(geom: BaseGeometry, number: int, where: str) -> BaseGeometry:
    if geom.geom_type not in ("Polygon", "MultiPolygon"):
        raise MapError(
            f"{where}, object {number}", f"the floor must be a Region, not {geom.geom_type}"
        )
    areas, _collapsed = _valid_parts(geom)
    if not areas:
        raise MapError(f"{where}, object {number}", "the floor Region has no area")
    return shapely.union_all(areas)


def _solid(geom: BaseGeometry) -> BaseGeometry:
    """Areas as they are, lines and points (also what is left of a collapsed ring) as thin
    walls, so a wall drawn as a flat Region still blocks."""
    areas, rest = _valid_parts(geom)
    walls = [
        part.buffer(WALL_LINE_HALF_THICKNESS_M, cap_style="square", join_style="mitre")
        for part in rest
    ]
    return shapely.union_all(areas + walls)


def _valid_parts(geom: BaseGeometry) -> tuple[list[BaseGeometry], list[BaseGeometry]]:
    """`make_valid` split into areas and the rest: it keeps the parts of a self-touching or
    collapsed ring as lines and points, and the builder needs a floor of polygons only."""
    parts = list(shapely.get_parts(shapely.make_valid(geom)))
    areas = [part for part in parts if part.geom_type in ("Polygon", "MultiPolygon")]
    return areas, [part for part in parts if part.geom_type not in ("Polygon", "MultiPolygon")]


def _assemble(
    where: str,
    floors: list[BaseGeometry],
    obstacles: list[BaseGeometry],
    stations: list[StationMark],
    lanes: list[LaneRule],
) -> Floorplan:
    if not floors:
        raise MapError(where, "no floor: needs a Region described 'Room' or of kind 'floor'")
    seen: dict[str, int] = {}
    for mark in stations:
        key = mark.name.casefold()
        if key in seen:
            raise MapError(
                f"{where}, object {mark.object_no}",
                f"station {mark.name} already defined by object {seen[key]}",
            )
        seen[key] = mark.object_no
    return Floorplan(
        source=where,
        floor=shapely.union_all(floors),
        obstacles=shapely.union_all(obstacles) if obstacles else shapely.Polygon(),
        stations=tuple(stations),
        lanes=tuple(rule.line for rule in lanes),
        lane_rules=tuple(lanes),
    )
