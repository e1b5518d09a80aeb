"""Strategies by name: construction, parameters to record, clear errors."""

from __future__ import annotations

import pytest

from server.core.planning import (
    DEFAULT_PLANNER,
    PLANNER_NAMES,
    MunkresSAPlanner,
    make_planner,
    planner_parameters,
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
    assert planner_parameters(planner) == {
        "name": "munkres_sa",
        "seed": 42,
        "T": 5800.0,
        "alpha": 0.5,
        "I_max": 10,
        "moves_per_step": 50,
    }


def test_parameters_of_a_deterministic_strategy_are_just_its_name():
    assert planner_parameters(make_planner("cyclic", seed=5)) == {"name": "cyclic"}


def test_each_call_makes_a_new_planner():
    assert make_planner("cyclic") is not make_planner("cyclic")
