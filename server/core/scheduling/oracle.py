"""Exhaustive safety oracle for small instances: is there ANY schedule that finishes every route?

Searches the discrete state space (any vehicle may make its next physically possible move) with
memoisation. Exponential, so only for a few vehicles on a small graph; it is the ground truth
the polynomial policies are measured against (soundness and permissiveness in tests and bench/).
"""

from __future__ import annotations

from collections.abc import Hashable

from server.core.scheduling.fleet_state import FleetState


def state_key(state: FleetState) -> Hashable:
    return (
        tuple(sorted(state.positions.items(), key=lambda item: item[0])),
        tuple(sorted(state.paths.items())),
        tuple(sorted(state.queues.items())),
    )


class Oracle:
    """Decides true safety; remembers every state it has decided, so reuse one per instance."""

    def __init__(self, max_states: int = 200_000) -> None:
        self._known: dict[Hashable, bool] = {}
        self._max_states = max_states

    def is_truly_safe(self, state: FleetState) -> bool:
        root = state_key(state)
        if root not in self._known:
            if _all_finished(state):
                self._known[root] = True
            else:
                self._search(root, state)
        return self._known[root]

    def _search(self, root_key: Hashable, root: FleetState) -> None:
        """Depth first over the moves. Every move advances one vehicle along its route, so the
        moves form a DAG: no state recurs on its own branch. The first safe state reached
        makes every state on the branch above it safe, the root included."""
        stack: list[tuple[Hashable, list[FleetState]]] = [(root_key, self._successors(root))]
        while stack:
            key, successors = stack[-1]
            if not successors:
                self._known[key] = False  # every way on was unsafe
                stack.pop()
                continue
            nxt = successors.pop()
            nxt_key = state_key(nxt)
            if nxt_key not in self._known and _all_finished(nxt):
                self._known[nxt_key] = True
            verdict = self._known.get(nxt_key)
            if verdict:
                self._known.update((k, True) for k, _ in stack)
                return
            if verdict is None:
                if len(self._known) > self._max_states:
                    raise RuntimeError(f"oracle gave up after {self._max_states} states")
                stack.append((nxt_key, self._successors(nxt)))

    @staticmethod
    def _successors(state: FleetState) -> list[FleetState]:
        return [
            state.advanced(v)
            for v in reversed(state.vehicles)
            if not state.is_finished(v) and state.step_is_possible(v)
        ]


def _all_finished(state: FleetState) -> bool:
    return all(state.is_finished(v) for v in state.vehicles)
