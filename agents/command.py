"""`loadmaster agent`: one vehicle agent process driving a pymunk AGV for a supervisor.

Reads the floorplan (only its walls and stations: the agent needs no lane graph), then runs the
`Agent` until SIGINT or SIGTERM, when it says BYE and exits 0. `--state FILE` keeps the
vehicle's pose and load across a restart of the process (a restarted agent starts where the
file says, not at its dock); `--pose-log FILE` appends every physics POSE as a JSON line;
`--verbose` logs every command received and every DONE or FAIL. Exit 2 for a bad map,
address or state file and for a supervisor that refuses the vehicle for good (wrong token or
protocol version).
"""

from __future__ import annotations

import argparse
import asyncio
import logging
import signal
import sys

from agents.client import Agent, AgentConfig, AgentRefused, parse_address
from warehouse.errors import InputError
from warehouse.mif import read_floorplan


def run(args: argparse.Namespace) -> int:
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO,
        format=f"loadmaster agent {args.id}: %(message)s",
        stream=sys.stderr,
    )
    try:
        host, port = parse_address(args.supervisor)
    except ValueError as error:
        raise InputError("--supervisor", str(error)) from None
    floorplan = read_floorplan(args.map)
    config = AgentConfig(
        args.id,
        host,
        port,
        args.dock,
        args.token,
        state_path=args.state,
        pose_log_path=args.pose_log,
    )
    try:
        asyncio.run(_serve(Agent(config, floorplan)))
    except AgentRefused as refused:
        print(f"loadmaster agent: {refused}", file=sys.stderr)
        return 2
    return 0


async def _serve(agent: Agent) -> None:
    """Run the agent; the first SIGINT or SIGTERM ends it cleanly."""
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, agent.stop)
    try:
        await agent.run()
    finally:
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.remove_signal_handler(sig)
