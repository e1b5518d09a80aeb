"""The live page: serves web/ (plain HTML, JS and CSS, no build step) from a FastAPI app.

`mount_web(app)` adds `GET /` (index.html) and the static files under `/web/`. It adds no
catch-all route, so it may be called before or after the API routes are declared. The files
are package data of `loadmaster` (see `warehouse.assets`), found wherever it is installed.
"""

from __future__ import annotations

from fastapi import FastAPI
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

from warehouse.assets import PACKAGE, web_dir


def mount_web(app: FastAPI) -> None:
    """Serve the page at `/` and its assets at `/web/...` on `app`."""
    index_html = web_dir() / "index.html"

    async def index() -> FileResponse:
        return FileResponse(index_html, media_type="text/html")

    app.add_api_route("/", index, methods=["GET"], include_in_schema=False)
    app.mount("/web", StaticFiles(packages=[(PACKAGE, "web")]), name="web")
