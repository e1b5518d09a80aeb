"""WAREHOUSim runs from the settings tree: its configuration derived, the tree recorded."""

from __future__ import annotations

from dataclasses import replace

from server.core.settings import PAPER, LifelongSettings, Settings
from warehouse.assets import REFERENCE_MAP
from warehouse.oneway import LaneLayout
from warehousim.engine import SimConfig
from warehousim.lifelong_run import run_lifelong
from warehousim.runner import run_scenario, sim_config


def test_the_default_tree_derives_the_simulators_default_configuration() -> None:
    assert sim_config(Settings()) == SimConfig()


def test_every_section_of_the_tree_reaches_the_simulator() -> None:
    tree = replace(
        PAPER,
        vehicle=replace(PAPER.vehicle, max_accel_m_s2=0.5),
        timing=replace(PAPER.timing, lift_s=3.0),
        sim=replace(PAPER.sim, stall_s=300.0),
    )
    config = sim_config(tree)
    assert config.supervisor == PAPER.supervisor
    assert config.agv.max_accel_m_s2 == 0.5 and config.timing.lift_s == 3.0
    assert config.sim.stall_s == 300.0


def test_a_paper_run_records_its_tree_and_drives_the_lanes_both_ways() -> None:
    result = run_scenario("s1", settings=PAPER)
    assert result["settings"] == PAPER.recorded()
    assert result["lanes"] == "two-way"
    assert result["parameters"]["planner"]["T"] == PAPER.supervisor.planner_params["T"]
    assert result["pallets_delivered"] == 12


def test_explicit_options_win_over_the_tree_and_are_recorded_in_it() -> None:
    result = run_scenario("s1", settings=PAPER, lanes=LaneLayout.ONE_WAY, planner="munkres")
    assert result["lanes"] == "one-way" and result["planner"] == "munkres"
    assert result["settings"]["layout"]["lanes"] == "one-way"
    assert result["settings"]["supervisor"]["planner_params"] == {}


def test_a_lifelong_stream_draws_its_orders_from_the_trees_mix() -> None:
    tree = replace(Settings(), lifelong=LifelongSettings(stops=(1, 1), pallets_per_stop=(2, 2)))
    result = run_lifelong(REFERENCE_MAP, 600, stream=6, settings=tree)
    assert result["arrivals"]["stops"] == (1, 1)  # the mix the stream was drawn with
    assert result["arrivals"]["pallets_per_stop"] == (2, 2)
    assert result["settings"]["lifelong"] == {"stops": [1, 1], "pallets_per_stop": [2, 2]}
