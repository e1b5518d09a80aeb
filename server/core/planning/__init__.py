"""Mission assignment (paper section V): which idle vehicle carries which pallet next.

Pure decision logic: a planner takes an `AssignmentProblem` (vehicles, unassigned missions,
lane-graph distance and path) and returns idle vehicle id -> mission id. No I/O, no clock;
randomness only from a seed. Strategies are picked by name with `make_planner`.
"""

from server.core.planning.annealing import MunkresSAPlanner
from server.core.planning.baselines import CyclicPlanner, GreedyPlanner, MostRequestedPlanner
from server.core.planning.munkres import MunkresPlanner
from server.core.planning.problem import (
    AssignmentProblem,
    CostTable,
    MissionSlot,
    Planner,
    VehicleSlot,
)
from server.core.planning.registry import (
    DEFAULT_PLANNER,
    PLANNER_NAMES,
    PRESET_NAMES,
    make_planner,
    planner_parameters,
    preset,
)

__all__ = [
    "DEFAULT_PLANNER",
    "PLANNER_NAMES",
    "PRESET_NAMES",
    "AssignmentProblem",
    "CostTable",
    "CyclicPlanner",
    "GreedyPlanner",
    "MissionSlot",
    "MostRequestedPlanner",
    "MunkresPlanner",
    "MunkresSAPlanner",
    "Planner",
    "VehicleSlot",
    "make_planner",
    "planner_parameters",
    "preset",
]
