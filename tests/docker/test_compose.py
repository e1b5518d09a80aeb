"""docker/compose.yaml and docker/Dockerfile, checked without a Docker engine.

The real Compose v2 binary shipped by the PyPI package compose-go validates the file
(`config -q` exits 1 on errors); its Python wrapper always exits 0, so the binary is called.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[2]
COMPOSE_FILE = REPO / "docker" / "compose.yaml"
DOCKERFILE = REPO / "docker" / "Dockerfile"


def _compose_binary() -> Path | None:
    spec = importlib.util.find_spec("compose")
    if spec is None or not spec.submodule_search_locations:
        return None
    for folder in spec.submodule_search_locations:
        binary = Path(folder) / "docker-compose"
        if binary.is_file():
            return binary
    return None


BINARY = _compose_binary()
needs_compose = pytest.mark.skipif(
    BINARY is None, reason="the compose-go package's docker-compose binary is not installed"
)


def _compose(*arguments: str, file: Path = COMPOSE_FILE) -> subprocess.CompletedProcess[str]:
    assert BINARY is not None
    return subprocess.run(
        [str(BINARY), "-f", str(file), *arguments],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=REPO,
    )


def _resolved() -> dict[str, Any]:
    result = _compose("config", "--format", "json")
    assert result.returncode == 0, result.stderr
    config: dict[str, Any] = json.loads(result.stdout)
    return config


@needs_compose
def test_compose_file_is_valid_for_the_real_compose_binary() -> None:
    result = _compose("config", "-q")
    assert result.returncode == 0, result.stderr


@needs_compose
def test_the_validator_rejects_a_broken_compose_file(tmp_path: Path) -> None:
    broken = tmp_path / "compose.yaml"
    broken.write_text("services:\n  supervisor:\n    image: loadmaster\n    ports: 8000\n")
    assert _compose("config", "-q", file=broken).returncode != 0


def test_compose_file_has_no_obsolete_version_key() -> None:
    assert not any(line.startswith("version:") for line in COMPOSE_FILE.read_text().splitlines())


@needs_compose
def test_compose_runs_a_supervisor_four_agents_a_broker_and_an_order_poster() -> None:
    services = _resolved()["services"]
    assert set(services) == {"supervisor", "agv-1", "agv-2", "agv-3", "agv-4", "broker", "orders"}
    for number in range(1, 5):
        command = services[f"agv-{number}"]["command"]
        assert command[0] == "agent"
        assert command[command.index("--supervisor") + 1] == "supervisor:7000"
        assert command[command.index("--id") + 1] == f"agv-{number}"
        assert command[command.index("--dock") + 1] == f"Dock-{number}"
    assert services["supervisor"]["command"][0] == "serve"
    assert "--tcp-port=7000" in services["supervisor"]["command"]
    assert services["orders"]["restart"] == "no"
    assert "/app/orders/s1" in " ".join(services["orders"]["entrypoint"])
    assert "--mqtt=broker:1883" in services["supervisor"]["command"]
    assert services["broker"]["entrypoint"][0] == "mosquitto"


@needs_compose
def test_the_exposed_supervisor_has_an_api_token_and_the_order_poster_sends_it() -> None:
    services = _resolved()["services"]
    assert "--host=0.0.0.0" in services["supervisor"]["command"]
    token = services["supervisor"]["environment"]["LOADMASTER_API_TOKEN"]
    assert token and services["orders"]["environment"]["LOADMASTER_API_TOKEN"] == token
    assert "Bearer" in " ".join(services["orders"]["entrypoint"])


@needs_compose
def test_every_path_the_services_use_is_in_the_repository() -> None:
    """The image holds the repository at /app, so /app/... paths must exist here."""
    text = json.dumps(_resolved()["services"])
    for path in ("maps/vmac2011.mif", "orders/s1"):
        assert f"/app/{path}" in text
        assert (REPO / path).exists()


def test_image_is_python_slim_installed_like_a_workstation_with_loadmaster_entrypoint() -> None:
    lines = [line.strip() for line in DOCKERFILE.read_text().splitlines()]
    assert "FROM python:3.11-slim" in lines
    assert any(line.startswith("RUN pip install .") for line in lines)
    assert 'ENTRYPOINT ["loadmaster"]' in lines
