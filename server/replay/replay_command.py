"""`loadmaster replay`'s `run(args)`: read the log, load its map, serve the replay.

The socket is bound here rather than by uvicorn so that `--http-port 0` works: the chosen
port is known before serving starts and is printed for the user (and the tests) to read.
"""

from __future__ import annotations

import argparse
import socket
import webbrowser

import uvicorn

from runrecord.reader import read_run_log
from server.replay.maps import load_replay_map
from server.replay.replay_app import build_app
from server.replay.replay_session import Replay
from warehouse.errors import InputError


def run(args: argparse.Namespace) -> int:
    """Serve until interrupted; a bad log, map or port is an `InputError` for the CLI."""
    log = read_run_log(args.log)
    warehouse, floorplan = load_replay_map(log)
    replay = Replay(log, warehouse, floorplan)
    replay.state_at(log.end_s)  # the whole log folds, or its first bad line is refused now
    app = build_app(replay)
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(("127.0.0.1", args.http_port))
    except OSError as error:
        raise InputError(f"--http-port {args.http_port}", f"cannot listen ({error})") from None
    sock.listen(128)  # connections made as soon as the address is printed wait in the backlog
    host, port = sock.getsockname()[:2]
    url = f"http://{host}:{port}/"
    print(f"loadmaster replay: {url}", flush=True)
    if not args.no_browser and not webbrowser.open(url):
        print("loadmaster replay: no browser to open here; open the address yourself")
    config = uvicorn.Config(app, log_level="warning", timeout_graceful_shutdown=1)
    uvicorn.Server(config).run(sockets=[sock])
    return 0
