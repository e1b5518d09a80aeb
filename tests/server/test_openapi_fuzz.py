"""Schemathesis against the live app's own /openapi.json: no 5xx, answers as documented.

A real uvicorn on an ephemeral port in a thread (the service's timers need a running loop);
requests come from cases generated from the document, valid ones and invalid ones, with the
api token (read and write tokens are both set). The event stream never ends, so GET /events is
left out here (tests/server/test_command.py reads it).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import schemathesis
import uvicorn
from hypothesis import HealthCheck, given, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from server.api import create_app
from server.runtime import Service

TOKEN = "fuzz-token"
READ_TOKEN = "fuzz-read-token"
CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
]
EXAMPLES = 60


@pytest.fixture
def live_url(db_path: Path, make_service: Callable[..., Service]) -> Iterator[str]:
    app = create_app(lambda: make_service(db_path, api_token=TOKEN), read_token=READ_TOKEN)
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=0, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        assert thread.is_alive() and time.monotonic() < deadline, "uvicorn did not start"
        time.sleep(0.02)
    host, port = server.servers[0].sockets[0].getsockname()[:2]
    try:
        yield f"http://{host}:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=30)


@pytest.mark.parametrize(
    "mode", [schemathesis.GenerationMode.POSITIVE, schemathesis.GenerationMode.NEGATIVE]
)
def test_generated_requests_get_documented_answers_and_never_a_server_error(
    live_url: str, mode: schemathesis.GenerationMode
) -> None:
    schema = schemathesis.openapi.from_url(f"{live_url}/openapi.json").exclude(path="/events")

    @given(case=schema.as_strategy(mode))
    @settings(
        max_examples=EXAMPLES,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    def check(case: schemathesis.Case) -> None:
        case.call_and_validate(
            base_url=live_url, headers={"Authorization": f"Bearer {TOKEN}"}, checks=CHECKS
        )

    check()
