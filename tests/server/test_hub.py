"""The event stream's fan-out: a slow client loses poses first, and never blocks the server."""

from __future__ import annotations

from server.hub import EventHub


def test_full_queue_drops_poses_but_makes_room_for_notices() -> None:
    hub = EventHub(queue_size=2)
    queue = hub.subscribe()
    hub.publish({"type": "pose", "n": 1}, droppable=True)
    hub.publish({"type": "pose", "n": 2}, droppable=True)
    hub.publish({"type": "pose", "n": 3}, droppable=True)
    hub.publish({"type": "Delivered"})
    items = [queue.get_nowait(), queue.get_nowait()]
    assert items == [{"type": "pose", "n": 2}, {"type": "Delivered"}]
    assert hub.dropped == 2


def test_unsubscribed_client_gets_nothing() -> None:
    hub = EventHub()
    queue = hub.subscribe()
    hub.unsubscribe(queue)
    hub.publish({"type": "Parked"})
    assert queue.empty() and hub.clients == 0
