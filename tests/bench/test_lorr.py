"""LoRR side by side: problem files, the v2.1.2 rules, the referee, the Loadmaster shell."""

import json
from pathlib import Path

import networkx as nx
import pytest

from bench.lorr.__main__ import run
from bench.lorr.claims import ClaimBook
from bench.lorr.lanes import Routes, cell_id, choose_docks, choose_parking, grid_warehouse
from bench.lorr.problem import read_problem
from bench.lorr.rules import Action, Pose, Referee, joint_action_errors, step
from bench.lorr.shell import LorrShell
from bench.lorr.traffic import one_way_moves
from server.core.scheduling.bankers import is_safe

MAP = """type octile
height 5
width 7
map
E.....S
.@@.@@.
.......
.@@.@@.
S.....E
"""
KIT_PROBLEM = Path("/work/shared/data/lorr-start-kit/warehouse_small_200.json")


def write_problem(
    folder: Path,
    tasks: list[str],
    version: str = "",
    map_text: str = MAP,
    starts: tuple[int, ...] = (7, 10, 24, 27),
    reveal: float = 1.5,
) -> Path:
    (folder / "maps").mkdir()
    (folder / "maps" / "tiny.map").write_text(map_text)
    (folder / "tiny.agents").write_text(f"{len(starts)}\n" + "".join(f"{s}\n" for s in starts))
    header = f"{version}\n" if version else ""
    (folder / "tiny.tasks").write_text(header + f"{len(tasks)}\n" + "\n".join(tasks) + "\n")
    problem = {
        "mapFile": "maps/tiny.map",
        "agentFile": "tiny.agents",
        "taskFile": "tiny.tasks",
        "teamSize": len(starts),
        "numTasksReveal": reveal,
    }
    path = folder / "tiny.json"
    path.write_text(json.dumps(problem))
    return path


@pytest.fixture
def tiny(tmp_path):
    return read_problem(write_problem(tmp_path, ["0", "6", "28", "34", "3", "31"]))


def test_problem_files_are_read_as_the_kit_reads_them(tiny):
    assert (tiny.grid.rows, tiny.grid.cols) == (5, 7)
    assert 8 not in tiny.grid.free and 7 in tiny.grid.free
    assert tiny.starts == (7, 10, 24, 27)
    assert tiny.tasks[0] == (0,) and tiny.tasks_revealed == 6


def test_tasks_with_several_errands_and_a_version_line(tmp_path):
    path = write_problem(tmp_path, ["0,34", "6,28,3"], version="# version for LoRR 2024")
    assert read_problem(path).tasks == ((0, 34), (6, 28, 3))


def test_forward_follows_the_orientation_and_turns_wrap(tiny):
    grid = tiny.grid
    assert step(grid, Pose(14, 0), Action.FW) == Pose(15, 0)  # east
    assert step(grid, Pose(14, 1), Action.FW) == Pose(21, 1)  # south
    assert step(grid, Pose(14, 0), Action.CCR) == Pose(14, 3)
    assert step(grid, Pose(14, 3), Action.CR) == Pose(14, 0)


def test_referee_sees_vertex_and_edge_conflicts_and_walls(tiny):
    grid = tiny.grid
    same_cell = joint_action_errors(grid, [Pose(14, 0), Pose(16, 2)], [Action.FW, Action.FW])
    assert any("vertex conflict" in e for e in same_cell)
    swap = joint_action_errors(grid, [Pose(14, 0), Pose(15, 2)], [Action.FW, Action.FW])
    assert any("edge conflict" in e for e in swap)
    wall = joint_action_errors(grid, [Pose(7, 0)], [Action.FW])
    assert any("unallowed move" in e for e in wall)
    off_the_edge = joint_action_errors(grid, [Pose(6, 0)], [Action.FW])
    assert off_the_edge


def test_following_into_a_vacated_cell_is_allowed(tiny):
    train = [Pose(14, 0), Pose(15, 0), Pose(16, 0)]
    assert joint_action_errors(tiny.grid, train, [Action.FW] * 3) == []


def test_referee_reveals_finishes_and_refuses_double_assignment(tiny):
    referee = Referee(tiny)
    assert sorted(referee.revealed()) == [0, 1, 2, 3, 4, 5]
    waits = [Action.W] * 4
    referee.play(waits, [1, 1, -1, -1])
    assert any("two agents" in e for e in referee.errors)


def test_a_task_finishes_when_its_agent_stands_on_it_after_the_step(tmp_path):
    referee = Referee(read_problem(write_problem(tmp_path, ["7", "34"])))
    assert referee.revealed()[0] == (7,)  # agent 0 starts on 7
    done = referee.play([Action.W] * 4, [0, 1, -1, -1])
    assert done == [0] and referee.finished == 1
    assert 6 in referee.revealed()  # a new task replaces it, from line 6 mod 2
    assert referee.valid


def test_unknown_cells_in_tasks_are_refused(tmp_path):
    from warehouse.errors import InputError

    with pytest.raises(InputError):
        read_problem(write_problem(tmp_path, ["8"]))


def test_docks_keep_the_free_cells_connected_and_avoid_errands(tiny):
    docks = choose_docks(tiny)
    assert len(set(docks)) == 4
    errands = {c for t in tiny.tasks for c in t}
    assert not set(docks) & errands
    routes = Routes(tiny.grid, docks)
    for agent, start in enumerate(tiny.starts):
        for errand in errands:
            path = routes.path(start, errand)
            assert path is not None
            assert not set(path[1:]) & set(docks)  # nobody drives through a dock
        assert routes.path(start, docks[agent]) is not None


def test_every_cell_is_a_station_with_unit_lanes(tiny):
    warehouse = grid_warehouse(tiny, choose_docks(tiny))
    assert len(warehouse.nodes) == len(tiny.grid.free)
    assert all(n.is_station for n in warehouse.nodes.values())
    assert {lane.capacity for lane in warehouse.lanes.values()} == {1}


@pytest.mark.parametrize(
    ("policy", "busy", "reroute"),
    [("modified_bankers", True, 0), ("bankers", True, 0), ("modified_bankers", False, 2)],
)
def test_shell_finishes_tasks_and_the_referee_finds_every_step_valid(tiny, policy, busy, reroute):
    shell = LorrShell(tiny, policy=policy, busy_take_part=busy, reroute_held=reroute)
    assert shell.initial_state_safe and is_safe(shell.state)
    shell.run(80)
    assert shell.referee.valid, shell.referee.errors[:3]
    assert shell.referee.finished == shell.finished > 0


def test_same_seed_gives_the_same_run(tmp_path):
    path = write_problem(tmp_path, ["0", "6", "28", "34", "3", "31", "0,34"])
    first = run(path, 40, "munkres_sa", "modified_bankers", 3)
    again = run(path, 40, "munkres_sa", "modified_bankers", 3)
    for result in (first, again):
        for key in ("planning_s_per_step", "planning_s_max", "assignment_s_per_step"):
            result.pop(key)  # wall-clock figures
        for key in ("setup_s", "wall_s", "steps_over_kit_time_limit"):
            result.pop(key)
    assert first == again
    assert first["valid"] and first["tasks_finished"] > 0
    assert first["start_kit_reference_tasks_per_step"] == 5.73


@pytest.mark.skipif(not KIT_PROBLEM.exists(), reason="start-kit data not on this machine")
def test_the_kit_problem_loads_and_its_first_steps_are_valid():
    shell = LorrShell(read_problem(KIT_PROBLEM), planner="munkres")
    shell.run(2)
    assert shell.referee.valid and len(shell.agents) == 200


def test_command_prints_the_side_by_side_json(tmp_path, capsys):
    from bench.lorr.__main__ import main

    path = write_problem(tmp_path, ["0", "6", "28", "34"])
    assert main([str(path), "--steps", "30", "--planner", "munkres"]) == 0
    result = json.loads(capsys.readouterr().out)
    for key in ("tasks_finished", "tasks_per_step", "planning_s_per_step", "valid"):
        assert key in result
    assert result["valid"] is True
    expected = round(result["tasks_per_step"] / 5.73, 3)
    assert result["ratio_to_start_kit"] == expected


def test_a_cap_keeps_the_other_agents_waiting_in_their_docks(tiny):
    shell = LorrShell(tiny, max_active=2)
    for _ in range(60):
        shell.step()
        active = [a for a in shell.agents if a.task is not None or a.id in shell.state.positions]
        assert len(active) <= 2  # here every agent starts in its dock
    assert shell.referee.valid and shell.finished > 0


OPEN_MAP = """type octile
height 6
width 8
map
E......E
........
........
........
........
S......S
"""


@pytest.fixture
def open_floor(tmp_path):
    tasks = ["0", "47", "40", "7", "47", "0"]
    return read_problem(write_problem(tmp_path, tasks, "", OPEN_MAP, (1, 6, 41), 1))


def _reaches_everything(moves) -> bool:
    graph = nx.DiGraph([(c, n) for c, targets in moves.items() for n in targets])
    graph.add_nodes_from(moves)
    return nx.is_strongly_connected(graph)


def test_one_way_streets_on_open_floor_meet_head_on_only_where_reopened(open_floor):
    moves = one_way_moves(open_floor.grid)
    assert set(moves) == set(open_floor.grid.free)
    assert _reaches_everything(moves)
    both_ways = [(c, n) for c, targets in moves.items() for n in targets if c in moves[n]]
    # alternating streets leave corners that only a two-way lane reconnects (16 of 90 here)
    assert len(both_ways) < sum(len(targets) for targets in moves.values()) / 5


def test_one_way_streets_open_up_where_cells_would_be_cut_off(tiny):
    moves = one_way_moves(tiny.grid)
    assert _reaches_everything(moves)
    for cell, targets in moves.items():
        assert set(targets) <= set(tiny.grid.neighbours(cell))


def test_docks_are_doors_off_the_one_way_streets(open_floor):
    spots = choose_parking(open_floor)
    moves = one_way_moves(open_floor.grid, spots)
    assert _reaches_everything(moves)
    for spot in spots:
        assert set(moves[spot]) == set(open_floor.grid.neighbours(spot))
        assert all(spot in moves[n] for n in moves[spot])


def test_parking_spots_are_on_open_floor_apart_and_off_errands(open_floor):
    spots = choose_parking(open_floor)
    assert spots
    errands = {c for task in open_floor.tasks for c in task}
    grid = open_floor.grid
    for spot in spots:
        assert spot not in errands and spot not in open_floor.starts
        assert not set(grid.neighbours(spot)) & set(spots)
        row, col = divmod(spot, grid.cols)
        assert 0 < row < grid.rows - 1 and 0 < col < grid.cols - 1
    routes = Routes(grid, spots)
    for start in open_floor.starts:
        for errand in errands:
            path = routes.path(start, errand)
            assert path is not None and not set(path) & set(spots)


def test_nearest_finds_the_closest_wanted_cell_and_may_end_in_a_dock(open_floor):
    grid = open_floor.grid
    routes = Routes(grid, (10,))
    assert routes.nearest(8, lambda c: c == 10, frozenset()) == (8, 9, 10)
    assert routes.nearest(8, lambda c: c == 11, frozenset()) == (8, 9, 17, 18, 19, 11)  # no dock
    around = routes.nearest(8, lambda c: c == 10, frozenset({9, 2, 18}))
    assert around is not None and around[-2:] == (11, 10) and len(around) == 9
    assert not set(around) & {9, 2, 18}
    assert routes.nearest(0, lambda c: c == 47, frozenset({1, 8})) is None


def test_a_claim_book_keeps_route_ends_and_parked_cells_to_their_owners():
    book = ClaimBook({"a": (1, 2, 3)}, {"b": 7})
    assert book.reserved("c") == {3, 7}
    assert book.reserved("a") == {7} and book.reserved("b") == {3}
    assert not book.may_end_at("c", 2)  # a's route passes it
    assert book.may_end_at("a", 2) and book.may_end_at("b", 7)
    assert not book.may_end_at("a", 7) and book.may_end_at("c", 9)
    book.claim("b", (7, 8, 9))  # b leaves its parking spot
    assert book.reserved("c") == {3, 9}
    assert not book.may_end_at("a", 8)
    book.claim("a", (3, 4))
    assert book.may_end_at("c", 2) and book.reserved("c") == {4, 9}


@pytest.mark.parametrize(
    ("claims", "one_way", "hop"),
    [("errand", False, 0), ("errand", True, 0), ("errand", True, 2), ("parking", True, 0)],
)
def test_claims_that_end_at_the_errand_finish_tasks_validly(open_floor, claims, one_way, hop):
    options = {"claims": claims, "one_way": one_way, "hop": hop, "busy_take_part": False}
    shell = LorrShell(open_floor, "munkres", "bankers", **options)
    assert not shell.state.positions  # every agent starts parked where it stands
    for _ in range(60):
        shell.step()
        if hop == 0:  # whole claims to a parking spot: Banker's-safe throughout
            assert is_safe(shell.state)
        ends = [path[-1] for path in shell.state.paths.values()]
        assert len(ends) == len(set(ends))
        passed = {n for path in shell.state.paths.values() for n in path}
        out = shell.state.positions
        parked = {cell_id(a.pose.location) for a in shell.agents if a.id not in out}
        assert not parked & passed  # nobody's route passes a parked agent
    assert shell.referee.valid, shell.referee.errors[:3]
    assert shell.referee.finished == shell.finished > 0
