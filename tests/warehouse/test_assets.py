"""The data a wheel must carry: every reference map, scenario and page file is package data."""

from __future__ import annotations

import subprocess
import tomllib
from pathlib import Path

import pytest

from warehouse import assets

REPO = Path(__file__).resolve().parents[2]
SHIPPED_FOLDERS = ("maps", "orders", "web")


def _package_data() -> tuple[list[str], list[str]]:
    config = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["tool"]
    setuptools = config["setuptools"]
    return (
        setuptools["package-data"]["loadmaster"],
        setuptools.get("exclude-package-data", {}).get("loadmaster", []),
    )


def _tracked(folder: str) -> set[str]:
    listed = subprocess.run(
        ["git", "ls-files", folder], cwd=REPO, capture_output=True, text=True, check=True
    ).stdout
    return set(listed.split())


def test_the_package_folders_are_the_top_level_folders_users_name() -> None:
    for folder in SHIPPED_FOLDERS:
        assert (REPO / "loadmaster" / folder).resolve() == (REPO / folder).resolve()


@pytest.mark.parametrize("folder", SHIPPED_FOLDERS)
def test_every_tracked_data_file_matches_a_package_data_pattern(folder: str) -> None:
    included, excluded = _package_data()
    package = REPO / "loadmaster"
    shipped = {str(p.relative_to(package)) for pattern in included for p in package.glob(pattern)}
    shipped -= {str(p.relative_to(package)) for pattern in excluded for p in package.glob(pattern)}
    data = {name for name in _tracked(folder) if not name.endswith(".py")}
    assert data and data <= shipped


def test_reference_map_scenarios_and_page_are_found_through_the_package() -> None:
    assert assets.REFERENCE_MAP.is_file() and assets.REFERENCE_MAP.with_suffix(".mid").is_file()
    assert [p.name for p in assets.scenario_orders("s1")] == ["T1.xml", "T2.xml"]
    assert (assets.web_dir() / "index.html").is_file()
    with pytest.raises(KeyError):
        assets.scenario_orders("s9")
