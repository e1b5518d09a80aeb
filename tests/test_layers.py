"""The arrows point one way: each layer imports only the layers below it.

warehouse/ (the model) is at the bottom; protocol/ and the core (server/core/) sit on it; the
run record (runrecord/: the log's schema, writer, reader, folds, reports) sits on the core;
WAREHOUSim and the live service stand side by side on it and never import each other;
the vehicle side (agents/, sim2d/) needs only the model and the protocol; the CLI and the demo
(loadmaster/) are at the top. Checked from the source, import statements included where they
are nested in functions or under TYPE_CHECKING.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

ABOVE_THE_CORE = ("runrecord", "warehousim", "agents", "sim2d", "loadmaster", "bench")
FORBIDDEN: dict[str, tuple[str, ...]] = {
    "warehouse": ("server", "protocol", *ABOVE_THE_CORE),
    "protocol": ("server", *ABOVE_THE_CORE),
    "server.core": ("server.", "protocol", *ABOVE_THE_CORE),
    "runrecord": ("server.", "warehousim", "agents", "sim2d", "protocol", "loadmaster", "bench"),
    "server": ("warehousim", "agents", "sim2d", "loadmaster", "bench"),
    "warehousim": ("server.", "agents", "sim2d", "protocol", "loadmaster", "bench"),
    "agents": ("server", "warehousim", "loadmaster", "bench", "runrecord"),
    "sim2d": ("server", "warehousim", "agents", "protocol", "loadmaster", "bench", "runrecord"),
}
"""Package -> imports it must not make. "server." forbids the service but not server.core
(warehousim, the run record and the core itself may use the core)."""

ALLOWED = {
    ("server.core", "server.core"),
    ("warehousim", "server.core"),
    ("runrecord", "server.core"),
}


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
    return found


def _layer(module: str) -> str | None:
    for layer in sorted(FORBIDDEN, key=len, reverse=True):
        if module == layer or module.startswith(layer + "."):
            return layer
    return None


def _breaks(layer: str, imported: str) -> bool:
    for rule in FORBIDDEN[layer]:
        prefix = rule.rstrip(".")
        hits = imported == prefix or imported.startswith(prefix + ".")
        if rule.endswith("."):  # the package's submodules, except those allowed
            hits = imported.startswith(rule) and not any(
                layer == src and (imported == dst or imported.startswith(dst + "."))
                for src, dst in ALLOWED
            )
        if hits:
            return True
    return False


def _sources() -> list[Path]:
    return sorted(
        path
        for package in FORBIDDEN
        if "." not in package
        for path in (ROOT / package).rglob("*.py")
    )


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(ROOT)))
def test_module_imports_only_layers_below_it(path: Path) -> None:
    module = _module_name(path)
    layer = _layer(module)
    assert layer is not None
    wrong = [f"line {line}: {name}" for line, name in _imports(path) if _breaks(layer, name)]
    assert wrong == [], f"{module} ({layer} layer) imports upward: {', '.join(wrong)}"


def test_the_rules_catch_an_upward_import() -> None:
    assert _breaks("server", "warehousim.runner")
    assert _breaks("warehousim", "server.runtime")
    assert not _breaks("warehousim", "server.core.supervisor")
    assert _breaks("server.core", "server.runtime")
    assert not _breaks("server.core", "server.core.events")
    assert _breaks("warehouse", "server.core")
    assert _breaks("runrecord", "server.runtime")
    assert _breaks("runrecord", "warehousim.engine")
    assert not _breaks("runrecord", "server.core.supervisor")
    assert not _breaks("server", "runrecord.reader")
    assert not _breaks("warehousim", "runrecord.writer")
