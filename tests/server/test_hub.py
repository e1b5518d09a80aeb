"""The event stream's fan-out: a slow client loses poses first, and never blocks the server;
the vehicle views a stream sends only when they changed."""

from __future__ import annotations

from server.hub import EventHub, SentViews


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


def test_sent_views_count_a_view_once_and_poses_not_at_all() -> None:
    sent = SentViews()
    parked = {"id": "agv-1", "phase": "parked", "pose": {"x": 0.0}}
    sent.reset([parked])
    assert sent.changed([parked | {"pose": {"x": 1.0}}]) == ([], [])
    driving = parked | {"phase": "to_pickup"}
    other = {"id": "agv-2", "phase": "parked", "pose": None}
    assert sent.changed([driving, other]) == ([driving, other], [])
    assert sent.changed([driving, other]) == ([], [])
    assert sent.changed([driving]) == ([], ["agv-2"])
