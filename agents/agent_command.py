"""`loadmaster agent`: one vehicle agent process driving a pymunk AGV for a supervisor.

Reads the floorplan (only its walls and stations: the agent needs no lane graph), then runs the
`Agent` until SIGINT or SIGTERM, when it says BYE and exits 0. `--state FILE` keeps the
vehicle's pose and load across a restart of the process (a restarted agent starts where the
file says, not at its dock); `--pose-log FILE` appends every physics POSE as a JSON line;
`--verbose` logs every command received and every DONE or FAIL; `--turns spot` makes it stop
and turn on the spot at every junction bend instead of driving the arc (give it the
supervisor's `timing.turns`, so WAREHOUSim's times and the agent's match). Exit 2 for a bad map,
address or state file and for a supervisor that refuses the vehicle for good (wrong token or
protocol version).

`--protocol vda5050` speaks VDA 5050 over the MQTT broker `--mqtt` instead (`agents.
vda_client`): the vehicle is `<--manufacturer>/<--id>` under `--vda-interface`, stands at its
dock facing out along the access lane (so the agent reads the lane graph too), and runs at
`--speed`, which must be the supervisor's. `--state` and `--pose-log` are GoTo-only.
"""

from __future__ import annotations

import argparse
import asyncio
import logging
import signal
import sys
from pathlib import Path

from agents.client import Agent, AgentConfig, AgentRefused, parse_address
from agents.vda_client import VdaAgent, VdaAgentConfig
from protocol.vda5050 import AgvId
from warehouse.agv import Turns
from warehouse.errors import InputError
from warehouse.mapfile import load_map
from warehouse.mif import read_floorplan


def run(args: argparse.Namespace) -> int:
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO,
        format=f"loadmaster agent {args.id}: %(message)s",
        stream=sys.stderr,
    )
    if args.protocol == "vda5050":
        asyncio.run(_serve(_vda_agent(args)))
        return 0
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
        turns=Turns(args.turns),
    )
    try:
        asyncio.run(_serve(Agent(config, floorplan)))
    except AgentRefused as refused:
        print(f"loadmaster agent: {refused}", file=sys.stderr)
        return 2
    return 0


def _vda_agent(args: argparse.Namespace) -> VdaAgent:
    if args.mqtt is None:
        raise InputError("--mqtt", "--protocol vda5050 needs the broker's HOST:PORT")
    for option, value in (("--state", args.state), ("--pose-log", args.pose_log)):
        if value is not None:
            raise InputError(option, "is for --protocol goto only")
    try:
        host, port = parse_address(args.mqtt)
        agv = AgvId(args.manufacturer, args.id)
    except ValueError as error:
        raise InputError("--mqtt", str(error)) from None
    if not args.speed > 0:
        raise InputError("--speed", f"must be positive, not {args.speed}")
    bundle = load_map(args.map)
    if args.dock not in bundle.warehouse.nodes:
        raise InputError("--dock", f"{args.dock!r} is not a station of {args.map}")
    config = VdaAgentConfig(
        agv,
        host,
        port,
        args.dock,
        bundle.warehouse.station_pose(args.dock),
        args.map_id or Path(args.map).stem,
        interface=args.vda_interface,
        scale=args.speed,
        turns=Turns(args.turns),
    )
    return VdaAgent(config, bundle.floorplan)


async def _serve(agent: Agent | VdaAgent) -> None:
    """Run the agent; the first SIGINT or SIGTERM ends it cleanly."""
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, agent.stop)
    try:
        await agent.run()
    finally:
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.remove_signal_handler(sig)
