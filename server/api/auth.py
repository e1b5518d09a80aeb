"""Who may read and who may write: bearer tokens, and a cookie so the web page can log in.

The write token (`ServiceSettings.api_token`) guards POST and DELETE and also reads; the read
token (given to `create_app`) guards every GET of the API when it is set. Neither set: open.

A browser cannot put a header on an EventSource, so the page logs in once at
`GET /login?token=...`, which sets an HttpOnly, SameSite=Strict cookie and redirects to `/`.
The cookie counts for reads, and for writes only with an `Origin` header naming this server
(what a browser sends with the page's own POST): another site cannot post with it.
"""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends, Request, Security
from fastapi.responses import RedirectResponse
from fastapi.security import APIKeyCookie, HTTPAuthorizationCredentials, HTTPBearer

from server.api.problems import Problem

COOKIE = "loadmaster_token"

_bearer = HTTPBearer(auto_error=False, description="the api (write) or read token")
_cookie = APIKeyCookie(name=COOKIE, auto_error=False, description="set by GET /login")
Bearer = Annotated[HTTPAuthorizationCredentials | None, Security(_bearer)]
Cookie = Annotated[str | None, Security(_cookie)]


def _write_token(request: Request) -> str | None:
    token: str | None = request.app.state.service.settings.api_token
    return token


def _read_token(request: Request) -> str | None:
    token: str | None = request.app.state.read_token
    return token


def _same(given: str | None, token: str | None) -> bool:
    return (
        given is not None
        and token is not None
        and hmac.compare_digest(given.encode(), token.encode())
    )


def _same_origin(request: Request) -> bool:
    origin = request.headers.get("origin")
    return origin is not None and origin == f"{request.url.scheme}://{request.url.netloc}"


async def require_write(
    request: Request,
    bearer: Bearer,
    cookie: Cookie,
) -> None:
    """401 unless the write token came as a bearer token, or as the page's cookie."""
    token = _write_token(request)
    if token is None:
        return
    given = bearer.credentials if bearer is not None else None
    if _same(given, token) or (_same(cookie, token) and _same_origin(request)):
        return
    raise Problem(401, "Unauthorized", "Authorization: Bearer <api token> is required")


async def require_read(
    request: Request,
    bearer: Bearer,
    cookie: Cookie,
) -> None:
    """401 unless no read token is set, or the read or write token came either way."""
    read = _read_token(request)
    if read is None:
        return
    tokens = (read, _write_token(request))
    given = [bearer.credentials if bearer is not None else None, cookie]
    if any(_same(g, t) for g in given for t in tokens):
        return
    raise Problem(
        401, "Unauthorized", "Authorization: Bearer <read token> is required (or GET /login)"
    )


READ = [Depends(require_read)]
WRITE = [Depends(require_write)]


async def login(request: Request, token: str) -> RedirectResponse:
    """Check `token` and keep it in the page's cookie; then show the page."""
    tokens = [t for t in (_read_token(request), _write_token(request)) if t is not None]
    if tokens and not any(_same(token, t) for t in tokens):
        raise Problem(401, "Unauthorized", "the token is neither the read nor the api token")
    answer = RedirectResponse("/", status_code=303)
    answer.set_cookie(COOKIE, token, httponly=True, samesite="strict", path="/")
    return answer
