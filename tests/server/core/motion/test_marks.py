"""A mark passed is the core event it stands for."""

from __future__ import annotations

import pytest

from server.core import events as ev
from server.core.motion.marks import mark_event


def test_each_mark_kind_is_its_core_event() -> None:
    assert mark_event(3.0, "v1", ("cleared", "a")) == ev.Cleared(3.0, "v1", "a")
    assert mark_event(3.0, "v1", ("in_front", "b")) == ev.InFront(3.0, "v1", "b")
    assert mark_event(3.0, "v1", ("arrived", "T")) == ev.Arrived(3.0, "v1", "T")


def test_an_unknown_mark_is_refused() -> None:
    with pytest.raises(ValueError, match="lifted"):
        mark_event(3.0, "v1", ("lifted", "T"))
