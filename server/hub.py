"""Fan-out of live events to event-stream clients, each with its own bounded queue.

Poses are droppable: a client whose queue is full misses them. A notice for a full queue
pushes out the oldest queued item instead, so a slow client loses history, never the server.
`SentViews` keeps a stream of vehicle views (live or replayed) to the views that changed.
"""

from __future__ import annotations

import asyncio
from typing import Any

QUEUE_SIZE = 256
VIEW = "vehicle_view"
"""The stream item carrying one vehicle's view, as `/vehicles/{id}` returns it."""
GONE = "vehicle_gone"
"""The stream item naming a vehicle no view is made of any more (it left before joining)."""


class EventHub:
    def __init__(self, queue_size: int = QUEUE_SIZE) -> None:
        self._queue_size = queue_size
        self._clients: set[asyncio.Queue[dict[str, Any]]] = set()
        self.dropped = 0

    def subscribe(self) -> asyncio.Queue[dict[str, Any]]:
        queue: asyncio.Queue[dict[str, Any]] = asyncio.Queue(self._queue_size)
        self._clients.add(queue)
        return queue

    def unsubscribe(self, queue: asyncio.Queue[dict[str, Any]]) -> None:
        self._clients.discard(queue)

    @property
    def clients(self) -> int:
        return len(self._clients)

    def publish(self, item: dict[str, Any], droppable: bool = False) -> None:
        for queue in self._clients:
            if queue.full():
                self.dropped += 1
                if droppable:
                    continue
                queue.get_nowait()
            queue.put_nowait(item)


class SentViews:
    """The vehicle views a stream has sent, so that it sends a vehicle's view only when it
    changed. Poses are left out of the comparison: they have a stream of their own."""

    def __init__(self) -> None:
        self._sent: dict[str, dict[str, Any]] = {}

    def reset(self, views: list[dict[str, Any]]) -> None:
        """The client starts over from `views` (a snapshot)."""
        self._sent = {view["id"]: _shown(view) for view in views}

    def changed(self, views: list[dict[str, Any]]) -> tuple[list[dict[str, Any]], list[str]]:
        """The views of `views` unlike the ones last sent, and the vehicles no longer there;
        both count as sent from now on."""
        fresh = [view for view in views if self._sent.get(view["id"]) != _shown(view)]
        gone = sorted(self._sent.keys() - {view["id"] for view in views})
        for view in fresh:
            self._sent[view["id"]] = _shown(view)
        for vehicle in gone:
            del self._sent[vehicle]
        return fresh, gone


def _shown(view: dict[str, Any]) -> dict[str, Any]:
    return {key: value for key, value in view.items() if key != "pose"}
