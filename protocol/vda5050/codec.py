"""Bytes <-> VDA 5050 messages: `encode` and a strict `decode` that never raises anything but
DecodeError, whose reason names the subtopic, the field and what is wrong with it."""

from __future__ import annotations

import json
from datetime import UTC, datetime
from typing import TypeVar, cast

from pydantic import BaseModel, ValidationError

from protocol.vda5050.errors import DecodeError
from protocol.vda5050.messages import (
    Connection,
    Factsheet,
    InstantActions,
    Message,
    Order,
    State,
    Visualization,
)

MAX_PAYLOAD = 1 << 20
"""Bytes; a larger payload is refused before parsing (a state of a long order is ~100 kB)."""

MODELS: dict[str, type[BaseModel]] = {
    "order": Order,
    "instantActions": InstantActions,
    "state": State,
    "connection": Connection,
    "visualization": Visualization,
    "factsheet": Factsheet,
}

_SHOWN_ERRORS = 3

_Stamped = TypeVar("_Stamped", bound=Message)


def decode(subtopic: str, payload: bytes) -> Message:
    """The message a payload on `subtopic` holds."""
    model = MODELS.get(subtopic)
    if model is None:
        raise DecodeError(subtopic, "unknown subtopic")
    if len(payload) > MAX_PAYLOAD:
        raise DecodeError(subtopic, f"payload of {len(payload)} bytes exceeds {MAX_PAYLOAD}")
    try:
        message = cast(Message, model.model_validate_json(payload))
    except ValidationError as error:
        raise DecodeError(subtopic, _reason(error)) from None
    if not message.version.startswith("2."):
        raise DecodeError(subtopic, f"version {message.version!r} is not 2.x")
    return message


def encode(message: Message, *, instant_actions_alias: bool = False) -> bytes:
    """Compact JSON with the specification's field names; unset optional fields left out.

    `instant_actions_alias` also writes an instantActions message's `actions` as
    `instantActions`, the 1.1 name that vda-5050-lib 1.4 still requires in 2.0 (the schemas
    allow extra fields, so vehicles that follow 2.0 read the same message)."""
    data = message.model_dump(mode="json", by_alias=True, exclude_none=True)
    if instant_actions_alias and isinstance(message, InstantActions):
        data["instantActions"] = data["actions"]
    return json.dumps(data, separators=(",", ":"), ensure_ascii=False).encode()


def stamped(message: _Stamped, header_id: int, when: datetime) -> _Stamped:
    """The message with its header filled in, as it goes out (a vehicle stamps its state)."""
    timestamp = when.astimezone(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")
    copy = message.model_copy(update={"header_id": header_id, "timestamp": timestamp})
    return cast(_Stamped, copy)


def _reason(error: ValidationError) -> str:
    problems = error.errors(include_url=False)
    parts = []
    for problem in problems[:_SHOWN_ERRORS]:
        if problem["type"].startswith("json_"):
            parts.append(f"not JSON: {problem['msg']}")
            continue
        where = ".".join(str(p) for p in problem["loc"]) or "message"
        parts.append(f"{where}: {problem['msg']}")
    more = len(problems) - _SHOWN_ERRORS
    if more > 0:
        parts.append(f"and {more} more")
    return "; ".join(parts)
