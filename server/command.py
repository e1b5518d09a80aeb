"""`loadmaster serve`: the supervisor service, REST + TCP + SQLite, in one process and loop.

uvicorn serves the FastAPI app; the app's lifespan starts the vehicles' TCP server and the
service's timers in the same loop and stops them on SIGINT/SIGTERM (BYE to vehicles, tasks
ended, database closed). Once both listen, one line gives the real addresses (ports 0 pick
free ones): `loadmaster serve: http://HOST:PORT tcp HOST:PORT`.
"""

from __future__ import annotations

import argparse
import asyncio

import uvicorn
from fastapi import FastAPI

from server.api import create_app
from server.credentials import (
    API_TOKEN_ENV,
    READ_TOKEN_ENV,
    Credentials,
    check_exposure,
    token,
    vehicle_tokens,
)
from server.runtime import Service, ServiceSettings, open_log
from server.store import Store
from warehouse.errors import InputError
from warehouse.mapfile import load_map


def credentials_from(args: argparse.Namespace) -> Credentials:
    return Credentials(
        api_token=token("--api-token", args.api_token, args.api_token_file, API_TOKEN_ENV),
        read_token=token("--read-token", args.read_token, args.read_token_file, READ_TOKEN_ENV),
        vehicle_token=vehicle_tokens(args.vehicle_token, args.vehicle_token_file),
    )


def settings_from(args: argparse.Namespace, credentials: Credentials) -> ServiceSettings:
    """The settings tree the command line resolved (`args.tree`) plus the deployment's parts."""
    mqtt = broker_address(args.mqtt) if args.mqtt else None
    return ServiceSettings.derived(
        args.tree,
        vehicle_token=credentials.vehicle_token,
        api_token=credentials.api_token,
        adapters=("goto", "vda5050") if mqtt else ("goto",),
        mqtt=mqtt,
        vda_interface=args.vda_interface,
        map_id=args.map_id,
    )


def broker_address(text: str) -> tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError("--mqtt", f"broker address {text!r} is not HOST:PORT")
    return host.strip("[]"), int(port)


def run(args: argparse.Namespace) -> int:
    credentials = credentials_from(args)
    check_exposure(args.host, credentials, args.insecure_no_auth)
    tree = args.tree
    bundle = load_map(args.map, tree.layout.lanes)
    settings = settings_from(args, credentials)
    supervisor = settings.supervisor
    log = open_log(
        args.log,
        {
            "source": "live",
            "map": str(args.map),
            "lanes": str(tree.layout.lanes),
            "orders": [],
            "config": {
                "planner": supervisor.planner,
                "policy": supervisor.policy,
                "seed": supervisor.seed,
                "speed": settings.live.speed,
            },
            "settings": tree.recorded(),
        },
    )

    def factory() -> Service:
        return Service(
            bundle.warehouse,
            bundle.floorplan,
            Store(args.db),
            settings,
            map_name=args.map.stem,
            agv=tree.vehicle,
            log=log,
        )

    app = create_app(factory, args.host, args.tcp_port, read_token=credentials.read_token)
    config = uvicorn.Config(app, host=args.host, port=args.http_port, log_level="warning")
    server = uvicorn.Server(config)
    try:
        asyncio.run(_serve(server, app))
    finally:
        if log is not None:
            log.close()
    return 0


async def _serve(server: uvicorn.Server, app: FastAPI) -> None:
    announce = asyncio.create_task(_announce(server, app))
    try:
        await server.serve()
    finally:
        announce.cancel()


async def _announce(server: uvicorn.Server, app: FastAPI) -> None:
    while not server.started:
        await asyncio.sleep(0.02)
    http_host, http_port = server.servers[0].sockets[0].getsockname()[:2]
    tcp_host, tcp_port = app.state.fleet.address
    print(f"loadmaster serve: http://{http_host}:{http_port} tcp {tcp_host}:{tcp_port}", flush=True)
