"""A mark passed is the core event it stands for."""

from __future__ import annotations

from server.core import events as ev
from server.core.motion.marks import MarkKind, mark_event


def test_each_mark_kind_is_its_core_event() -> None:
    assert mark_event(3.0, "v1", (MarkKind.CLEARED, "a")) == ev.Cleared(3.0, "v1", "a")
    assert mark_event(3.0, "v1", (MarkKind.IN_FRONT, "b")) == ev.InFront(3.0, "v1", "b")
    assert mark_event(3.0, "v1", (MarkKind.ARRIVED, "T")) == ev.Arrived(3.0, "v1", "T")
