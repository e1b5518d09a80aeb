"""Claims that end at the errand: each agent's route ends where its task ends, and it parks there.

The Banker's test needs every claimed route to end in a cell nobody else's route enters (its
"dock"), and an agent parked out of the fleet state to stand where nobody's route passes. With
fixed home docks that costs every agent a trip home through the traffic. Here the dock moves:
a claim ends at the task's last errand, or, if another route passes that cell, at the nearest
cell no route passes (a parking spot); the agent then parks there until its next task. Both
rules hold as long as every new claim (a) passes no cell where another agent is parked or
another route ends and (b) ends in a cell no other route passes. `ClaimBook` keeps the cells
that (a) and (b) are checked against.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping

__all__ = ["ClaimBook"]


class ClaimBook:
    """Who claims which cells: the routes of the agents in the fleet state, where they end, and
    where the parked agents stand."""

    def __init__(self, routes: Mapping[str, tuple[int, ...]], parked: Mapping[str, int]) -> None:
        self._routes = dict(routes)
        self._parked = dict(parked)
        self._passed: Counter[int] = Counter()
        self._reserved: Counter[int] = Counter()  # route ends and parked agents' cells
        for route in self._routes.values():
            self._add(route)
        self._reserved.update(self._parked.values())

    def _add(self, route: tuple[int, ...]) -> None:
        self._passed.update(set(route))
        self._reserved[route[-1]] += 1

    def _remove(self, route: tuple[int, ...]) -> None:
        self._passed.subtract(set(route))
        self._reserved[route[-1]] -= 1

    def _own(self, agent: str) -> tuple[tuple[int, ...], int | None]:
        return self._routes.get(agent, ()), self._parked.get(agent)

    def reserved(self, agent: str) -> frozenset[int]:
        """Cells `agent`'s new route may not pass: the others' route ends and parked cells."""
        route, parked = self._own(agent)
        own = Counter([*route[-1:], *([parked] if parked is not None else [])])
        return frozenset(c for c, n in self._reserved.items() if n - own[c] > 0)

    def may_end_at(self, agent: str, cell: int) -> bool:
        """Nobody else's route passes `cell`, nobody else ends or parks there."""
        route, parked = self._own(agent)
        passed = self._passed[cell] - (cell in route)
        reserved = self._reserved[cell] - (route[-1:] == (cell,)) - (parked == cell)
        return passed <= 0 and reserved <= 0

    def claim(self, agent: str, route: tuple[int, ...]) -> None:
        """`agent` now claims `route` (it leaves its parking spot if it had one)."""
        old = self._routes.pop(agent, None)
        if old is not None:
            self._remove(old)
        parked = self._parked.pop(agent, None)
        if parked is not None:
            self._reserved[parked] -= 1
        self._routes[agent] = route
        self._add(route)
