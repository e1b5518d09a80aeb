"""The `loadmaster` command: one subcommand per job, each implemented in its own package.

Each subcommand's `run(args) -> int` is imported only when that subcommand runs, so
`loadmaster map` does not pay for FastAPI or pymunk. Exit status: 0 ok, 1 the run found a
problem (deadlock, safety violation), 2 bad input (one readable line on stderr).

`sim` and `serve` run from one settings tree (`server.core.settings`): a preset (`--preset`),
then a TOML file's values (`--settings`), then the explicit flags (`--planner`, `--lanes`, ...).
Both options may come before the subcommand or after it.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from warehouse.assets import REFERENCE_MAP, SCENARIOS
from warehouse.errors import InputError
from warehouse.oneway import LaneLayout

if TYPE_CHECKING:
    from server.core.settings import Settings

LANES_HELP = (
    "one-way: contested lanes one-way where the detour is small (default); two-way: as built"
)

SETTINGS_HELP = "TOML file of settings over the preset (see README, Settings)"
PRESET_HELP = "named settings: default (today's choices) or paper (the paper's, for Table III)"
_SETTLED = ("sim", "serve")  # the subcommands that run from a settings tree

# subcommand -> module whose run(args) implements it
_COMMANDS = {
    "map": "warehouse.map_command",
    "orders": "warehouse.orders.orders_command",
    "sim": "warehousim.sim_command",
    "serve": "server.serve_command",
    "agent": "agents.agent_command",
    "demo": "loadmaster.demo",
    "replay": "server.replay",
    "report": "runrecord.report",
}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="loadmaster", description=__doc__.splitlines()[0])
    parser.add_argument("--settings", type=Path, help=SETTINGS_HELP)
    parser.add_argument("--preset", help=PRESET_HELP)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("map", help="build the lane graph of a MIF/MID floorplan and report it")
    p.add_argument("map", type=Path, nargs="?", default=REFERENCE_MAP)
    p.add_argument("--png", type=Path, help="write a picture of floorplan and lane graph")
    p.add_argument("--geojson", type=Path, help="write the lane graph as GeoJSON")
    p.add_argument("--json", action="store_true", help="print the quality figures as JSON")
    _lanes(p)

    p = sub.add_parser("orders", help="validate truck order files against a map, list missions")
    p.add_argument("files", type=Path, nargs="+")
    p.add_argument("--map", type=Path, default=REFERENCE_MAP)
    p.add_argument("--json", action="store_true")

    p = sub.add_parser("sim", help="run WAREHOUSim, the discrete-event simulator")
    p.add_argument("--scenario", choices=SCENARIOS)
    p.add_argument("--map", type=Path)
    p.add_argument("--orders", type=Path, nargs="+")
    p.add_argument("--vehicles", type=int)
    _strategies(p)
    p.add_argument("--json", action="store_true")
    p.add_argument("--log", type=Path, help="write the run's event log (JSON lines)")
    p.add_argument("--stream", type=float, help="lifelong: random orders, ORDERS_PER_HOUR")
    p.add_argument("--arrivals", type=Path, help="lifelong: JSON list of {at, order}")
    p.add_argument("--horizon", type=float, help="lifelong: simulated SECONDS to run")
    p.add_argument("--warmup", type=float, default=0.0, help="lifelong: SECONDS not measured")
    _lanes(p, settled=True)

    p = sub.add_parser("serve", help="run the supervisor service (REST + TCP)")
    p.add_argument("--map", type=Path, default=REFERENCE_MAP)
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--http-port", type=int, default=8000)
    p.add_argument("--tcp-port", type=int, default=7000)
    p.add_argument("--db", type=Path, default=Path("loadmaster.db"))
    p.add_argument(
        "--speed", type=float, help="simulated seconds per wall second (settings: live.speed, 1)"
    )
    _strategies(p)
    p.add_argument("--vehicle-token", help="shared secret vehicles must present (default: off)")
    p.add_argument(
        "--vehicle-token-file",
        type=Path,
        help="file with one token for every vehicle, or `vehicle_id token` lines",
    )
    p.add_argument(
        "--api-token",
        help="bearer token for write endpoints (default: $LOADMASTER_API_TOKEN; needed unless "
        "--host is a loopback address)",
    )
    p.add_argument("--api-token-file", type=Path, help="file whose first line is the api token")
    p.add_argument(
        "--read-token", help="bearer token for reading the API (default: $LOADMASTER_READ_TOKEN)"
    )
    p.add_argument("--read-token-file", type=Path, help="file whose first line is the read token")
    p.add_argument(
        "--insecure-no-auth",
        action="store_true",
        help="serve a non-loopback --host without an api token (anyone may post and delete)",
    )
    p.add_argument("--log", type=Path, help="write the run's event log (JSON lines)")
    p.add_argument(
        "--mqtt", metavar="HOST:PORT", help="an MQTT broker where VDA 5050 vehicles join too"
    )
    p.add_argument("--vda-interface", default="uagv", help="VDA 5050 topic prefix")
    p.add_argument("--map-id", help="the mapId in VDA 5050 messages (default: the map's stem)")
    _lanes(p, settled=True)

    p = sub.add_parser("agent", help="run one vehicle agent driving a pymunk AGV")
    p.add_argument("--id", required=True)
    p.add_argument("--supervisor", default="127.0.0.1:7000", help="HOST:PORT")
    p.add_argument("--map", type=Path, default=REFERENCE_MAP)
    p.add_argument("--dock", required=True)
    p.add_argument("--token")
    p.add_argument("--state", type=Path, help="keep pose and load here across restarts")
    p.add_argument("--pose-log", type=Path, help="append every physics POSE (JSON lines)")
    p.add_argument("--verbose", action="store_true", help="log every command and report")
    p.add_argument(
        "--turns",
        choices=("arc", "spot"),
        default="arc",
        help="junction bends: driven as arcs, or a stop and a spot turn (the supervisor's"
        " timing.turns)",
    )
    p.add_argument(
        "--protocol",
        choices=("goto", "vda5050"),
        default="goto",
        help="goto: our line protocol over TCP (--supervisor); vda5050: MQTT (--mqtt)",
    )
    p.add_argument("--mqtt", metavar="HOST:PORT", help="vda5050: the MQTT broker")
    p.add_argument(
        "--speed", type=float, default=1.0, help="vda5050: simulated seconds per wall second"
    )
    p.add_argument("--manufacturer", default="loadmaster", help="vda5050: topic level")
    p.add_argument("--vda-interface", default="uagv", help="vda5050: topic prefix")
    p.add_argument("--map-id", help="vda5050: the mapId in messages (default: the map's stem)")

    p = sub.add_parser("demo", help="supervisor + four agents + the S1 orders, on loopback")
    p.add_argument("--scenario", choices=SCENARIOS, default="s1")
    p.add_argument("--speed", type=float, default=10.0)
    p.add_argument("--http-port", type=int, default=8000)
    p.add_argument("--tcp-port", type=int, default=7000)
    p.add_argument("--no-browser", action="store_true")
    p.add_argument("--exit-when-done", action="store_true")
    p.add_argument(
        "--vehicles",
        choices=("goto", "vda5050", "mixed"),
        default="goto",
        help="goto: agents over TCP; vda5050: agents over MQTT through a mosquitto of its own;"
        " mixed: every second agent over MQTT, sharing the lanes",
    )

    p = sub.add_parser("replay", help="serve the web view replaying a run log")
    p.add_argument("log", type=Path)
    p.add_argument("--http-port", type=int, default=8000)
    p.add_argument("--no-browser", action="store_true")

    p = sub.add_parser("report", help="write an HTML report with plots for one or more run logs")
    p.add_argument("logs", type=Path, nargs="+")
    p.add_argument("--out", type=Path, required=True)
    return parser


def _lanes(parser: argparse.ArgumentParser, settled: bool = False) -> None:
    """`--lanes`; where the settings tree decides (`settled`), unset means the tree's value."""
    parser.add_argument(
        "--lanes",
        type=LaneLayout,
        choices=list(LaneLayout),
        default=None if settled else LaneLayout.ONE_WAY,
        help=LANES_HELP + (" (settings: layout.lanes)" if settled else ""),
    )


def _strategies(parser: argparse.ArgumentParser) -> None:
    """The options a settings tree may also give: unset, the tree's value stands. `--settings`
    and `--preset` are repeated here (suppressed unless given) so they may follow the
    subcommand."""
    parser.add_argument("--settings", type=Path, default=argparse.SUPPRESS, help=SETTINGS_HELP)
    parser.add_argument("--preset", default=argparse.SUPPRESS, help=PRESET_HELP)
    parser.add_argument("--planner", help="assignment strategy (settings: supervisor.planner)")
    parser.add_argument("--policy", help="safety policy (settings: supervisor.policy)")
    parser.add_argument("--seed", type=int, help="planner seed (settings: supervisor.seed)")
    parser.add_argument(
        "--pipeline-depth",
        type=_depth,
        help="how many stop groups ahead pallets may be fetched; 0: the paper's strict groups"
        " (settings: supervisor.pipeline_depth)",
    )


def _depth(text: str) -> int:
    try:
        depth = int(text)
    except ValueError:
        depth = -1
    if depth < 0:
        raise argparse.ArgumentTypeError(f"need a whole number >= 0, got {text!r}")
    return depth


def settings_from_args(args: argparse.Namespace) -> Settings:
    """The tree `sim` or `serve` runs: the preset, the file over it, the flags over both.

    Imported here, not at the top, so `loadmaster map` does not load the planners."""
    from server.core.settings import preset_settings
    from server.core.settings_file import settings_from_toml

    if args.settings is not None:
        try:
            text = args.settings.read_text(encoding="utf-8")
        except OSError as error:
            raise InputError(str(args.settings), f"cannot read it: {error.strerror}") from None
        except UnicodeDecodeError:
            raise InputError(str(args.settings), "cannot read it: not UTF-8 text") from None
        settings = settings_from_toml(text, str(args.settings), args.preset)
    else:
        settings = preset_settings(args.preset or "default")
    return settings.overridden(
        planner=args.planner,
        policy=args.policy,
        seed=args.seed,
        pipeline_depth=args.pipeline_depth,
        lanes=args.lanes,
        speed=getattr(args, "speed", None),
    )


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    module = importlib.import_module(_COMMANDS[args.command])
    try:
        if args.command in _SETTLED:
            args.tree = settings_from_args(args)
        return int(module.run(args))
    except InputError as error:
        print(f"loadmaster {args.command}: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
