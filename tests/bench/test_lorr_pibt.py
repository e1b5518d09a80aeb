"""One-step space-time claims with priority inheritance (bench.lorr.pibt) and their shell."""

import random
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.lorr.__main__ import run
from bench.lorr.distances import DistanceTables
from bench.lorr.lanes import Routes, cell_id
from bench.lorr.pibt import actions, next_cells
from bench.lorr.pibt_shell import PibtShell
from bench.lorr.problem import read_grid, read_problem
from bench.lorr.rules import Action, Pose, joint_action_errors
from bench.lorr.traffic import one_way_moves
from server.core.planning import AssignmentProblem, MissionSlot, VehicleSlot, make_planner

from .test_lorr import KIT_PROBLEM, MAP, write_problem


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    path = tmp_path_factory.mktemp("grid") / "g.map"
    path.write_text(MAP)
    return read_grid(path)


def manhattan(cols: int):
    def distance(cell: int, goal: int) -> float:
        return abs(cell // cols - goal // cols) + abs(cell % cols - goal % cols)

    return distance


def plan(grid, poses, goals, priorities, seed=0):
    moves = {c: tuple(grid.neighbours(c)) for c in grid.free}
    rng = random.Random(seed)
    return next_cells(grid, moves, poses, goals, priorities, manhattan(grid.cols), rng)


@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_claims_never_put_two_agents_in_one_cell_nor_swap(grid, data):
    free = sorted(grid.free)
    cells = data.draw(st.lists(st.sampled_from(free), min_size=1, max_size=20, unique=True))
    poses = [Pose(c, data.draw(st.integers(0, 3))) for c in cells]
    goals = data.draw(st.lists(st.sampled_from([-1, *free]), min_size=len(cells)))
    priorities = data.draw(st.lists(st.integers(0, 5), min_size=len(cells)))
    nxt = plan(grid, poses, goals[: len(cells)], [float(p) for p in priorities[: len(cells)]])
    assert len(set(nxt)) == len(nxt)  # no two agents in one cell
    for pose, cell in zip(poses, nxt, strict=True):
        assert cell == pose.location or cell in grid.neighbours(pose.location)
    moves = {(p.location, c) for p, c in zip(poses, nxt, strict=True) if c != p.location}
    assert not any((c, p) in moves for p, c in moves)  # no two swapping
    assert joint_action_errors(grid, poses, actions(grid, poses, nxt)) == []


def test_a_higher_priority_agent_makes_a_standing_one_step_aside(grid):
    # row 2 is the only open row; agent 1 stands at (2,3), where (1,3) and (3,3) are free
    poses = [Pose(2 * 7 + 2, 0), Pose(2 * 7 + 3, 0)]
    nxt = plan(grid, poses, [2 * 7 + 5, -1], [5.0, 0.0])
    assert nxt[0] == 2 * 7 + 3  # the claimer takes the cell
    assert nxt[1] != 2 * 7 + 3 and nxt[1] != 2 * 7 + 2  # the other made room, not back


def test_waiting_is_never_preferred_to_turning_onto_a_way_as_short(grid):
    # facing east with its errand two cells west: turning round costs as much as waiting
    poses = [Pose(2 * 7 + 4, 0)]
    assert plan(grid, poses, [2 * 7 + 2], [1.0]) == [2 * 7 + 3]


def test_an_agent_not_facing_its_next_cell_turns_and_its_follower_waits(grid):
    # agent 0 at (2,3) facing east wants north (1,3); agent 1 behind it wants (2,3)
    poses = [Pose(2 * 7 + 3, 0), Pose(2 * 7 + 2, 0)]
    acts = actions(grid, poses, [1 * 7 + 3, 2 * 7 + 3])
    assert acts == [Action.CCR, Action.W]
    assert actions(grid, [Pose(2 * 7 + 3, 3), poses[1]], [1 * 7 + 3, 2 * 7 + 3]) == [
        Action.FW,
        Action.FW,  # following into the vacated cell
    ]


@pytest.mark.parametrize(("reassign", "one_way"), [(False, False), (True, False), (False, True)])
def test_the_shell_finishes_tasks_validly_and_reassigns_only_unopened_ones(
    tmp_path, reassign, one_way
):
    path = write_problem(tmp_path, ["0", "6", "28", "34", "3", "31", "0,34", "6,28"])
    shell = PibtShell(read_problem(path), "munkres", 0, reassign=reassign, one_way=one_way)
    for _ in range(80):
        before = [(t, o) for t, o in zip(shell.tasks, shell.opened, strict=True)]
        shell.step()
        for (task, opened), now in zip(before, shell.tasks, strict=True):
            if opened and task in shell.referee.open_tasks:
                assert now == task  # an opened task stays with its agent
    assert shell.referee.valid, shell.referee.errors[:3]
    assert shell.referee.finished == shell.finished > 0


def test_same_seed_gives_the_same_pibt_run(tmp_path):
    path = write_problem(tmp_path, ["0", "6", "28", "34", "3", "31", "0,34"])
    runs = [run(path, 40, "munkres", "modified_bankers", 3, motion="pibt") for _ in range(2)]
    wall_clock = ("planning_s_per_step", "planning_s_max", "assignment_s_per_step", "setup_s")
    for result in runs:
        for key in (*wall_clock, "wall_s", "steps_over_kit_time_limit"):
            result.pop(key)
    assert runs[0] == runs[1]
    assert runs[0]["valid"] and runs[0]["tasks_finished"] > 0


@pytest.mark.skipif(not KIT_PROBLEM.exists(), reason="start-kit data not on this machine")
def test_the_kit_problem_runs_validly_with_pibt():
    shell = PibtShell(read_problem(Path(KIT_PROBLEM)), "munkres", 0, one_way=True)
    for _ in range(20):
        shell.step()
    assert shell.referee.valid and shell.finished > 0


@pytest.mark.parametrize("one_way", [False, True])
def test_distance_tables_agree_with_the_routes_searches(tmp_path, one_way):
    problem = read_problem(write_problem(tmp_path, ["0"]))
    grid = problem.grid
    moves = one_way_moves(grid) if one_way else {c: tuple(grid.neighbours(c)) for c in grid.free}
    tables, routes = DistanceTables(moves), Routes(grid, (), moves)
    for cell in grid.free:
        for goal in grid.free:
            assert tables.distance(cell, goal) == routes.distance(cell, goal)
            path = tables.path(cell, goal)
            assert path is not None and len(path) - 1 == tables.distance(cell, goal)
            assert all(b in moves[a] for a, b in zip(path, path[1:], strict=False))


def test_the_numpy_munkres_decides_what_the_cores_munkres_decides(tmp_path):
    tasks = ["0", "6", "28", "34", "3", "31", "0,34", "6,28", "14,20"]
    path = write_problem(tmp_path, tasks, starts=(7, 10, 24, 27, 15, 19))
    shell = PibtShell(read_problem(path), "munkres", 0, one_way=True)
    cells = sorted(shell.problem.grid.free)
    vehicles = tuple(VehicleSlot(f"a{k}", cell_id(c), True) for k, c in enumerate(cells[::5]))
    missions = tuple(
        MissionSlot(str(k), cell_id(t[0]), cell_id(t[-1]))
        for k, t in enumerate(shell.problem.tasks)
    )
    for some in (vehicles, vehicles[:3]):
        problem = AssignmentProblem(some, missions, shell._distance, shell._path)
        assert shell._munkres(problem) == make_planner("munkres").assign(problem)
