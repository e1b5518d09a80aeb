"""A mutable lane graph used only while building: nodes by key, lanes as shapely lines.

The builder splits, merges and contracts here; `warehouse.lanegraph` turns the result into
the immutable `Warehouse`. Every edge's line runs from its first node's position to its
second's.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import shapely
import shapely.ops
from shapely.geometry import LineString
from shapely.geometry.base import BaseGeometry

from warehouse.floorplan import StationMark
from warehouse.model import Point

Edge = tuple[str, str, LineString]


class Edges(dict[int, Edge]):
    """The draft's edges, indexed by node: the builder asks for a node's lanes after every
    step, and a scan of every edge each time made building a large hall quadratic. `at`
    lists a node's edges in the dict's own order, as a scan would."""

    def __init__(self, items: Any = ()) -> None:
        super().__init__()
        self._rank: dict[int, int] = {}
        self._at: dict[str, dict[int, None]] = {}
        self._paths: dict[int, list[Point]] = {}
        self._inserted = 0
        for key, edge in dict(items).items():
            self[key] = edge

    def __setitem__(self, key: int, edge: Edge) -> None:
        if key in self:
            self._unindex(key)
        else:
            self._inserted += 1
            self._rank[key] = self._inserted
        super().__setitem__(key, edge)
        self._paths.pop(key, None)
        for node in (edge[0], edge[1]):
            self._at.setdefault(node, {})[key] = None

    def __delitem__(self, key: int) -> None:
        self._unindex(key)
        del self._rank[key]
        self._paths.pop(key, None)
        super().__delitem__(key)

    def pop(self, key: int, *default: Any) -> Any:
        if key not in self:
            return super().pop(key, *default)
        edge = self[key]
        del self[key]
        return edge

    def copy(self) -> Edges:
        """An independent copy, its index copied rather than rebuilt."""
        twin = Edges()
        dict.update(twin, self)
        twin._rank = dict(self._rank)
        twin._at = {node: dict(keys) for node, keys in self._at.items()}
        twin._paths = dict(self._paths)
        twin._inserted = self._inserted
        return twin

    def _unindex(self, key: int) -> None:
        a, b, _ = self[key]
        for node in (a, b):
            self._at[node].pop(key, None)

    def path(self, key: int) -> list[Point]:
        """The edge's coordinates a to b (kept: the same lines are read again and again)."""
        if key not in self._paths:
            self._paths[key] = [(float(x), float(y)) for x, y in self[key][2].coords]
        return self._paths[key]

    def at(self, node: str) -> list[int]:
        """The edges with `node` as an end, in insertion order."""
        return sorted(self._at.get(node, ()), key=self._rank.__getitem__)


@dataclass
class Draft:
    pos: dict[str, Point] = field(default_factory=dict)
    stations: dict[str, StationMark] = field(default_factory=dict)
    edges: Edges = field(default_factory=Edges)
    _next_node: int = 0
    _next_edge: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.edges, Edges):
            self.edges = Edges(self.edges)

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

    def copy(self) -> Draft:
        """An independent draft to try a change on (geometries are immutable, so shared)."""
        return Draft(
            dict(self.pos), dict(self.stations), self.edges.copy(), self._next_node, self._next_edge
        )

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
        return self.edges.at(node)

    def path_from(self, edge: int, node: str) -> list[Point]:
        coords = self.edges.path(edge)
        return list(coords) if node == self.edges[edge][0] else coords[::-1]

    def split(self, edge: int, distance: float) -> str:
        """Cut `edge` at `distance` along it; return the new node between the halves."""
        a, b, line = self.edges.pop(edge)
        point = line.interpolate(distance)
        node = self.new_node((point.x, point.y))
        self.add_edge(a, node, shapely.ops.substring(line, 0, distance))
        self.add_edge(node, b, shapely.ops.substring(line, distance, line.length))
        return node

    def contract(self, edge: int, keep: str, clear: BaseGeometry) -> None:
        """Remove `edge` and move its other end into `keep`. The moved lanes run straight from
        `keep` to their second point where `clear` covers that, else along the removed lane
        (two lanes sharing their first metres would need a huge clear zone)."""
        a, b, _line = self.edges[edge]
        gone = b if keep == a else a
        bridge = self.path_from(edge, keep)
        del self.edges[edge]
        moved = []
        for other in self.incident(gone):
            tail = self.path_from(other, gone)
            far = self.edges[other][1] if self.edges[other][0] == gone else self.edges[other][0]
            del self.edges[other]
            moved.append((far, tail))
        del self.pos[gone]
        new = [self.add_edge(keep, far, LineString(bridge + tail[1:])) for far, tail in moved]
        for added, (far, tail) in zip(new, moved, strict=True):
            direct = LineString([self.pos[keep], *tail[1:]])
            saved = self.edges.pop(added)
            if self._fits(direct, clear):
                self.edges[added] = (keep, far, direct)
            else:
                self.edges[added] = saved

    def _fits(self, line: LineString, clear: BaseGeometry) -> bool:
        """Inside `clear` and touching no other lane except at its ends."""
        if line.length < 0.05 or not clear.covers(line):
            return False
        inner = shapely.ops.substring(line, 0.02, line.length - 0.02)
        others = multi_lines([edge[2] for edge in self.edges.values()])
        return not shapely.intersects(others, inner)

    def detour(self, edge: int, start: float, end: float, via: Point) -> str:
        """Replace the part of `edge` between `start` and `end` (distances along it) by two
        straight legs through a new node at `via`; return that node."""
        a, b, line = self.edges.pop(edge)
        node = self.new_node(via)
        head = list(shapely.ops.substring(line, 0, start).coords)
        tail = list(shapely.ops.substring(line, end, line.length).coords)
        self.add_edge(a, node, LineString([*head, via]))
        self.add_edge(node, b, LineString([via, *tail]))
        return node


def multi_lines(lines: list[LineString]) -> BaseGeometry:
    """The lines as one geometry (empty for none), for one vectorised intersects test."""
    return shapely.multilinestrings(lines) if lines else shapely.MultiLineString()
