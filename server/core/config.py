"""The supervisor's settings. Every result records them, so a run can be reproduced."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass(frozen=True)
class SupervisorConfig:
    planner: str = "munkres_sa"
    planner_params: dict[str, Any] = field(default_factory=dict)
    policy: str = "modified_bankers"
    seed: int = 0
    k_routes: int = 3  # candidate routes tried, shortest first, before a vehicle waits
    pallet_respawn_s: float = 5.0  # VMAC rule: a new pallet appears this long after one is taken
    lost_reassign_s: float = 60.0  # a lost vehicle's mission goes to another vehicle after this
    # how many stop groups behind a truck's current one vehicles may fetch early (0: the
    # paper's strict stop groups); drops stay in order whatever the depth
    pipeline_depth: int = 2  # bench.pipelining: S1-S3 352/411/376 s at 0, 350/373/350 s at 2

    def recorded(self) -> dict[str, Any]:
        data = asdict(self)
        for key in ("planner", "planner_params", "policy", "seed"):
            data.pop(key)
        return data
