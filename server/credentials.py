"""The supervisor's secrets, from a flag, a file or the environment, and the rule that an API
reachable from other hosts is not left open by accident.

Secrets on the command line show in `ps` and shell history, so a file (`--api-token-file`,
mode 0600 is the caller's business) or an environment variable is the usual way; the flags stay
for tests and loopback use. A write token protects POST/DELETE; a read token, when set, also
protects every GET of the API (the page logs in once, see `server.api.auth`).
"""

from __future__ import annotations

import ipaddress
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from warehouse.errors import InputError

API_TOKEN_ENV = "LOADMASTER_API_TOKEN"
READ_TOKEN_ENV = "LOADMASTER_READ_TOKEN"


@dataclass(frozen=True)
class Credentials:
    api_token: str | None  # write (POST, DELETE); also reads
    read_token: str | None  # GETs of the API; None: reads are open
    vehicle_token: str | Mapping[str, str] | None  # one for all, or vehicle id -> token


def token(flag: str, value: str | None, file: Path | None, env: str | None = None) -> str | None:
    """The secret given by `value`, by the first line of `file` or by `$env`, at most one of
    the first two. InputError for both, an unreadable or empty file, or an empty value."""
    if value is not None and file is not None:
        raise InputError(flag, f"give {flag} or {flag}-file, not both")
    if file is not None:
        value = _read(file).partition("\n")[0]
        where = str(file)
    elif value is None and env is not None:
        value, where = os.environ.get(env), f"${env}"
    else:
        where = flag
    if value is not None and not value.strip():
        raise InputError(where, "the token is empty")
    return None if value is None else value.strip()


def vehicle_tokens(value: str | None, file: Path | None) -> str | Mapping[str, str] | None:
    """`--vehicle-token`, or a file of one token for every vehicle, or of `vehicle_id token`
    lines (blank lines and `#` comments skipped)."""
    flag = "--vehicle-token"
    if file is None:
        return token(flag, value, None)
    if value is not None:
        raise InputError(flag, f"give {flag} or {flag}-file, not both")
    lines = [line.split() for line in _read(file).splitlines()]
    entries = [(n, fields) for n, fields in enumerate(lines, 1) if fields and fields[0][0] != "#"]
    if len(entries) == 1 and len(entries[0][1]) == 1:
        return entries[0][1][0]
    table: dict[str, str] = {}
    for number, fields in entries:
        if len(fields) != 2:
            raise InputError(f"{file}:{number}", "expected `vehicle_id token`")
        if fields[0] in table:
            raise InputError(f"{file}:{number}", f"vehicle {fields[0]} is listed twice")
        table[fields[0]] = fields[1]
    if not table:
        raise InputError(str(file), "no tokens in the file")
    return table


def is_loopback(host: str) -> bool:
    """True for an address only this machine can reach (`localhost`, 127.0.0.0/8, ::1)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a host name: it may resolve to anything


def check_exposure(host: str, credentials: Credentials, insecure_no_auth: bool) -> None:
    """Refuse to serve the API on a non-loopback address without a write token."""
    if credentials.api_token is None and not is_loopback(host) and not insecure_no_auth:
        raise InputError(
            "--host",
            f"{host} is reachable from other machines and the API has no write token: give "
            f"--api-token-file FILE (or set {API_TOKEN_ENV}), or --insecure-no-auth to run "
            "without authentication anyway",
        )


def _read(file: Path) -> str:
    try:
        return file.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(str(file), f"cannot read the token file ({error})") from None
