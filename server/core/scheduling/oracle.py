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
        stack: list[tuple[FleetState, list[FleetState]]] = []
        root = state_key(state)
        if root in self._known:
            return self._known[root]
        on_stack: set[Hashable] = {root}
        stack.append((state, self._successors(state)))
        while stack:
            current, successors = stack[-1]
            key = state_key(current)
            if all(current.is_finished(v) for v in current.vehicles):
                self._known[key] = True
            if self._known.get(key):
                stack.pop()
                on_stack.discard(key)
                if stack:
                    self._known[state_key(stack[-1][0])] = True
                continue
            if not successors:
                self._known.setdefault(key, False)
                stack.pop()
                on_stack.discard(key)
                continue
            nxt = successors.pop()
            nxt_key = state_key(nxt)
            if nxt_key in self._known:
                if self._known[nxt_key]:
                    self._known[key] = True
                continue
            if nxt_key in on_stack:
                continue
            if len(self._known) > self._max_states:
                raise RuntimeError(f"oracle gave up after {self._max_states} states")
            on_stack.add(nxt_key)
            stack.append((nxt, self._successors(nxt)))
        return self._known[root]

    @staticmethod
    def _successors(state: FleetState) -> list[FleetState]:
        return [
            state.advanced(v)
            for v in reversed(state.vehicles)
            if not state.is_finished(v) and state.step_is_possible(v)
        ]
