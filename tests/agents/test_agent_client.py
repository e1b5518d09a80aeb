"""The agent against a fake supervisor that speaks the GoTo protocol by hand over real TCP."""

from __future__ import annotations

import asyncio
import contextlib
import json
import math
import os
import signal
import sys
from collections.abc import AsyncIterator
from pathlib import Path

import pytest

from agents import state as agent_state
from agents.client import Agent, AgentConfig, AgentRefused, parse_address
from protocol.codec import decode
from protocol.messages import Ack, Bye, Contact, Done, Hello, Message, Pong, Pose
from warehouse.agv import Turns
from warehouse.errors import InputError
from warehouse.mif import read_floorplan

REPO = Path(__file__).resolve().parents[2]
WELCOME = "WELCOME agv-1 1 scale=50 dock=Dock-1 x=1 y=1 theta=0\n"
HALL_MIF = """Version 300
Charset "Neutral"
Delimiter ","
CoordSys NonEarth Units "m" Bounds (-10, -10) (30, 30)
Columns 3
  kind Char(32)
  name Char(32)
  pallet Char(32)
Data

Region 1
  5
0 0
12 0
12 8
0 8
0 0
Region 1
  5
4 2.5
8 2.5
8 5.5
4 5.5
4 2.5
Point 1 1
Point 1.5 6.5
"""
HALL_MID = """"floor","hall",""
"obstacle","rack",""
"dock","Dock-1",""
"loading","Loading-A","A"
"""


@pytest.fixture
def hall(tmp_path: Path) -> Path:
    """A 12 m x 8 m hall with one rack, a dock at (1, 1) and pallet A at (1.5, 6.5)."""
    (tmp_path / "hall.mif").write_text(HALL_MIF)
    (tmp_path / "hall.mid").write_text(HALL_MID)
    return tmp_path / "hall.mif"


class FakeSupervisor:
    """Accepts connections; each one's decoded lines go to its own queue, in order."""

    def __init__(self) -> None:
        self.connections: asyncio.Queue[tuple[asyncio.Queue[Message], asyncio.StreamWriter]] = (
            asyncio.Queue()
        )
        self._writers: list[asyncio.StreamWriter] = []
        self._tasks: set[asyncio.Task[None]] = set()
        self.server: asyncio.Server | None = None

    async def start(self) -> int:
        self.server = await asyncio.start_server(self._accept, "127.0.0.1", 0)
        return int(self.server.sockets[0].getsockname()[1])

    async def _accept(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        lines: asyncio.Queue[Message] = asyncio.Queue()
        self._writers.append(writer)
        await self.connections.put((lines, writer))
        try:
            while line := await reader.readline():
                if line.strip():
                    await lines.put(decode(line))
        except ConnectionError:
            pass

    async def close(self) -> None:
        assert self.server is not None
        self.server.close()
        for writer in self._writers:
            writer.close()
            with contextlib.suppress(ConnectionError):
                await writer.wait_closed()


async def _next(lines: asyncio.Queue[Message], kind: type, **fields: object) -> object:
    """The next message of this kind (and these field values), skipping others."""
    async with asyncio.timeout(10):
        while True:
            message = await lines.get()
            if isinstance(message, kind) and all(
                getattr(message, k) == v for k, v in fields.items()
            ):
                return message


@pytest.fixture
async def supervisor() -> AsyncIterator[tuple[FakeSupervisor, int]]:
    fake = FakeSupervisor()
    port = await fake.start()
    yield fake, port
    await fake.close()


@pytest.fixture
async def agent_at(
    supervisor: tuple[FakeSupervisor, int], hall: Path
) -> AsyncIterator[tuple[FakeSupervisor, Agent]]:
    fake, port = supervisor
    config = AgentConfig("agv-1", "127.0.0.1", port, "Dock-1", token="s3cret", backoff_min_s=0.05)
    agent = Agent(config, read_floorplan(hall))
    task = asyncio.create_task(agent.run())
    yield fake, agent
    agent.stop()
    async with asyncio.timeout(10):
        await task


async def test_agent_says_hello_with_token_and_dock_then_reports_its_dock_pose(
    agent_at: tuple[FakeSupervisor, Agent],
) -> None:
    fake, _ = agent_at
    lines, writer = await fake.connections.get()
    assert await _next(lines, Hello) == Hello("agv-1", 1, "s3cret", "Dock-1")
    writer.write(WELCOME.encode())
    pose = await _next(lines, Pose)
    assert isinstance(pose, Pose)
    assert (pose.x, pose.y, pose.theta, pose.load) == pytest.approx((1.0, 1.0, 0.0, None))


async def test_agent_follows_two_gotos_lifts_and_reports_in_order(
    agent_at: tuple[FakeSupervisor, Agent],
) -> None:
    fake, _ = agent_at
    lines, writer = await fake.connections.get()
    await _next(lines, Hello)
    writer.write(WELCOME.encode())
    writer.write(b"GOTO 1 2,1 2,4\nGOTO 2 2,6.5 1.5,6.5\nLIFT 3\n")
    received: list[Message] = []
    async with asyncio.timeout(10):
        while Done(3) not in received:
            received.append(await lines.get())
    assert [m for m in received if isinstance(m, Ack)] == [Ack(1), Ack(2), Ack(3)]
    assert [m for m in received if isinstance(m, Done)] == [Done(1), Done(2), Done(3)]
    assert [m for m in received if isinstance(m, Contact)] == [Contact(0)]
    poses = [m for m in received if isinstance(m, Pose)]
    assert poses[-1].load == "A"
    assert (poses[-1].x, poses[-1].y) == pytest.approx((1.5, 6.5), abs=0.05)
    assert [p.t for p in poses] == sorted(p.t for p in poses)
    assert received.index(Done(1)) < received.index(Done(2)) < received.index(Done(3))


async def test_agent_answers_ping_and_logs_an_error_from_the_supervisor(
    agent_at: tuple[FakeSupervisor, Agent], caplog: pytest.LogCaptureFixture
) -> None:
    fake, _ = agent_at
    lines, writer = await fake.connections.get()
    await _next(lines, Hello)
    writer.write(WELCOME.encode() + b"PING 7\nERROR bad-arg line 2: POSE: nonsense\n")
    assert await _next(lines, Pong) == Pong(7)
    await asyncio.sleep(0.05)
    assert "bad-arg" in caplog.text


async def test_agent_reconnects_after_the_supervisor_drops_and_reports_where_it_stands(
    agent_at: tuple[FakeSupervisor, Agent],
) -> None:
    fake, _ = agent_at
    lines, writer = await fake.connections.get()
    await _next(lines, Hello)
    writer.write(WELCOME.encode() + b"GOTO 1 2,1 2,6.5 1.5,6.5\nLIFT 2\n")
    await _next(lines, Done, seq=2)
    writer.close()
    lines, writer = await fake.connections.get()
    assert await _next(lines, Hello) == Hello("agv-1", 1, "s3cret", "Dock-1")
    writer.write(WELCOME.encode())
    pose = await _next(lines, Pose)
    assert isinstance(pose, Pose)
    assert (pose.x, pose.y, pose.load) == (
        pytest.approx(1.5, abs=0.05),
        pytest.approx(6.5, abs=0.05),
        "A",
    )
    writer.write(b"DROP 1\n")
    done = await _next(lines, Done, seq=1)
    assert done == Done(1)


async def test_agent_keeps_trying_with_backoff_until_a_supervisor_listens(hall: Path) -> None:
    fake = FakeSupervisor()
    port = await fake.start()
    await fake.close()
    config = AgentConfig("agv-1", "127.0.0.1", port, "Dock-1", backoff_min_s=0.05)
    agent = Agent(config, read_floorplan(hall))
    task = asyncio.create_task(agent.run())
    await asyncio.sleep(0.3)
    assert not task.done()
    agent.stop()
    async with asyncio.timeout(5):
        await task


async def test_a_wrong_token_refusal_ends_the_agent(
    supervisor: tuple[FakeSupervisor, int], hall: Path
) -> None:
    fake, port = supervisor
    agent = Agent(AgentConfig("agv-1", "127.0.0.1", port, "Dock-1"), read_floorplan(hall))
    task = asyncio.create_task(agent.run())
    lines, writer = await fake.connections.get()
    await _next(lines, Hello)
    writer.write(b"ERROR bad-token HELLO: wrong or missing token\n")
    with pytest.raises(AgentRefused, match="token"):
        async with asyncio.timeout(5):
            await task


def test_supervisor_address_must_be_host_and_port() -> None:
    assert parse_address("supervisor:7000") == ("supervisor", 7000)
    assert parse_address("[::1]:7000") == ("::1", 7000)
    for bad in ("supervisor", ":7000", "host:port", "host:70000"):
        with pytest.raises(ValueError, match="HOST:PORT"):
            parse_address(bad)


async def test_agent_process_says_bye_on_sigterm_and_exits_0(
    supervisor: tuple[FakeSupervisor, int], hall: Path
) -> None:
    fake, port = supervisor
    process = await asyncio.create_subprocess_exec(
        sys.executable,
        "-m",
        "loadmaster",
        "agent",
        "--id",
        "agv-1",
        "--supervisor",
        f"127.0.0.1:{port}",
        "--map",
        str(hall),
        "--dock",
        "Dock-1",
        cwd=REPO,
        stderr=asyncio.subprocess.PIPE,
        env={**os.environ, "PYTHONWARNINGS": "error"},
    )
    try:
        async with asyncio.timeout(20):
            lines, writer = await fake.connections.get()
        await _next(lines, Hello)
        writer.write(WELCOME.encode())
        await _next(lines, Pose)
        process.send_signal(signal.SIGTERM)
        assert isinstance(await _next(lines, Bye), Bye)
        async with asyncio.timeout(10):
            _, stderr = await process.communicate()
        assert process.returncode == 0, stderr.decode()
    finally:
        if process.returncode is None:
            process.kill()
            await process.wait()


async def test_idle_agent_keeps_sending_poses_as_a_heartbeat(
    agent_at: tuple[FakeSupervisor, Agent],
) -> None:
    fake, _ = agent_at
    lines, writer = await fake.connections.get()
    await _next(lines, Hello)
    writer.write(WELCOME.encode())
    first, second, third = [await _next(lines, Pose) for _ in range(3)]
    assert isinstance(first, Pose) and isinstance(third, Pose)
    assert third.t > first.t
    assert (third.x, third.y) == (first.x, first.y)


async def test_agent_brakes_and_reconnects_when_the_supervisor_falls_silent(
    supervisor: tuple[FakeSupervisor, int], hall: Path
) -> None:
    fake, port = supervisor
    config = AgentConfig("agv-1", "127.0.0.1", port, "Dock-1", lost_after_s=0.3)
    agent = Agent(config, read_floorplan(hall))
    task = asyncio.create_task(agent.run())
    try:
        lines, writer = await fake.connections.get()
        await _next(lines, Hello)
        writer.write(WELCOME.encode().replace(b"scale=50", b"scale=1"))
        writer.write(b"GOTO 1 2,1 2,7 11,7\n")
        async with asyncio.timeout(10):
            lines, _ = await fake.connections.get()
        assert await _next(lines, Hello) == Hello("agv-1", 1, None, "Dock-1")
        assert agent.driver is not None
        assert agent.driver.vehicle.remaining_m < 2.0
    finally:
        agent.stop()
        async with asyncio.timeout(10):
            await task


async def _run_agent(config: AgentConfig, hall: Path) -> tuple[Agent, asyncio.Task[None]]:
    agent = Agent(config, read_floorplan(hall))
    return agent, asyncio.create_task(agent.run())


async def _stop(agent: Agent, task: asyncio.Task[None]) -> None:
    agent.stop()
    async with asyncio.timeout(10):
        await task


async def test_agent_with_a_state_file_starts_where_it_stood_with_its_pallet(
    supervisor: tuple[FakeSupervisor, int], hall: Path, tmp_path: Path
) -> None:
    fake, port = supervisor
    state_file = tmp_path / "agv-1.state"
    agent_state.save(state_file, agent_state.AgentState(2.0, 4.0, 1.5, "A"))
    config = AgentConfig("agv-1", "127.0.0.1", port, "Dock-1", state_path=state_file)
    agent, task = await _run_agent(config, hall)
    lines, writer = await fake.connections.get()
    await _next(lines, Hello)
    writer.write(WELCOME.encode() + b"LIFT 1\n")
    pose = await _next(lines, Pose)
    assert isinstance(pose, Pose)
    assert (pose.x, pose.y, pose.theta, pose.load) == pytest.approx((2.0, 4.0, 1.5, "A"))
    assert await _next(lines, Done) == Done(1)  # the pallet is on board already
    await _stop(agent, task)


async def test_agent_keeps_pose_and_load_in_its_state_file_for_the_next_process(
    supervisor: tuple[FakeSupervisor, int], hall: Path, tmp_path: Path
) -> None:
    fake, port = supervisor
    state_file = tmp_path / "agv-1.state"
    config = AgentConfig("agv-1", "127.0.0.1", port, "Dock-1", state_path=state_file)
    agent, task = await _run_agent(config, hall)
    lines, writer = await fake.connections.get()
    await _next(lines, Hello)
    writer.write(WELCOME.encode() + b"GOTO 1 2,1 2,6.5 1.5,6.5\nLIFT 2\n")
    await _next(lines, Done, seq=2)
    stored = agent_state.load(state_file)  # saved before the DONE went out
    assert stored is not None and stored.load == "A"
    assert (stored.x, stored.y) == pytest.approx((1.5, 6.5), abs=0.05)
    await _stop(agent, task)

    agent, task = await _run_agent(config, hall)
    lines, writer = await fake.connections.get()
    await _next(lines, Hello)
    writer.write(WELCOME.encode())
    pose = await _next(lines, Pose)
    assert isinstance(pose, Pose)
    assert (pose.x, pose.y, pose.load) == (
        pytest.approx(1.5, abs=0.05),
        pytest.approx(6.5, abs=0.05),
        "A",
    )
    await _stop(agent, task)


async def test_agent_pose_log_records_each_physics_pose_with_wall_and_sim_time(
    supervisor: tuple[FakeSupervisor, int], hall: Path, tmp_path: Path
) -> None:
    fake, port = supervisor
    pose_log = tmp_path / "agv-1.poses.jsonl"
    config = AgentConfig("agv-1", "127.0.0.1", port, "Dock-1", pose_log_path=pose_log)
    agent, task = await _run_agent(config, hall)
    lines, writer = await fake.connections.get()
    await _next(lines, Hello)
    writer.write(WELCOME.encode() + b"GOTO 1 2,1 2,6.5 1.5,6.5\nLIFT 2\n")
    await _next(lines, Done, seq=2)
    await _stop(agent, task)
    records = [json.loads(line) for line in pose_log.read_text().splitlines()]
    assert set(records[0]) == {"wall", "paced", "t", "x", "y", "theta", "load"}
    assert (records[0]["x"], records[0]["y"], records[0]["load"]) == (1.0, 1.0, None)
    assert (records[-1]["x"], records[-1]["y"]) == pytest.approx((1.5, 6.5), abs=0.05)
    assert records[-1]["load"] == "A"
    assert [r["t"] for r in records] == sorted(r["t"] for r in records)
    assert [r["wall"] for r in records] == sorted(r["wall"] for r in records)
    moving = [b["t"] - a["t"] for a, b in zip(records, records[1:], strict=False)]
    assert len(records) > 20 and max(moving) <= 0.1 + 1e-6  # at least the protocol's 10 Hz


def test_state_file_is_replaced_whole_and_a_torn_one_is_refused(tmp_path: Path) -> None:
    state_file = tmp_path / "agv-1.state"
    assert agent_state.load(state_file) is None
    agent_state.save(state_file, agent_state.AgentState(1.0, 2.0, 0.5, None))
    agent_state.save(state_file, agent_state.AgentState(3.0, 4.0, 0.25, "B"))
    assert agent_state.load(state_file) == agent_state.AgentState(3.0, 4.0, 0.25, "B")
    assert [p.name for p in tmp_path.iterdir()] == ["agv-1.state"]
    state_file.write_text('{"x": 1, "y"')
    with pytest.raises(InputError, match="not an agent state file"):
        agent_state.load(state_file)


async def test_agent_gives_up_on_a_supervisor_that_never_welcomes_it_and_tries_again(
    supervisor: tuple[FakeSupervisor, int], hall: Path
) -> None:
    fake, port = supervisor
    config = AgentConfig("agv-1", "127.0.0.1", port, "Dock-1", backoff_min_s=0.05, lost_after_s=0.3)
    agent, task = await _run_agent(config, hall)
    lines, _ = await fake.connections.get()
    await _next(lines, Hello)  # and no WELCOME: a link that went dark mid-handshake
    lines, writer = await fake.connections.get()
    assert await _next(lines, Hello) == Hello("agv-1", 1, None, "Dock-1")
    writer.write(WELCOME.encode())
    assert isinstance(await _next(lines, Pose), Pose)
    await _stop(agent, task)


async def _closest_pass(hall: Path, port: int, fake: FakeSupervisor, turns: Turns) -> float:
    """How close an agent with these `turns` comes to the corner between two GOTOs, a lane
    and then a junction and the lane after it (as the supervisor releases them)."""
    config = AgentConfig("agv-1", "127.0.0.1", port, "Dock-1", backoff_min_s=0.05, turns=turns)
    agent, task = await _run_agent(config, hall)
    try:
        lines, writer = await fake.connections.get()
        await _next(lines, Hello)
        writer.write(WELCOME.encode())
        writer.write(b"GOTO 1 8,1\nGOTO 2 10,1 10,7\n")
        poses: list[Pose] = []
        async with asyncio.timeout(10):
            while (message := await lines.get()) != Done(2):
                if isinstance(message, Pose):
                    poses.append(message)
        assert (poses[-1].x, poses[-1].y) == pytest.approx((10.0, 7.0), abs=0.05)
        return min(math.dist((p.x, p.y), (10.0, 1.0)) for p in poses)
    finally:
        await _stop(agent, task)


async def test_an_agent_drives_a_junction_bend_as_an_arc_unless_told_to_turn_on_the_spot(
    supervisor: tuple[FakeSupervisor, int], hall: Path
) -> None:
    fake, port = supervisor
    assert await _closest_pass(hall, port, fake, Turns.ARC) > 0.2  # cuts the corner
    assert await _closest_pass(hall, port, fake, Turns.SPOT) < 0.05  # stops on it to turn
