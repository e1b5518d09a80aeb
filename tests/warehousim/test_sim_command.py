"""`loadmaster sim` as a user runs it: the paper's scenarios, JSON keys, exit statuses."""

import json

import pytest

from loadmaster.cli import main

SIM_KEYS = {
    "map", "orders", "vehicles", "planner", "policy", "seed", "distance_m", "makespan_s",
    "pallets_delivered", "pallets_ordered", "idle_pct", "waiting_pct", "collisions", "deadlock",
    "order_violations", "lower_bound_s", "decisions", "moves_held", "wall_s",
}  # fmt: skip


@pytest.mark.parametrize("scenario", ["s1", "s2", "s3"])
def test_paper_scenarios_deliver_twelve_pallets_in_order_without_collision(scenario, capsys):
    assert main(["sim", "--scenario", scenario, "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result.keys() >= SIM_KEYS
    assert result["pallets_delivered"] == result["pallets_ordered"] == 12
    assert result["collisions"] == 0 and result["order_violations"] == 0
    assert result["deadlock"] is False
    assert result["makespan_s"] >= result["lower_bound_s"] > 0
    assert result["planner"] == "munkres_sa" and result["policy"] == "modified_bankers"


def test_table_output_names_the_run_and_its_status(capsys):
    assert main(["sim", "--scenario", "s1"]) == 0
    out = capsys.readouterr().out
    assert "distance" in out and "waiting" in out
    assert "s1" in out and " ok" in out


def test_a_run_without_deadlock_avoidance_that_deadlocks_exits_1(capsys):
    assert main(["sim", "--scenario", "s2", "--policy", "mutex", "--json"]) == 1
    result = json.loads(capsys.readouterr().out)
    assert result["deadlock"] is True
    assert result["pallets_delivered"] < 12


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["sim", "--scenario", "s1", "--policy", "nope"], "unknown policy"),
        (["sim", "--scenario", "s1", "--planner", "nope"], "unknown planner"),
        (["sim", "--scenario", "s1", "--vehicles", "99"], "99 vehicles"),
        (["sim", "--map", "no/such.mif", "--orders", "x.xml"], "no/such.mif"),
        (["sim"], "give --scenario"),
    ],
)
def test_bad_input_is_one_line_and_exit_status_2(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert err.count("loadmaster sim:") == 1


def test_scenario_orders_come_from_the_installed_package_not_the_working_directory(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    assert main(["sim", "--scenario", "s1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["pallets_delivered"] == 12


def test_a_bad_order_file_is_named_with_its_line(tmp_path, capsys):
    order = tmp_path / "bad.xml"
    order.write_text(
        '<truck-order truck="Truck-9">\n<stop><pallet type="A"/></stop>\n</truck-order>\n'
    )
    assert main(["sim", "--scenario", "s1", "--orders", str(order)]) == 2
    assert f"{order}:1: unknown truck 'Truck-9'" in capsys.readouterr().err


def test_log_file_has_a_header_records_and_the_result(tmp_path, capsys):
    log = tmp_path / "run.jsonl"
    assert main(["sim", "--scenario", "s1", "--log", str(log), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    assert lines[0]["header"] == "loadmaster-run" and lines[0]["source"] == "warehousim"
    assert lines[-1]["result"]["makespan_s"] == result["makespan_s"]
