"""The page against a supervisor with an api token and a read token: log in once, then all works."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

pytestmark = pytest.mark.browser

ORDER = Path(__file__).resolve().parents[2] / "orders" / "s1" / "T2.xml"


def test_page_logged_in_with_the_api_token_streams_vehicles_and_uploads_an_order(
    guarded_live: tuple[str, str], open_page: Callable[..., Any]
) -> None:
    url, api_token = guarded_live
    watch = open_page(f"{url}/login?token={api_token}")
    page = watch.page
    assert page.url.rstrip("/") == url.rstrip("/")  # the token left the address bar
    page.wait_for_selector("#vehicles li[data-vehicle='agv-1']")
    page.wait_for_function("() => window.loadmaster.polygons.length > 0")
    page.wait_for_function("() => window.loadmaster.vehicles.has('agv-1')")
    page.set_input_files("#upload", str(ORDER))
    page.wait_for_selector("#message:not(.error)")
    assert "accepted" in page.locator("#message").inner_text()
    assert watch.errors == []


def test_page_without_the_login_gets_no_data(
    guarded_live: tuple[str, str], open_page: Callable[..., Any]
) -> None:
    watch = open_page(guarded_live[0])
    status = watch.page.evaluate("async () => (await fetch('/status')).status")
    assert status == 401
