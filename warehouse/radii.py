"""Clear-zone radii of a draft's nodes, cached: the builder asks for them after every step."""

from __future__ import annotations

from collections.abc import Sequence

from warehouse.agv import AgvSpec
from warehouse.clearance import zone_radius
from warehouse.draft import Draft
from warehouse.model import Point


class Radii:
    """Cached by the node's position and lane heads (most nodes do not change between two
    repair steps, and a bay being tried changes only its own junction)."""

    def __init__(self, agv: AgvSpec) -> None:
        self.agv = agv
        self.cache: dict[tuple[object, ...], float] = {}

    def of(self, draft: Draft) -> dict[str, float]:
        return {key: self.at(draft, key) for key in draft.pos}

    def at(self, draft: Draft, key: str) -> float:
        return self.of_paths(draft.pos[key], [draft.path_from(e, key) for e in draft.incident(key)])

    def of_paths(self, position: Point, paths: Sequence[Sequence[Point]]) -> float:
        """The radius of a node at `position` whose lanes leave it along `paths`."""
        ordered = sorted(tuple(path) for path in paths)
        cache_key = (position, *ordered)
        if cache_key not in self.cache:
            self.cache[cache_key] = zone_radius(position, ordered, self.agv)
        return self.cache[cache_key]
