"""`/events` for a replay: vehicle views and the log's records as server-sent events, paced by
the replay clock.

The page consumes the same stream as from the live service: a `snapshot` record (sent on connect
and after every seek) lets it drop what it drew and start over from the folded state, then
each vehicle view that changed (`{"t", "vehicle_view"}`, the shape `/vehicles` returns) as the
stream's own fold of the log reaches each record's time, with the records themselves (poses,
notices), and a `clock` record on every beat keeps its time slider in step.
"""

from __future__ import annotations

import asyncio
import json
from collections.abc import AsyncIterator, Iterator
from typing import Any

from fastapi import Request

from runrecord.schema import Family
from server.hub import VIEW, SentViews
from server.replay.session import LogFold, Replay

STREAM_PERIOD_S = 0.1
"""How often (wall seconds) the event stream checks the clock and sends what came due."""


async def event_stream(replay: Replay, request: Request) -> AsyncIterator[str]:
    """Server-sent events: a snapshot on connect and after each seek, then what came due."""
    fold = LogFold(replay.log, replay.warehouse)
    shown = SentViews()
    seeks, sent = -1, 0
    while not await request.is_disconnected():
        clock = replay.clock
        t = clock.now()
        target = fold.due(t)
        if seeks != clock.seeks or target < sent:
            seeks = clock.seeks
            views = fold.state_at(t).vehicles_json()
            shown.reset(views)
            yield _sse({"t": round(t, 3), "snapshot": {"vehicles": views}})
        else:
            for item in _due_items(fold, shown, sent, target):
                yield _sse(item)
        sent = target
        yield _sse({"t": round(t, 3), "clock": clock.as_json()})
        await asyncio.sleep(STREAM_PERIOD_S)


def _due_items(fold: LogFold, shown: SentViews, start: int, end: int) -> Iterator[dict[str, Any]]:
    """Records `start:end`, each record time's followed by the vehicle views it changed (a
    time with poses only changes none)."""
    records = fold.log.records
    while start < end:
        t = records[start].t
        stop = min(fold.due(t), end)
        group = records[start:stop]
        yield from (record.data for record in group)
        if any(record.kind != Family.POSES for record in group):
            fresh, _ = shown.changed(fold.state_at(t).vehicles_json())
            yield from ({"t": t, VIEW: view} for view in fresh)
        start = stop


def _sse(record: dict[str, Any]) -> str:
    return f"data: {json.dumps(record, separators=(',', ':'))}\n\n"
