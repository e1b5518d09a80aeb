"""Strategies by name: construction, parameters to record, clear errors."""

from __future__ import annotations

import pytest

from server.core.planning import (
    DEFAULT_PLANNER,
    PLANNER_NAMES,
    PRESET_NAMES,
    MunkresSAPlanner,
    make_planner,
    planner_parameters,
    preset,
)


def test_all_five_strategies_are_available_by_name_with_munkres_sa_default():
    assert set(PLANNER_NAMES) == {"munkres_sa", "munkres", "greedy", "cyclic", "most_requested"}
    assert DEFAULT_PLANNER == "munkres_sa"
    for name in PLANNER_NAMES:
        assert make_planner(name).name == name


def test_unknown_strategy_is_a_value_error_listing_the_names():
    with pytest.raises(ValueError, match="hungarian") as err:
        make_planner("hungarian")
    for name in PLANNER_NAMES:
        assert name in str(err.value)


def test_unknown_parameter_is_a_value_error_naming_it_and_the_accepted_ones():
    with pytest.raises(ValueError, match="temperature") as err:
        make_planner("munkres_sa", temperature=3)
    assert "alpha" in str(err.value)
    with pytest.raises(ValueError, match="T"):
        make_planner("greedy", T=1.0)


def test_parameters_of_annealing_are_recorded_with_seed():
    planner = make_planner("munkres_sa", seed=42, alpha=0.5)
    assert isinstance(planner, MunkresSAPlanner)
    recorded = planner_parameters(planner)
    assert recorded["name"] == "munkres_sa" and recorded["seed"] == 42
    assert recorded["alpha"] == 0.5
    assert set(recorded) == {
        "name", "seed", "T", "alpha", "I_max", "moves_per_step", "overlap_weight", "min_vehicles",
        "station_queue_m",
    }  # fmt: skip


def test_the_paper_preset_reproduces_the_papers_annealing_parameters():
    assert "paper" in PRESET_NAMES
    name, params = preset("paper")
    planner = make_planner(name, seed=3, **params)
    recorded = planner_parameters(planner)
    assert (recorded["T"], recorded["alpha"], recorded["I_max"]) == (5800.0, 0.6, 10)
    assert recorded["overlap_weight"] == 1.0 and recorded["min_vehicles"] == 0
    assert recorded["station_queue_m"] == 0.0  # the paper's planner knows only distances


def test_unknown_preset_is_a_value_error_listing_the_presets():
    with pytest.raises(ValueError, match="paper"):
        preset("fastest")
