"""The settings tree: presets, command-line overrides, and TOML files with errors naming the key."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from server.core.config import SupervisorConfig
from server.core.planning import preset as planner_preset
from server.core.settings import PAPER, PRESETS, SECTIONS, Settings, preset_settings
from server.core.settings_file import settings_from_mapping, settings_from_toml
from warehouse.agv import AGV, Turns, VehicleTiming
from warehouse.errors import InputError
from warehouse.oneway import LaneLayout

EXAMPLE = """
preset = "paper"

[supervisor]
policy = "bankers"
seed = 7
k_routes = 2

[supervisor.planner_params]
T = 10.0
alpha = 0.9

[vehicle]
max_accel_m_s2 = 0.5

[timing]
lift_s = 4
drop_s = 0

[layout]
lanes = "one-way"

[sim]
stall_s = 600.0

[lifelong]
stops = [2, 2]

[live]
speed = 10.0
stop_on_overlap = false
"""


def test_the_default_preset_is_what_every_part_defaults_to() -> None:
    default = preset_settings("default")
    assert default == Settings()
    assert default.supervisor == SupervisorConfig()
    assert default.vehicle == AGV and default.timing == VehicleTiming()
    assert default.layout.lanes is LaneLayout.ONE_WAY


def test_vehicles_drive_junction_bends_as_arcs_unless_the_spot_preset_stops_them() -> None:
    assert preset_settings("default").timing.turns is Turns.ARC
    spot = preset_settings("spot")
    assert spot.timing == replace(VehicleTiming(), turns=Turns.SPOT)
    assert replace(spot, preset="default", timing=VehicleTiming()) == Settings()  # nothing else


def test_the_paper_preset_keeps_the_papers_planner_and_undirected_lanes() -> None:
    planner, params = planner_preset("paper")
    assert PAPER.supervisor.planner == planner and PAPER.supervisor.planner_params == params
    assert PAPER.supervisor.policy == "modified_bankers"
    assert PAPER.layout.lanes is LaneLayout.TWO_WAY
    assert PAPER.vehicle == AGV  # the paper's Table I AGV is ours
    assert PAPER.timing.turns is Turns.SPOT  # its vehicles stop to turn
    if hasattr(PAPER.supervisor, "pipeline_depth"):
        assert PAPER.supervisor.pipeline_depth == 0


def test_an_unknown_preset_lists_the_known_ones() -> None:
    with pytest.raises(InputError, match="--preset: unknown preset 'fast'; choose one of default"):
        preset_settings("fast")


def test_a_file_changes_only_the_keys_it_names_on_top_of_its_preset() -> None:
    settings = settings_from_toml(EXAMPLE, "site.toml")
    assert settings.preset == "paper"
    assert settings.supervisor.policy == "bankers" and settings.supervisor.seed == 7
    assert settings.supervisor.planner == "munkres_sa"
    assert settings.supervisor.planner_params == {"T": 10.0, "alpha": 0.9}
    assert settings.supervisor.pallet_respawn_s == PAPER.supervisor.pallet_respawn_s
    assert settings.vehicle.max_accel_m_s2 == 0.5
    assert settings.vehicle.length_m == AGV.length_m
    assert settings.timing == VehicleTiming(
        turn_rate_rad_s=1.5, lift_s=4.0, drop_s=0.0, turns=Turns.SPOT
    )
    assert isinstance(settings.timing.lift_s, float)
    assert settings.layout.lanes is LaneLayout.ONE_WAY
    assert settings.sim.stall_s == 600.0 and settings.lifelong.stops == (2, 2)
    assert settings.live.speed == 10.0 and settings.live.stop_on_overlap is False


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_a_recorded_tree_read_back_is_the_same_tree(name: str) -> None:
    tree = PRESETS[name]
    recorded = json.loads(json.dumps(tree.recorded()))
    assert settings_from_mapping(recorded, "result.json") == tree
    assert set(recorded) == {"preset", *SECTIONS}


def test_an_empty_file_is_the_default_tree_and_the_command_line_preset_applies() -> None:
    assert settings_from_toml("", "empty.toml") == Settings()
    assert settings_from_toml("", "empty.toml", "paper") == PAPER


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[vehicle]\nmax_speed = 3.0", "site.toml: vehicle.max_speed: unknown key; known keys:"),
        ("[vehicles]\nlength_m = 1.0", "site.toml: vehicles: unknown section; known: preset,"),
        ("vehicle = 3", "site.toml: vehicle: expected a table"),
        ('[sim]\nstall_s = "600"', "site.toml: sim.stall_s: expected a number, got '600'"),
        ("[supervisor]\nk_routes = 2.5", "site.toml: supervisor.k_routes: expected a whole number"),
        ("[supervisor]\nseed = true", "site.toml: supervisor.seed: expected a whole number"),
        ("[live]\nspeed = 0", "site.toml: live.speed: must be finite and greater than 0"),
        ("[timing]\nlift_s = -1", "site.toml: timing.lift_s: must be finite and at least 0"),
        ("[sim]\nmax_time_s = inf", "site.toml: sim.max_time_s: must be finite"),
        ('[live]\nstop_on_overlap = "yes"', "site.toml: live.stop_on_overlap: expected true or"),
        ('[layout]\nlanes = "both"', "site.toml: layout.lanes: expected one of two-way, one-way"),
        ("[lifelong]\nstops = [3, 1]", "site.toml: lifelong.stops: expected \\[low, high\\]"),
        ('[supervisor]\nplanner = "best"', "site.toml: supervisor.planner: unknown planner 'best'"),
        ('[supervisor]\npolicy = "luck"', "site.toml: supervisor.policy: unknown policy 'luck'"),
        (
            "[supervisor.planner_params]\nTemp = 3.0",
            "site.toml: supervisor.planner_params: assignment strategy 'munkres_sa' has no "
            "parameter Temp",
        ),
        ("preset = 3", "site.toml: preset: expected a string"),
        ('preset = "fast"', "site.toml: preset: unknown preset 'fast'"),
        ("[sim\n", "site.toml: not valid TOML"),
    ],
)
def test_a_bad_file_is_an_input_error_naming_the_key(text: str, message: str) -> None:
    with pytest.raises(InputError, match=message):
        settings_from_toml(text, "site.toml")


def test_a_file_and_the_command_line_naming_different_presets_is_an_error() -> None:
    with pytest.raises(InputError, match="preset: the file says 'paper', --preset says 'default'"):
        settings_from_toml('preset = "paper"', "site.toml", "default")


def test_another_planner_drops_the_parameters_of_the_one_before() -> None:
    from_file = settings_from_toml('[supervisor]\nplanner = "munkres"', "site.toml", "paper")
    assert from_file.supervisor.planner_params == {}
    from_flags = PAPER.overridden(planner="munkres")
    assert from_flags.supervisor == from_file.supervisor
    assert PAPER.overridden(planner="munkres_sa") == PAPER  # the same planner keeps them


def test_command_line_options_override_only_what_they_name() -> None:
    tree = PAPER.overridden(policy="bankers", seed=3, lanes=LaneLayout.ONE_WAY, speed=20.0)
    assert tree.supervisor.policy == "bankers" and tree.supervisor.seed == 3
    assert tree.supervisor.planner_params == PAPER.supervisor.planner_params
    assert tree.layout.lanes is LaneLayout.ONE_WAY and tree.live.speed == 20.0
    assert PAPER.overridden() == PAPER


def test_the_readmes_example_file_is_valid() -> None:
    readme = (Path(__file__).resolve().parents[3] / "README.md").read_text(encoding="utf-8")
    example = readme.split("```toml\n", 1)[1].split("```", 1)[0]
    settings = settings_from_toml(example, "README.md")
    assert settings.preset == "paper" and settings.layout.lanes is LaneLayout.ONE_WAY
    assert settings.supervisor.planner_params == {"T": 1.0, "alpha": 0.6}
