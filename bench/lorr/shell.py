"""A discrete shell that runs Loadmaster's assignment and safety scheduling under LoRR's rules.

Each timestep, as the start kit's entry would:
1. assignment: idle agents get revealed tasks from the core's planner (`make_planner`, the
   paper's Munkres + annealing by default), with busy agents taking part from the end of
   their task, as the supervisor does (`busy_take_part`; with more agents than open tasks
   that keeps tasks back for busy agents while idle ones wait); a task is one mission (first
   errand as its loading station, last as its truck);
2. routing: an agent with a new task claims current cell -> its errands -> its own dock if the
   core's policy admits the fleet state with that claim (`admits_state`), the shortest route
   first, then one around the agents standing in the way; otherwise it keeps its old claim;
3. scheduling: an agent facing the next cell of its claim moves if the policy admits the state
   after the move (the core's move, leave the cell onto the lane and enter the next cell, made
   whole within the timestep); one not facing it turns; an agent on its next errand waits so
   the errand counts. Agents decide one after another, longest-waiting first, each against
   the state the earlier ones left, which is why a follower may move into a cell vacated in
   the same step but never into an occupied one, and two agents never swap.
   With `reroute_held` = k > 0 (not the supervisor's behaviour, which reroutes only for a new
   mission) an agent the policy held k times in a row claims a route around the agents
   standing in its way, if the policy admits it: it then waits for nobody.
With `max_active` = n > 0 at most n agents are out of their docks or have a task at once; the
others wait in their docks, where they are in nobody's way (fewer vehicles, less congestion).
The referee (`bench.lorr.rules`) checks the joint action and counts the finished tasks.
"""

from __future__ import annotations

import time
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

from bench.lorr.claims import ClaimBook
from bench.lorr.lanes import (
    Routes,
    cell_id,
    cell_of,
    choose_docks,
    choose_parking,
    grid_warehouse,
)
from bench.lorr.problem import LorrProblem
from bench.lorr.rules import Action, Pose, Referee, step
from bench.lorr.traffic import one_way_moves
from server.core.planning import AssignmentProblem, MissionSlot, VehicleSlot, make_planner
from server.core.scheduling.bankers import is_safe
from server.core.scheduling.fleet_state import AtStation, FleetState
from server.core.scheduling.policies import make_policy

__all__ = ["CLAIMS", "LorrShell", "StepStats"]

# where a claim ends: the agent's own dock; past its task's end, on the nearest cell that is no
# errand and on nobody's route; or there, on the nearest parking spot (`choose_parking`)
CLAIMS = ("home", "errand", "parking")


@dataclass
class _Agent:
    index: int
    dock: int
    pose: Pose
    task: int | None = None
    errands: tuple[int, ...] = ()  # the task's errands not yet done
    needs_route: bool = False
    detour: bool = False  # held too long: try the route around standing agents first
    held_steps: int = 0
    waiting_since: int = 0
    in_place: bool = False  # its task's errands are all where it stood when it got it

    @property
    def id(self) -> str:
        return f"a{self.index:04d}"


@dataclass
class StepStats:
    """Counters over a run: what the scheduler did and how long it thought."""

    planning_s: list[float] = field(default_factory=list)
    assignment_s: float = 0.0
    moves: int = 0
    turns: int = 0
    holds: int = 0  # moves the policy refused (the cell ahead was free)
    blocked: int = 0  # moves impossible: the cell ahead taken
    routes_refused: int = 0
    finished_in_place: int = 0  # tasks whose errands were all where their agent stood
    finished_at: list[int] = field(default_factory=list)  # timestep of each finished task

    def planned(self, started: float, assigned: float) -> None:
        """A timestep's planning ran from `started` (assignment until `assigned`) to now."""
        self.planning_s.append(time.perf_counter() - started)
        self.assignment_s += assigned - started


class LorrShell:
    """One LoRR run: the agents, the core's planner and policy, the fleet state they reason
    about (every agent out of its dock, at its cell, claiming its route) and the referee."""

    def __init__(
        self,
        problem: LorrProblem,
        planner: str = "munkres_sa",
        policy: str = "modified_bankers",
        seed: int = 0,
        busy_take_part: bool = True,
        reroute_held: int = 0,
        max_active: int = 0,
        claims: str = "home",
        one_way: bool = False,
        hop: int = 0,
    ) -> None:
        if claims not in CLAIMS:
            raise ValueError(f"unknown claims {claims!r}; choose one of {', '.join(CLAIMS)}")
        self.problem = problem
        self.max_active = max_active
        self.busy_take_part = busy_take_part
        self.reroute_held = reroute_held
        self.claims = claims
        self.hop = hop if claims != "home" else 0
        self.errand_cells = frozenset(c for task in problem.tasks for c in task)
        self.parking = frozenset(choose_parking(problem) if claims == "parking" else ())
        if claims == "home":
            self.docks = choose_docks(problem)
            dock_cells: Collection[int] = self.docks
        else:  # every agent starts parked where it stands; its dock moves with its claims
            self.docks = problem.starts
            dock_cells = self.parking
        moves = one_way_moves(problem.grid, dock_cells) if one_way else None
        self.warehouse = grid_warehouse(problem, dock_cells)
        self.routes = Routes(problem.grid, dock_cells, moves)
        self.planner = make_planner(planner, seed=seed)
        self.policy = make_policy(policy)
        self.referee = Referee(problem)
        self.agents = [
            _Agent(i, dock, Pose(start, 0))
            for i, (start, dock) in enumerate(zip(problem.starts, self.docks, strict=True))
        ]
        self.stats = StepStats()
        self.timestep = 0
        self.finished = 0
        self.state = self._initial_state()
        self.initial_state_safe = is_safe(self.state)
        self._distance = lru_cache(maxsize=1_000_000)(self._node_distance)

    # --- setup ---------------------------------------------------------------------------
    def _initial_state(self) -> FleetState:
        """Agents out of their docks claim a way home, around the others where there is one."""
        if self.claims != "home":
            return FleetState.build(self.warehouse, {}, {})
        standing = frozenset(a.pose.location for a in self.agents)
        positions, paths = {}, {}
        for agent in self.agents:
            here = agent.pose.location
            if here == agent.dock:
                continue
            path = self.routes.path(here, agent.dock, standing) or self.routes.path(
                here, agent.dock
            )
            if path is None:
                raise ValueError(f"agent {agent.index} cannot reach its dock")
            positions[agent.id] = AtStation(cell_id(here))
            paths[agent.id] = tuple(cell_id(c) for c in path)
        return FleetState.build(self.warehouse, positions, paths)

    # --- one timestep ---------------------------------------------------------------------
    def run(self, steps: int) -> None:
        for _ in range(steps):
            self.step()

    def step(self) -> None:
        started = time.perf_counter()
        self._assign()
        assigned = time.perf_counter()
        self._route()
        actions = self._decide()
        self.stats.planned(started, assigned)
        assignment = [a.task if a.task is not None else -1 for a in self.agents]
        self.referee.play(actions, assignment)
        self.timestep += 1
        self._after_moves(actions)

    def _assign(self) -> None:
        if not any(a.task is None for a in self.agents):
            return
        taken = {a.task for a in self.agents if a.task is not None}
        revealed = self.referee.revealed()
        open_tasks = {t: locs for t, locs in revealed.items() if t not in taken}
        if not open_tasks:
            return
        room = self._room()
        vehicles = tuple(
            VehicleSlot(
                a.id, cell_id(a.errands[-1] if a.errands else a.pose.location), a.task is None
            )
            for a in self.agents
            if (a.task is None or self.busy_take_part) and (room > 0 or self._active(a))
        )
        missions = tuple(
            MissionSlot(str(t), cell_id(locs[0]), cell_id(locs[-1]))
            for t, locs in sorted(open_tasks.items())
        )
        problem = AssignmentProblem(vehicles, missions, self._distance, self._node_path)
        by_id = {a.id: a for a in self.agents}
        for vehicle, mission in sorted(self.planner.assign(problem).items()):
            agent = by_id[vehicle]
            if not self._active(agent):
                if room <= 0:
                    continue  # the task stays open; the agent stays in its dock
                room -= 1
            agent.task = int(mission)
            agent.errands = open_tasks[agent.task]
            agent.in_place = set(agent.errands) == {agent.pose.location}
            agent.needs_route = True

    def _active(self, agent: _Agent) -> bool:
        """Out of its dock, or given a task it is about to leave the dock for."""
        return agent.task is not None or agent.id in self.state.positions

    def _room(self) -> int:
        """How many more agents may become active (`max_active` caps them; 0: no cap)."""
        if not self.max_active:
            return len(self.agents)
        return self.max_active - sum(1 for a in self.agents if self._active(a))

    def _node_distance(self, u: str, v: str) -> float:
        return self.routes.distance(cell_of(u), cell_of(v))

    def _node_path(self, u: str, v: str) -> tuple[str, ...]:
        path = self.routes.path(cell_of(u), cell_of(v))
        assert path is not None
        return tuple(cell_id(c) for c in path)

    def _claim(self, agent: _Agent, avoid: frozenset[int]) -> tuple[str, ...] | None:
        cells = self._through((agent.pose.location, *agent.errands, agent.dock), avoid)
        return None if cells is None else tuple(cell_id(c) for c in cells)

    def _errand_claim(
        self, agent: _Agent, avoid: frozenset[int], book: ClaimBook
    ) -> tuple[str, ...] | None:
        """Current cell -> errands -> the nearest cell that is no errand location and that
        nobody else's route passes (the parking spot), through no reserved cell (`ClaimBook`):
        an agent parked on an errand location would keep others from their tasks."""
        reserved = book.reserved(agent.id)
        if reserved.intersection(agent.errands):
            return None
        avoid = avoid | reserved
        cells = self._through((agent.pose.location, *agent.errands), avoid)
        if cells is None:
            return None

        def parks(cell: int) -> bool:
            if self.parking:
                return cell in self.parking and book.may_end_at(agent.id, cell)
            return cell not in self.errand_cells and book.may_end_at(agent.id, cell)

        if not parks(cells[-1]):
            tail = self.routes.nearest(cells[-1], parks, avoid)
            if tail is None:
                return None
            cells.extend(tail[1:])
        return tuple(cell_id(c) for c in cells)

    def _through(self, stops: Sequence[int], avoid: frozenset[int]) -> list[int] | None:
        """The shortest way through `stops` in order, avoiding `avoid`; None if there is none."""
        cells: list[int] = [stops[0]]
        for u, v in zip(stops, stops[1:], strict=False):
            leg = self.routes.path(u, v, avoid)
            if leg is None:
                return None
            cells.extend(leg[1:])
        return cells

    def _hop_claim(
        self, agent: _Agent, avoid: frozenset[int], book: ClaimBook
    ) -> tuple[str, ...] | None:
        """The next at most `hop` cells of the way to the errands, ending at the farthest one
        nobody else's route passes, short of the first reserved cell (`ClaimBook`)."""
        reserved = book.reserved(agent.id)
        stops = (agent.pose.location, *agent.errands)
        cells = self._through(stops, avoid | reserved) or self._through(stops, avoid)
        if cells is None:
            return None
        if len(cells) == 1:
            return (cell_id(cells[0]),)
        limit = min(len(cells) - 1, self.hop)
        for k in range(1, limit + 1):
            if cells[k] in reserved:
                limit = k - 1
                break
        for k in range(limit, 0, -1):
            if book.may_end_at(agent.id, cells[k]):
                return tuple(cell_id(c) for c in cells[: k + 1])
        return None

    def _book(self) -> ClaimBook:
        routes = {v: tuple(cell_of(n) for n in p) for v, p in self.state.paths.items()}
        parked = {a.id: a.pose.location for a in self.agents if a.id not in self.state.positions}
        return ClaimBook(routes, parked)

    def _route(self) -> None:
        standing = frozenset(a.pose.location for a in self.agents)
        book = self._book() if self.claims != "home" else None
        for agent in self.agents:
            if not agent.needs_route:
                continue
            position = AtStation(cell_id(agent.pose.location))
            tried: set[tuple[str, ...]] = set()
            around = standing - {agent.pose.location}
            for avoid in (around, frozenset()) if agent.detour else (frozenset(), around):
                if book is None:
                    claim = self._claim(agent, avoid)
                elif self.hop:
                    claim = self._hop_claim(agent, avoid, book)
                else:
                    claim = self._errand_claim(agent, avoid, book)
                if claim is None or claim in tried:
                    continue
                tried.add(claim)
                candidate = self.state.with_path(agent.id, claim, position)
                if self.policy.admits_state(candidate, agent.id).allowed:
                    self.state = candidate
                    agent.needs_route = agent.detour = False
                    if book is not None:
                        book.claim(agent.id, tuple(cell_of(n) for n in claim))
                        agent.dock = cell_of(claim[-1])
                    break
            else:
                self.stats.routes_refused += 1

    def _decide(self) -> list[Action]:
        actions = [Action.W] * len(self.agents)
        waiting = [a for a in self.agents if a.id in self.state.positions]
        for agent in sorted(waiting, key=lambda a: (a.waiting_since, a.index)):
            actions[agent.index] = self._action(agent)
        return actions

    def _action(self, agent: _Agent) -> Action:
        path = self.state.paths[agent.id]
        here = agent.pose.location
        if len(path) < 2 or (agent.errands and here == agent.errands[0]):
            return Action.W
        ahead = cell_of(path[1])
        facing = self._facing(here, ahead)
        if facing != agent.pose.orientation:
            self.stats.turns += 1
            return Action.CCR if (agent.pose.orientation - facing) % 4 == 1 else Action.CR
        if not self.state.step_is_possible(agent.id):
            self.stats.blocked += 1
            return Action.W
        on_lane = self.state.advanced(agent.id)
        if not on_lane.step_is_possible(agent.id):
            self.stats.blocked += 1
            return Action.W
        moved = on_lane.advanced(agent.id)
        if not self.policy.admits_state(moved, agent.id).allowed:
            self.stats.holds += 1
            agent.held_steps += 1
            if self.reroute_held and agent.held_steps >= self.reroute_held:
                agent.needs_route = agent.detour = True
                agent.held_steps = 0
            return Action.W
        self.state = moved
        self.stats.moves += 1
        return Action.FW

    def _facing(self, here: int, ahead: int) -> int:
        cols = self.problem.grid.cols
        return {1: 0, cols: 1, -1: 2, -cols: 3}[ahead - here]

    def _after_moves(self, actions: Sequence[Action]) -> None:
        grid = self.problem.grid
        for agent, action in zip(self.agents, actions, strict=True):
            agent.pose = step(grid, agent.pose, action)
            if action is Action.FW:
                agent.waiting_since = self.timestep
                agent.held_steps = 0
            here = agent.pose.location
            if agent.errands and here == agent.errands[0]:
                agent.errands = agent.errands[1:]
                if not agent.errands:
                    agent.task = None
                    self.finished += 1
                    self.stats.finished_at.append(self.timestep)
                    self.stats.finished_in_place += agent.in_place
            out = agent.id in self.state.positions
            if not (out and self.state.is_finished(agent.id)):
                continue
            if agent.task is None:
                self.state = self.state.without(agent.id)  # parked in its dock, in nobody's way
            elif self.hop:  # at the end of a hop: parked there until it claims the next one
                self.state = self.state.without(agent.id)
                agent.needs_route = True
        if [a.pose for a in self.agents] != self.referee.poses:
            self.referee.errors.append(f"t={self.timestep}: shell and referee disagree on poses")
