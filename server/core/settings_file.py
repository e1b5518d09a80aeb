"""Settings from TOML text (`loadmaster --settings FILE`): a preset, then the file's values.

The file has an optional top-level `preset = "paper"` and one table per section of
`server.core.settings.Settings` (`[supervisor]`, `[supervisor.planner_params]`, `[vehicle]`,
`[timing]`, `[layout]`, `[sim]`, `[lifelong]`, `[live]`); a key it leaves out keeps the
preset's value. Every key is checked against its field's type, so a typo or a wrong value is
an `InputError` naming the key (`settings.toml: vehicle.max_accel: unknown key; ...`), never a
trace from deep in a run. Takes text, not a path: reading the file is the caller's job.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import fields, replace
from enum import Enum
from typing import Any, get_args, get_origin, get_type_hints

from server.core.planning import PLANNER_NAMES, make_planner
from server.core.scheduling.policies import POLICY_NAMES
from server.core.settings import SECTIONS, Settings, preset_settings
from warehouse.errors import InputError

ZERO_ALLOWED = frozenset(
    {
        "seed",
        "pallet_respawn_s",
        "lost_reassign_s",
        "pipeline_depth",
        "follow_gap_m",
        "approach_margin_m",
        "lift_s",
        "drop_s",
        "recovery_grace_s",
    }
)
"""Numbers that may be 0; every other number must be positive (a zero period or speed would
stall a run)."""


def settings_from_toml(text: str, where: str, preset_name: str | None = None) -> Settings:
    """The tree a TOML file describes, on top of `preset_name` (or the file's own `preset`,
    else `default`); `where` (the file's name) starts every error message."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputError(where, f"not valid TOML: {error}") from None
    return settings_from_mapping(data, where, preset_name)


def settings_from_mapping(
    data: Mapping[str, Any], where: str, preset_name: str | None = None
) -> Settings:
    named = data.get("preset")
    if named is not None and not isinstance(named, str):
        raise InputError(where, f"preset: expected a string, got {named!r}")
    if preset_name is not None and named is not None and named != preset_name:
        raise InputError(where, f"preset: the file says {named!r}, --preset says {preset_name!r}")
    settings = preset_settings(preset_name or named or "default", f"{where}: preset")
    for name, table in data.items():
        if name == "preset":
            continue
        if name not in SECTIONS:
            known = ", ".join(["preset", *SECTIONS])
            raise InputError(where, f"{name}: unknown section; known: {known}")
        if not isinstance(table, dict):
            raise InputError(where, f"{name}: expected a table [{name}], got {table!r}")
        section = _section(getattr(settings, name), table, where, name)
        settings = replace(settings, **{name: section})
    _check_strategies(settings, where)
    return settings


def _section(current: Any, table: Mapping[str, Any], where: str, name: str) -> Any:
    hints = get_type_hints(type(current))
    known = [f.name for f in fields(current) if f.init]
    changes: dict[str, Any] = {}
    for key, raw in table.items():
        if key not in known:
            raise InputError(where, f"{name}.{key}: unknown key; known keys: {', '.join(known)}")
        changes[key] = _value(raw, hints[key], where, f"{name}.{key}")
    planner = changes.get("planner")
    if planner is not None and planner != current.planner and "planner_params" not in changes:
        changes["planner_params"] = {}  # the preset's parameters belong to its planner
    return replace(current, **changes)


def _value(raw: Any, kind: Any, where: str, key: str) -> Any:
    """`raw` as a value of type `kind` (a field's type hint), or an InputError naming `key`."""
    if kind is bool:
        if isinstance(raw, bool):
            return raw
        raise InputError(where, f"{key}: expected true or false, got {raw!r}")
    if kind is str:
        if isinstance(raw, str):
            return raw
        raise InputError(where, f"{key}: expected a string, got {raw!r}")
    if kind is int or kind is float:
        return _number(raw, kind, where, key)
    if isinstance(kind, type) and issubclass(kind, Enum):
        choices = [str(member.value) for member in kind]
        if raw in choices:
            return kind(raw)
        raise InputError(where, f"{key}: expected one of {', '.join(choices)}, got {raw!r}")
    if get_origin(kind) is dict:
        if isinstance(raw, dict):
            return dict(raw)
        raise InputError(where, f"{key}: expected a table, got {raw!r}")
    if get_origin(kind) is tuple and get_args(kind) == (int, int):
        return _range(raw, where, key)
    raise AssertionError(f"{key}: no reader for fields of type {kind!r}")


def _number(raw: Any, kind: type, where: str, key: str) -> int | float:
    accepted = (int,) if kind is int else (int, float)
    if isinstance(raw, bool) or not isinstance(raw, accepted):
        expected = "a whole number" if kind is int else "a number"
        raise InputError(where, f"{key}: expected {expected}, got {raw!r}")
    least = "at least 0" if key.rpartition(".")[2] in ZERO_ALLOWED else "greater than 0"
    if not math.isfinite(raw) or raw < 0 or (raw == 0 and least != "at least 0"):
        raise InputError(where, f"{key}: must be finite and {least}, got {raw!r}")
    return kind(raw)


def _range(raw: Any, where: str, key: str) -> tuple[int, int]:
    if (
        isinstance(raw, list)
        and len(raw) == 2
        and all(isinstance(v, int) and not isinstance(v, bool) for v in raw)
        and 1 <= raw[0] <= raw[1]
    ):
        return raw[0], raw[1]
    raise InputError(where, f"{key}: expected [low, high] with 1 <= low <= high, got {raw!r}")


def _check_strategies(settings: Settings, where: str) -> None:
    supervisor = settings.supervisor
    if supervisor.planner not in PLANNER_NAMES:
        raise InputError(
            where,
            f"supervisor.planner: unknown planner {supervisor.planner!r}; "
            f"choose one of {', '.join(PLANNER_NAMES)}",
        )
    if supervisor.policy not in POLICY_NAMES:
        raise InputError(
            where,
            f"supervisor.policy: unknown policy {supervisor.policy!r}; "
            f"choose one of {', '.join(POLICY_NAMES)}",
        )
    try:
        make_planner(supervisor.planner, supervisor.seed, **supervisor.planner_params)
    except (TypeError, ValueError) as error:
        raise InputError(where, f"supervisor.planner_params: {error}") from None
