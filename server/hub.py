"""Fan-out of live events to event-stream clients, each with its own bounded queue.

Poses are droppable: a client whose queue is full misses them. A notice for a full queue
pushes out the oldest queued item instead, so a slow client loses history, never the server.
"""

from __future__ import annotations

import asyncio
from typing import Any

QUEUE_SIZE = 256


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
