"""`/events` for a replay: the log's records as server-sent events, paced by the replay clock.

The page consumes the same stream as from the live service; a `snapshot` record (sent on
connect and after every seek) lets it drop what it drew and start over from the folded state,
and a `clock` record on every beat keeps its time slider in step.
"""

from __future__ import annotations

import asyncio
import json
from collections.abc import AsyncIterator
from typing import Any

from fastapi import Request

from server.replay.session import Replay

STREAM_PERIOD_S = 0.1
"""How often (wall seconds) the event stream checks the clock and sends what came due."""


async def event_stream(replay: Replay, request: Request) -> AsyncIterator[str]:
    """Server-sent events: a snapshot on connect and after each seek, then records as due."""
    seeks, sent = -1, 0
    while not await request.is_disconnected():
        clock = replay.clock
        t = clock.now()
        target = replay.due(t)
        if seeks != clock.seeks or target < sent:
            seeks = clock.seeks
            state = replay.state_at(t)
            yield _sse({"t": round(t, 3), "snapshot": {"vehicles": state.vehicles_json()}})
        else:
            for record in replay.log.records[sent:target]:
                yield _sse(record.data)
        sent = target
        yield _sse({"t": round(t, 3), "clock": clock.as_json()})
        await asyncio.sleep(STREAM_PERIOD_S)


def _sse(record: dict[str, Any]) -> str:
    return f"data: {json.dumps(record, separators=(',', ':'))}\n\n"
