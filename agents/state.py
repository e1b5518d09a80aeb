"""What an agent remembers across a restart of its process: its pose and what is on its forks.

A real AGV that reboots its computer still stands where it stopped, with the same pallet on
board; our simulated one keeps that in a small JSON file instead. `save` replaces the file
atomically (a temporary file in the same folder, then `os.replace`), so a reader, or an agent
killed with SIGKILL halfway through a save, finds the old state or the new one, never a torn
one. Nothing about released paths or commands is kept: a new connection starts with nothing
released anyway.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

from warehouse.errors import InputError


@dataclass(frozen=True)
class AgentState:
    """Pose in metres and radians; `load` is the pallet on board, None when empty."""

    x: float
    y: float
    theta: float
    load: str | None

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.theta)


def save(path: Path, state: AgentState) -> None:
    """Write the state to `path` atomically."""
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(
        json.dumps({"x": state.x, "y": state.y, "theta": state.theta, "load": state.load})
    )
    os.replace(temporary, path)


def load(path: Path) -> AgentState | None:
    """The state stored in `path`, None if there is no file yet; InputError if it is unreadable."""
    try:
        data = json.loads(path.read_text())
        state = AgentState(
            float(data["x"]), float(data["y"]), float(data["theta"]), _load_of(data["load"])
        )
    except FileNotFoundError:
        return None
    except (OSError, ValueError, TypeError, KeyError) as error:
        raise InputError("--state", f"{path} is not an agent state file: {error}") from None
    if not all(math.isfinite(v) for v in state.pose):
        raise InputError("--state", f"{path} holds a pose that is not finite: {state.pose}")
    return state


def _load_of(value: object) -> str | None:
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"load must be a pallet id or null, not {value!r}")


__all__ = ["AgentState", "load", "save"]
