"""Routes over the lane graph (paper section VI): current position -> next station -> own dock.

Routes follow the directions lanes may be driven (`Warehouse.drive_graph`): a one-way lane is
only ever driven from its first end.

The scheduler decides which candidate is safe; this module only proposes them, shortest first
(Yen's k shortest simple paths via networkx). Results are cached: the graph never changes.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import lru_cache
from itertools import islice

import networkx as nx

from warehouse.model import Warehouse

Route = tuple[str, ...]


class Router:
    def __init__(self, warehouse: Warehouse, k: int = 3) -> None:
        self.warehouse = warehouse
        self.k = k
        self._lengths: dict[str, dict[str, float]] = {}  # source -> its whole search
        self._to_neighbour = lru_cache(maxsize=None)(self._to_neighbour_uncached)
        self._shortest = lru_cache(maxsize=4096)(self._shortest_uncached)
        self._k_shortest = lru_cache(maxsize=4096)(self._k_shortest_uncached)

    def _lengths_from(self, source: str) -> dict[str, float]:
        return dict(nx.single_source_dijkstra_path_length(self.warehouse.drive_graph, source))

    def distance(self, source: str, target: str) -> float:
        """Shortest lane-graph distance in metres (inf if unreachable)."""
        lengths = self._lengths.get(source)
        if lengths is None:
            edge = self.warehouse.drive_graph.get_edge_data(source, target)
            if edge is not None:
                return self._to_neighbour(source, target, edge["weight"])
            lengths = self._lengths[source] = self._lengths_from(source)
        return lengths.get(target, float("inf"))

    def _to_neighbour_uncached(self, source: str, target: str, lane_m: float) -> float:
        """The distance to the end of a lane from its start, without searching the whole
        graph: nothing farther than the lane itself can be on the way. The route planner asks
        this of every lane of every route it weighs (`planning.overlap`), from nodes it
        otherwise never measures from. Dijkstra cut off there pops the same nodes in the same
        order up to the target as the whole search, so the answer is the same number."""
        near = nx.single_source_dijkstra_path_length(
            self.warehouse.drive_graph, source, cutoff=lane_m
        )
        return near[target]

    def shortest_path(self, source: str, target: str) -> Route:
        return self._shortest(source, target)

    def _shortest_uncached(self, source: str, target: str) -> Route:
        """The first of Yen's paths, without the spur searches for the others: the same route
        `candidates` tries first, at the cost of one search (on a large grid the others cost
        a hundred)."""
        return next(self._simple_paths(source, target))

    def _k_shortest_uncached(self, source: str, target: str) -> tuple[Route, ...]:
        return tuple(islice(self._simple_paths(source, target), self.k))

    def _simple_paths(self, source: str, target: str) -> Iterator[Route]:
        if source == target:
            return iter(((source,),))
        paths = nx.shortest_simple_paths(
            self.warehouse.drive_graph, source, target, weight="weight"
        )
        return (tuple(p) for p in paths)

    def candidates(self, head: str, goal: str, dock: str) -> list[Route]:
        """Routes head -> goal -> dock, the k shortest ways to the goal first."""
        return list(self.each_candidate(head, goal, dock))

    def each_candidate(self, head: str, goal: str, dock: str) -> Iterator[Route]:
        """`candidates` one at a time: a caller content with the first route (the usual case)
        pays one search, not Yen's spur searches for the others."""
        home = self.shortest_path(goal, dock)
        yield self.shortest_path(head, goal) + home[1:]
        for first in self._k_shortest(head, goal)[1:]:
            yield first + home[1:]
