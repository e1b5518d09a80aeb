"""The shortest route of every mission leg, kept up to date as lanes become one-way.

`warehouse.oneway` counts the legs driving each lane each way, makes one lane one-way, and
counts again, once per lane it changes. Searching every leg again each time was most of a
hall's build. Making a lane one-way removes one drive edge (and may reweigh the other by a
rounding error, its geometry reversed); a search that never looked at the lanes of either end
runs exactly as before, so only the legs whose search reached an end are searched again.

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

from warehouse.model import Warehouse

Leg = tuple[str, str]
Adjacency = dict[str, list[tuple[str, float]]]
"""Node -> (neighbour, lane length) in the drive graph's own order (the search's tie order)."""


@dataclass(frozen=True)
class Route:
    """A leg's shortest route, the (lane id, from node) pairs it drives, and the nodes whose
    lanes its search looked at (a change of their lanes may change the route)."""

    nodes: tuple[str, ...]
    drives: tuple[tuple[str, str], ...]
    searched: frozenset[str]


class LegRoutes:
    """Every leg's route on one warehouse and the traffic they make; `after` gives them on
    the warehouse with one lane changed after `update`."""

    def __init__(self, warehouse: Warehouse, legs: list[Leg]) -> None:
        self._legs = legs
        self._routes = _search_all(warehouse, legs, {})
        self._traffic = _traffic(self._routes.values())

    @property
    def traffic(self) -> Counter[tuple[str, str]]:
        """How many legs drive each lane from each end: (lane id, from node) -> count."""
        return self._traffic

    def update(self, warehouse: Warehouse, changed: frozenset[str]) -> None:
        """Move to `warehouse`, which differs only in lanes between the nodes `changed`."""
        kept = {leg: route for leg, route in self._routes.items() if not route.searched & changed}
        self._routes = _search_all(warehouse, self._legs, kept)
        self._traffic = _traffic(self._routes.values())


def _search_all(warehouse: Warehouse, legs: list[Leg], kept: dict[Leg, Route]) -> dict[Leg, Route]:
    """The routes of `legs`, those in `kept` as they are, the others searched afresh."""
    graph = warehouse.drive_graph
    succ, pred = _adjacency(graph.succ), _adjacency(graph.pred)
    routes = {}
    for leg in legs:
        route = kept.get(leg)
        if route is None:
            nodes, searched = shortest_route(succ, pred, *leg)
            steps = zip(nodes, nodes[1:], strict=False)
            drives = tuple((graph.edges[u, v]["lane"], u) for u, v in steps)
            route = Route(nodes, drives, searched)
        routes[leg] = route
    return routes


def _adjacency(view: nx.classes.coreviews.AdjacencyView) -> Adjacency:
    return {v: [(w, data["weight"]) for w, data in near.items()] for v, near in view.items()}


def _traffic(routes: Iterable[Route]) -> Counter[tuple[str, str]]:
    counts: Counter[tuple[str, str]] = Counter()
    for route in routes:
        counts.update(route.drives)
    return counts


def shortest_route(
    succ: Adjacency, pred: Adjacency, source: str, target: str
) -> tuple[tuple[str, ...], frozenset[str]]:
    """The route `nx.bidirectional_dijkstra` finds from `source` to `target`, and the nodes
    whose neighbours it looked at; raises `nx.NetworkXNoPath` as it does."""
    if source == target:
        return (source,), frozenset()
    neighbours = (succ, pred)
    settled: tuple[dict[str, float], dict[str, float]] = ({}, {})
    seen: tuple[dict[str, float], dict[str, float]] = ({source: 0.0}, {target: 0.0})
    preds: tuple[dict[str, str | None], dict[str, str | None]] = ({source: None}, {target: None})
    ties = count()
    fringe: tuple[list[tuple[float, int, str]], ...] = ([(0, next(ties), source)], [])
    heappush(fringe[1], (0, next(ties), target))
    best: float | None = None
    meet = ""
    direction = 1
    while fringe[0] and fringe[1]:
        direction = 1 - direction
        dist, _, v = heappop(fringe[direction])
        if v in settled[direction]:
            continue
        settled[direction][v] = dist
        if v in settled[1 - direction]:
            searched = frozenset(settled[0]) | frozenset(settled[1])
            return _path(preds, meet), searched
        for w, cost in neighbours[direction][v]:
            length = dist + cost
            if w in settled[direction]:
                continue
            if w not in seen[direction] or length < seen[direction][w]:
                seen[direction][w] = length
                heappush(fringe[direction], (length, next(ties), w))
                preds[direction][w] = v
                if w in seen[1 - direction]:
                    through = length + seen[1 - direction][w]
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
