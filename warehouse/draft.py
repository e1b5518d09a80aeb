"""A mutable lane graph used only while building: nodes by key, lanes as shapely lines.

The builder splits, merges and contracts here; `warehouse.lanegraph` turns the result into
the immutable `Warehouse`. Every edge's line runs from its first node's position to its
second's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import shapely.ops
from shapely.geometry import LineString

from warehouse.floorplan import StationMark
from warehouse.model import Point


@dataclass
class Draft:
    pos: dict[str, Point] = field(default_factory=dict)
    stations: dict[str, StationMark] = field(default_factory=dict)
    edges: dict[int, tuple[str, str, LineString]] = field(default_factory=dict)
    _next_node: int = 0
    _next_edge: int = 0

    @classmethod
    def from_chains(cls, chains: list[LineString]) -> Draft:
        draft = cls()
        keys: dict[tuple[float, float], str] = {}
        for chain in chains:
            ends = []
            for coord in (chain.coords[0], chain.coords[-1]):
                rounded = (round(coord[0], 6), round(coord[1], 6))
                if rounded not in keys:
                    keys[rounded] = draft.new_node((coord[0], coord[1]))
                ends.append(keys[rounded])
            draft.add_edge(ends[0], ends[1], chain)
        return draft

    def new_node(self, position: Point) -> str:
        self._next_node += 1
        key = f"j{self._next_node}"
        self.pos[key] = position
        return key

    def add_station(self, mark: StationMark) -> str:
        self.pos[mark.name] = (mark.x, mark.y)
        self.stations[mark.name] = mark
        return mark.name

    def add_edge(self, a: str, b: str, line: LineString) -> int:
        self._next_edge += 1
        coords = list(line.coords)
        coords[0], coords[-1] = self.pos[a], self.pos[b]
        self.edges[self._next_edge] = (a, b, LineString(coords))
        return self._next_edge

    def incident(self, node: str) -> list[int]:
        return [e for e, (a, b, _) in self.edges.items() if node in (a, b)]

    def path_from(self, edge: int, node: str) -> list[Point]:
        a, _b, line = self.edges[edge]
        coords = [(float(x), float(y)) for x, y in line.coords]
        return coords if node == a else coords[::-1]

    def split(self, edge: int, distance: float) -> str:
        """Cut `edge` at `distance` along it; return the new node between the halves."""
        a, b, line = self.edges.pop(edge)
        point = line.interpolate(distance)
        node = self.new_node((point.x, point.y))
        self.add_edge(a, node, shapely.ops.substring(line, 0, distance))
        self.add_edge(node, b, shapely.ops.substring(line, distance, line.length))
        return node

    def contract(self, edge: int, keep: str) -> None:
        """Remove `edge` and move its other end into `keep`, lengthening that end's lanes."""
        a, b, _line = self.edges[edge]
        gone = b if keep == a else a
        bridge = self.path_from(edge, keep)
        del self.edges[edge]
        for other in self.incident(gone):
            tail = self.path_from(other, gone)
            far = self.edges[other][1] if self.edges[other][0] == gone else self.edges[other][0]
            del self.edges[other]
            self.add_edge(keep, far, LineString(bridge + tail[1:]))
        del self.pos[gone]
