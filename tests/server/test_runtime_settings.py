"""The live service's configuration derived from the settings tree."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from server.core.settings import PAPER, Settings
from server.runtime import Service, ServiceSettings


def test_the_default_tree_derives_the_services_default_settings() -> None:
    assert ServiceSettings.derived(Settings()) == ServiceSettings()


def test_the_tree_gives_the_core_and_the_periods_and_the_deployment_the_rest() -> None:
    tree = replace(PAPER, live=replace(PAPER.live, speed=20.0, lost_after_s=9.0))
    settings = ServiceSettings.derived(tree, api_token="secret", map_id="hall")
    assert settings.supervisor == PAPER.supervisor
    assert settings.live.speed == 20.0 and settings.live.lost_after_s == 9.0
    assert settings.api_token == "secret" and settings.map_id == "hall"
    assert "secret" not in str(tree.recorded())


def test_the_service_core_runs_the_trees_planner(
    db_path: Path, make_service: Callable[..., Service]
) -> None:
    service = make_service(db_path, supervisor=PAPER.supervisor)
    assert service.core.parameters["planner"]["T"] == PAPER.supervisor.planner_params["T"]
    assert service.core.parameters["k_routes"] == PAPER.supervisor.k_routes
