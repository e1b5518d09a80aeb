"""The live page: serves web/ (plain HTML, JS and CSS, no build step) from a FastAPI app.

`mount_web(app)` adds `GET /` (index.html) and the static files under `/web/`. It adds no
catch-all route, so it may be called before or after the API routes are declared.
"""

from __future__ import annotations

from pathlib import Path

from fastapi import FastAPI
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

WEB_DIR = Path(__file__).resolve().parent.parent / "web"


def mount_web(app: FastAPI) -> None:
    """Serve the page at `/` and its assets at `/web/...` on `app`."""

    async def index() -> FileResponse:
        return FileResponse(WEB_DIR / "index.html", media_type="text/html")

    app.add_api_route("/", index, methods=["GET"], include_in_schema=False)
    app.mount("/web", StaticFiles(directory=WEB_DIR), name="web")
