"""The paper preset's fitted lift and drop time: the preset uses it, and with it S1-S3 land
within +-10 % of the paper's Table III makespans (mean over the planner seeds)."""

from bench.paper_fit import fit_row, main, with_load_time
from server.core.settings import PAPER, PAPER_LOAD_S


def test_the_paper_preset_lifts_and_drops_in_the_fitted_time() -> None:
    assert (PAPER.timing.lift_s, PAPER.timing.drop_s) == (PAPER_LOAD_S, PAPER_LOAD_S)
    assert with_load_time(PAPER, 10.0).timing.lift_s == 10.0
    assert with_load_time(PAPER, 10.0).supervisor == PAPER.supervisor


def test_with_it_s1_to_s3_are_within_ten_percent_of_the_paper() -> None:
    row = fit_row(PAPER_LOAD_S)
    assert row["within_10pct"], row
    assert set(row["scenarios"]) == {"s1", "s2", "s3"}


def test_the_command_picks_the_time_nearest_the_paper(capsys) -> None:  # type: ignore[no-untyped-def]
    import json

    assert main(["--times", "10", str(PAPER_LOAD_S)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["best"] == PAPER_LOAD_S
    assert out["rows"][0]["within_10pct"] is False  # our default 10 s is too quick for it
