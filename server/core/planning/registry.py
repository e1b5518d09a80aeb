"""Assignment strategies by name, so configuration picks one and results record which.

Each call of `make_planner` builds a fresh planner: planners may keep state across decisions
(cyclic's pointer), so each supervisor or simulation run must own its own.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from server.core.planning.annealing import PAPER_PARAMETERS, MunkresSAPlanner
from server.core.planning.baselines import CyclicPlanner, GreedyPlanner, MostRequestedPlanner
from server.core.planning.munkres import MunkresPlanner
from server.core.planning.problem import Planner

_FACTORIES: dict[str, Callable[..., Planner]] = {
    "munkres_sa": MunkresSAPlanner,
    "munkres": MunkresPlanner,
    "greedy": GreedyPlanner,
    "cyclic": CyclicPlanner,
    "most_requested": MostRequestedPlanner,
}

PLANNER_NAMES: tuple[str, ...] = tuple(_FACTORIES)
DEFAULT_PLANNER = "munkres_sa"

_PRESETS: dict[str, tuple[str, dict[str, Any]]] = {
    "paper": ("munkres_sa", dict(PAPER_PARAMETERS)),
}
PRESET_NAMES: tuple[str, ...] = tuple(_PRESETS)


def preset(name: str) -> tuple[str, dict[str, Any]]:
    """Strategy name and parameters of a named set, for `make_planner(name, **params)`.

    `paper` is munkres_sa with the paper's T = 5800, alpha = 0.6, I_max = 10 and full overlap,
    to reproduce its Table III; the defaults are ours (chosen by bench.anneal_sweep).
    """
    if name not in _PRESETS:
        raise ValueError(f"unknown planner preset {name!r}; choose one of {', '.join(_PRESETS)}")
    strategy, params = _PRESETS[name]
    return strategy, dict(params)


def make_planner(name: str, seed: int = 0, **params: Any) -> Planner:
    """A new planner called `name`, with its parameters; bad names or parameters: ValueError.

    `seed` goes to strategies that use randomness and is ignored by deterministic ones.
    """
    factory = _FACTORIES.get(name)
    if factory is None:
        raise ValueError(
            f"unknown assignment strategy {name!r}; choose one of {', '.join(PLANNER_NAMES)}"
        )
    accepted = _parameter_names(factory)
    unknown = sorted(set(params) - accepted)
    if unknown:
        allowed = ", ".join(sorted(accepted - {"seed"})) or "none"
        raise ValueError(
            f"assignment strategy {name!r} has no parameter {', '.join(unknown)}; "
            f"its parameters: {allowed}"
        )
    if "seed" in accepted:
        params["seed"] = seed
    return factory(**params)


def planner_parameters(planner: Planner) -> dict[str, Any]:
    """Name and settings of a planner (seed, T, alpha, I_max, ...), to record with results."""
    out: dict[str, Any] = {"name": planner.name}
    if dataclasses.is_dataclass(planner):
        for f in dataclasses.fields(planner):
            if f.init:
                out[f.name] = getattr(planner, f.name)
    return out


def _parameter_names(factory: Callable[..., Planner]) -> set[str]:
    assert dataclasses.is_dataclass(factory)
    return {f.name for f in dataclasses.fields(factory) if f.init}
