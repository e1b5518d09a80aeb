"""The shortest route of every mission leg, kept up to date as lanes become one-way.

`warehouse.oneway` counts the legs driving each lane each way, makes one lane one-way, and
counts again, once per lane it changes. Searching every leg again each time was most of a
hall's build. Making a lane one-way removes one drive edge, and may reweigh the other by a
rounding error (its geometry reversed). A search that never relaxed the removed edge (found a
shorter way along it) runs exactly as before without it, and one that never looked at a
reweighed edge runs exactly as before with it; only the other legs are searched again.

The search is networkx's bidirectional Dijkstra step for step (same expansion order, same
heap ties, same meeting node), so the routes, and the layouts chosen from them, are the ones
`nx.shortest_path` gives: among equal-length routes it picks one by exploration order, and any
other method would pick others.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass
from heapq import heappop, heappush
from itertools import count

import networkx as nx

from warehouse.model import Lane, Warehouse

Leg = tuple[str, str]
Edge = tuple[str, str]
Adjacency = dict[str, list[tuple[str, float]]]
"""Node -> (neighbour, lane length) in the drive graph's own order (the search's tie order)."""


@dataclass(frozen=True)
class Search:
    """What one leg's search found and what it depended on: the drive edges it relaxed and
    the nodes whose edges it looked at."""

    nodes: tuple[str, ...]
    relaxed: frozenset[Edge]
    looked_at: frozenset[str]


@dataclass(frozen=True)
class Route:
    """A leg's search and the (lane id, from node) pairs its route drives."""

    search: Search
    drives: tuple[tuple[str, str], ...]

    def holds_after(self, removed: Edge, reweighed: Lane | None) -> bool:
        """Whether the search runs as before once `removed` is gone and `reweighed` (if not
        None) has a new length."""
        if removed in self.search.relaxed:
            return False
        return reweighed is None or not {reweighed.a, reweighed.b} & self.search.looked_at


class LegRoutes:
    """Every leg's route on one warehouse and the traffic they make, updated as lanes of it
    are made one-way."""

    def __init__(self, warehouse: Warehouse, legs: list[Leg]) -> None:
        self._legs = legs
        self._routes = _search_all(warehouse, legs, {})
        self._traffic = _traffic(self._routes.values())

    @property
    def traffic(self) -> Counter[tuple[str, str]]:
        """How many legs drive each lane from each end: (lane id, from node) -> count."""
        return self._traffic

    def update(self, warehouse: Warehouse, before: Lane) -> None:
        """Move to `warehouse`, the warehouse of before with lane `before` made one-way."""
        after = warehouse.lanes[before.id]
        removed = (after.b, after.a)
        reweighed = after if after.length_m != before.length_m else None
        kept = {
            leg: route
            for leg, route in self._routes.items()
            if route.holds_after(removed, reweighed)
        }
        self._routes = _search_all(warehouse, self._legs, kept)
        self._traffic = _traffic(self._routes.values())


def _search_all(warehouse: Warehouse, legs: list[Leg], kept: dict[Leg, Route]) -> dict[Leg, Route]:
    """The routes of `legs`, those in `kept` as they are, the others searched afresh."""
    graph = warehouse.drive_graph
    succ, pred = _adjacency(graph.succ), _adjacency(graph.pred)
    lane_of = {(u, v): lane for u, v, lane in graph.edges(data="lane")}
    routes = {}
    for leg in legs:
        route = kept.get(leg)
        if route is None:
            search = shortest_route(succ, pred, *leg)
            steps = zip(search.nodes, search.nodes[1:], strict=False)
            route = Route(search, tuple((lane_of[step], step[0]) for step in steps))
        routes[leg] = route
    return routes


def _adjacency(view: nx.classes.coreviews.AdjacencyView) -> Adjacency:
    return {v: [(w, data["weight"]) for w, data in near.items()] for v, near in view.items()}


def _traffic(routes: Iterable[Route]) -> Counter[tuple[str, str]]:
    counts: Counter[tuple[str, str]] = Counter()
    for route in routes:
        counts.update(route.drives)
    return counts


def shortest_route(succ: Adjacency, pred: Adjacency, source: str, target: str) -> Search:
    """The route `nx.bidirectional_dijkstra` finds from `source` to `target`, with what its
    search depended on; raises `nx.NetworkXNoPath` as it does."""
    if source == target:
        return Search((source,), frozenset(), frozenset())
    neighbours = (succ, pred)
    settled: tuple[dict[str, float], dict[str, float]] = ({}, {})
    seen: tuple[dict[str, float], dict[str, float]] = ({source: 0.0}, {target: 0.0})
    preds: tuple[dict[str, str | None], dict[str, str | None]] = ({source: None}, {target: None})
    relaxed: set[Edge] = set()
    ties = count()
    fringe: tuple[list[tuple[float, int, str]], ...] = ([(0, next(ties), source)], [])
    heappush(fringe[1], (0, next(ties), target))
    best: float | None = None
    meet = ""
    direction = 1
    while fringe[0] and fringe[1]:
        direction = 1 - direction
        dist, _, v = heappop(fringe[direction])
        done = settled[direction]
        if v in done:
            continue
        done[v] = dist
        if v in settled[1 - direction]:
            looked_at = frozenset(settled[0]) | frozenset(settled[1])
            return Search(_path(preds, meet), frozenset(relaxed), looked_at)
        tentative, across, back = seen[direction], seen[1 - direction], preds[direction]
        for w, cost in neighbours[direction][v]:
            if w in done:
                continue
            length = dist + cost
            if w not in tentative or length < tentative[w]:
                tentative[w] = length
                heappush(fringe[direction], (length, next(ties), w))
                back[w] = v
                relaxed.add((v, w) if direction == 0 else (w, v))
                if w in across:
                    through = length + across[w]
                    if best is None or best > through:
                        best, meet = through, w
    raise nx.NetworkXNoPath(f"No path between {source} and {target}.")


def _path(preds: tuple[dict[str, str | None], dict[str, str | None]], meet: str) -> tuple[str, ...]:
    """The route through `meet`: back to the source, then on to the target."""
    nodes: list[str] = []
    node: str | None = meet
    while node is not None:
        nodes.append(node)
        node = preds[0][node]
    nodes.reverse()
    node = preds[1][meet]
    while node is not None:
        nodes.append(node)
        node = preds[1][node]
    return tuple(nodes)
