"""One settings tree for every way of running the fleet: WAREHOUSim, lifelong runs and the
live service all derive their configuration from a `Settings`, and every result records it.

The tree holds values only (no I/O): `warehousim.runner.sim_config` and
`server.runtime.service_settings` turn it into the simulator's and the service's
configurations, `server.core.settings_file` reads it from TOML. Sections:
- `supervisor`: the core's strategies and rules (`SupervisorConfig`), shared by sim and live;
- `vehicle`, `timing`: the AGV (paper Table I) and what it takes besides driving;
- `layout`: how the map's lanes are driven (`--lanes`);
- `sim`: WAREHOUSim's sampling periods and limits; `lifelong`: its random order stream;
- `live`: the service's clock speed, liveness and housekeeping periods.

Secrets (tokens), addresses (ports, brokers, VDA 5050 topic prefix and map id) and which
vehicle adapters run are deployment, not settings: they stay flags, so a recorded tree never
carries a token.

Presets name whole trees: `default` is what every command runs without options; `paper` keeps
the paper's choices so its Table III can be reproduced (see `PRESETS`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any, get_type_hints

from server.core.config import SupervisorConfig
from server.core.planning import preset as planner_preset
from warehouse.agv import AGV, AgvSpec, Turns, VehicleTiming
from warehouse.errors import InputError
from warehouse.oneway import LaneLayout


@dataclass(frozen=True)
class SimSettings:
    """WAREHOUSim's own periods and limits, in simulated seconds (`SimConfig.sim`)."""

    sample_dt: float = 0.2  # footprint checker and pose log period
    follow_dt: float = 0.25  # how often a follower looks again at a leader that is moving
    pose_log_dt: float = 0.5
    max_time_s: float = 4 * 3600.0
    stall_s: float = 1200.0  # no delivery and no lane cleared for this long: a deadlock


@dataclass(frozen=True)
class LifelongSettings:
    """What a random order of a lifelong stream looks like (`warehousim.arrivals.random_stream`
    draws them): stops and pallets per stop drawn uniformly in these inclusive ranges."""

    stops: tuple[int, int] = (1, 3)
    pallets_per_stop: tuple[int, int] = (1, 3)


@dataclass(frozen=True)
class LiveSettings:
    """The live service's clock and periods (`server.runtime.ServiceSettings.live`; the rest
    of that is deployment)."""

    speed: float = 1.0  # simulated seconds per wall second
    lost_after_s: float = 5.0  # wall seconds of silence before VehicleLost
    ping_after_s: float = 2.0
    pose_stream_hz: float = 10.0
    stall_s: float = 1200.0  # simulated seconds without progress that count as a deadlock
    housekeeping_s: float = 0.25
    recovery_grace_s: float = 15.0  # wall seconds a restarted service waits for its vehicles
    stop_on_overlap: bool = True  # halt the whole fleet when two reported footprints overlap


@dataclass(frozen=True)
class LayoutSettings:
    lanes: LaneLayout = LaneLayout.ONE_WAY


@dataclass(frozen=True)
class Settings:
    preset: str = "default"  # the named tree this one started from (recorded, not applied)
    supervisor: SupervisorConfig = field(default_factory=SupervisorConfig)
    vehicle: AgvSpec = AGV
    timing: VehicleTiming = field(default_factory=VehicleTiming)
    layout: LayoutSettings = field(default_factory=LayoutSettings)
    sim: SimSettings = field(default_factory=SimSettings)
    lifelong: LifelongSettings = field(default_factory=LifelongSettings)
    live: LiveSettings = field(default_factory=LiveSettings)

    def overridden(
        self,
        *,
        planner: str | None = None,
        policy: str | None = None,
        seed: int | None = None,
        pipeline_depth: int | None = None,
        lanes: LaneLayout | None = None,
        speed: float | None = None,
    ) -> Settings:
        """This tree with the options a command line gave (None: keep the tree's value).

        A different planner drops the tree's planner parameters, which belong to the old one.
        """
        supervisor = self.supervisor
        if planner is not None and planner != supervisor.planner:
            supervisor = replace(supervisor, planner=planner, planner_params={})
        if policy is not None:
            supervisor = replace(supervisor, policy=policy)
        if seed is not None:
            supervisor = replace(supervisor, seed=seed)
        if pipeline_depth is not None:
            supervisor = replace(supervisor, pipeline_depth=pipeline_depth)
        layout = self.layout if lanes is None else replace(self.layout, lanes=lanes)
        live = self.live if speed is None else replace(self.live, speed=speed)
        return replace(self, supervisor=supervisor, layout=layout, live=live)

    def recorded(self) -> dict[str, Any]:
        """The whole tree as JSON-ready values, for results and run-log headers."""
        data = asdict(self)
        data["layout"]["lanes"] = str(self.layout.lanes)
        for name in ("stops", "pallets_per_stop"):
            data["lifelong"][name] = list(data["lifelong"][name])
        return data


SECTIONS: dict[str, type] = {
    name: hint for name, hint in get_type_hints(Settings).items() if name != "preset"
}
"""Section name -> its dataclass, in the order a TOML file lists them."""


def _strict_stop_groups(config: SupervisorConfig) -> SupervisorConfig:
    """The paper's mission book: a stop group's pallets are fetched only once the group before
    is delivered (`pipeline_depth` 0, where the core has pipelined loading)."""
    strict: dict[str, Any] = {"pipeline_depth": 0}  # a mapping: typed before and after the field
    if any(f.name in strict for f in fields(config)):
        return replace(config, **strict)
    return config


PAPER_LOAD_S = 16.0
"""Lift and drop time of the paper preset: of 10-20 s, the one whose S1-S3 makespans (mean over
the planner seeds 0-4) come nearest the paper's WHSim figures, 1.05 / 0.93 / 1.06 of them
(`python -m bench.paper_fit`; our default 10 s gives 0.94 / 0.88 / 0.88)."""

_PAPER_PLANNER, _PAPER_PLANNER_PARAMS = planner_preset("paper")
PAPER = Settings(
    preset="paper",
    supervisor=_strict_stop_groups(
        SupervisorConfig(planner=_PAPER_PLANNER, planner_params=_PAPER_PLANNER_PARAMS)
    ),
    layout=LayoutSettings(lanes=LaneLayout.TWO_WAY),
    timing=VehicleTiming(turns=Turns.SPOT, lift_s=PAPER_LOAD_S, drop_s=PAPER_LOAD_S),
)
"""The paper's choices: Munkres + simulated annealing with its T = 5800, alpha = 0.6,
I_max = 10 and full overlap weight (section V-B), the modified Banker's policy, strict stop
groups, every lane driven both ways as built (its graph is undirected), the Table I AGV
stopping to turn on the spot at every sharp bend. The paper does not give the lift and drop
times: PAPER_LOAD_S is fitted to its Table III (`bench.paper_fit`). Acceleration and turn
rate, not given either, keep our defaults."""

SPOT = Settings(preset="spot", timing=VehicleTiming(turns=Turns.SPOT))
"""Today's choices with the vehicles stopping to turn on the spot at every junction bend over
45 degrees instead of driving it as an arc (`warehouse.arc_turn`): for AGVs that cannot drive
arcs, and to weigh what the arcs earn (`bench.turns`). Give such agents `--turns spot`."""

PRESETS: dict[str, Settings] = {"default": Settings(), "paper": PAPER, "spot": SPOT}
PRESET_NAMES: tuple[str, ...] = tuple(PRESETS)


def preset_settings(name: str, where: str = "--preset") -> Settings:
    """The tree called `name`; an InputError at `where` listing the presets if there is none."""
    if name not in PRESETS:
        raise InputError(where, f"unknown preset {name!r}; choose one of {', '.join(PRESET_NAMES)}")
    return PRESETS[name]
