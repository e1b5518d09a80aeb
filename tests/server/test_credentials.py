"""Tokens from flags, files and the environment; an exposed API needs a write token."""

from __future__ import annotations

from pathlib import Path

import pytest

from loadmaster.cli import _parser, main, settings_from_args
from server.credentials import (
    API_TOKEN_ENV,
    Credentials,
    check_exposure,
    is_loopback,
    token,
    vehicle_tokens,
)
from server.serve_command import credentials_from, settings_from
from warehouse.errors import InputError

OPEN = Credentials(api_token=None, read_token=None, vehicle_token=None)


def test_a_token_comes_from_the_flag_then_the_file_then_the_environment(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    file = tmp_path / "api.token"
    file.write_text("from-file\nignored second line\n")
    monkeypatch.setenv(API_TOKEN_ENV, "from-env")
    assert token("--api-token", "from-flag", None, API_TOKEN_ENV) == "from-flag"
    assert token("--api-token", None, file, API_TOKEN_ENV) == "from-file"
    assert token("--api-token", None, None, API_TOKEN_ENV) == "from-env"
    monkeypatch.delenv(API_TOKEN_ENV)
    assert token("--api-token", None, None, API_TOKEN_ENV) is None


@pytest.mark.parametrize("content", ["", "\n", "   \n"])
def test_an_empty_token_file_is_an_error_not_an_open_api(tmp_path: Path, content: str) -> None:
    file = tmp_path / "api.token"
    file.write_text(content)
    with pytest.raises(InputError, match="empty"):
        token("--api-token", None, file)


def test_flag_and_file_together_or_a_missing_file_are_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not both"):
        token("--api-token", "x", tmp_path / "t")
    with pytest.raises(InputError, match="cannot read"):
        token("--api-token", None, tmp_path / "missing")


def test_a_vehicle_token_file_holds_one_token_or_one_per_vehicle(tmp_path: Path) -> None:
    single = tmp_path / "one"
    single.write_text("shared-secret\n")
    assert vehicle_tokens(None, single) == "shared-secret"
    table = tmp_path / "table"
    table.write_text("# vehicle token\nagv-1 a1\n\nagv-2 b2\n")
    assert vehicle_tokens(None, table) == {"agv-1": "a1", "agv-2": "b2"}
    assert vehicle_tokens("flag", None) == "flag"


@pytest.mark.parametrize(
    ("content", "where"), [("agv-1 a\nagv-2\n", ":2"), ("agv-1 a\nagv-1 b\n", ":2"), ("#\n", "")]
)
def test_a_bad_vehicle_token_file_names_the_line(tmp_path: Path, content: str, where: str) -> None:
    file = tmp_path / "tokens"
    file.write_text(content)
    with pytest.raises(InputError) as error:
        vehicle_tokens(None, file)
    assert error.value.where == f"{file}{where}"


@pytest.mark.parametrize(
    ("host", "loopback"),
    [("127.0.0.1", True), ("localhost", True), ("::1", True), ("127.1.2.3", True),
     ("0.0.0.0", False), ("::", False), ("192.168.1.5", False), ("supervisor", False)],
)  # fmt: skip
def test_only_loopback_addresses_count_as_private(host: str, loopback: bool) -> None:
    assert is_loopback(host) is loopback


def test_an_exposed_api_needs_a_write_token_or_an_explicit_opt_out() -> None:
    with pytest.raises(InputError, match="--insecure-no-auth"):
        check_exposure("0.0.0.0", OPEN, insecure_no_auth=False)
    check_exposure("0.0.0.0", OPEN, insecure_no_auth=True)
    check_exposure("127.0.0.1", OPEN, insecure_no_auth=False)
    guarded = Credentials(api_token="t", read_token=None, vehicle_token=None)
    check_exposure("0.0.0.0", guarded, insecure_no_auth=False)


def test_serve_on_all_interfaces_without_a_token_exits_2_with_one_line(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv(API_TOKEN_ENV, raising=False)
    assert main(["serve", "--host", "0.0.0.0", "--http-port", "0", "--tcp-port", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("loadmaster serve: --host: 0.0.0.0 is reachable")
    assert len(err.splitlines()) == 1


def test_token_files_reach_the_service_settings_and_the_app(tmp_path: Path) -> None:
    (tmp_path / "api").write_text("w\n")
    (tmp_path / "vehicles").write_text("agv-1 a1\nagv-2 b2\n")
    args = _parser().parse_args(
        ["serve", "--api-token-file", str(tmp_path / "api"), "--read-token", "r"]
        + ["--vehicle-token-file", str(tmp_path / "vehicles")]
    )
    args.tree = settings_from_args(args)
    credentials = credentials_from(args)
    assert credentials.read_token == "r"
    settings = settings_from(args, credentials)
    assert settings.api_token == "w"
    assert settings.vehicle_token == {"agv-1": "a1", "agv-2": "b2"}
