"""missionctl batch: seeded trials give the same table wherever they run; the statistics are right on known counts."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from missionctl.batch import Comparison, Table, failure_cause, run_batch, run_seed, wilson
from missionctl.cli import main

# short trials: a normal fax run ends in 180-250 s, so 300 s still shows deliveries and returns home
SHORT = "duration=300"
RUNS = 3


def rows(successes: int, failures: int) -> tuple[dict, ...]:
    won = [{"seed": i, "outcome": "delivered", "sim_time": 200.0, "pose_error": 0.1} for i in range(successes)]
    lost = [{"seed": -i - 1, "outcome": "timeout", "sim_time": 600.0, "pose_error": 0.8} for i in range(failures)]
    return tuple(won + lost)


@pytest.mark.parametrize("successes, n, lo, hi", [
    # Newcombe (1998), "Two-sided confidence intervals for the single proportion", Table I, method 3 (Wilson)
    (81, 263, 0.2553, 0.3662),
    (15, 148, 0.0624, 0.1605),
    (0, 20, 0.0, 0.1611),
    (1, 29, 0.0061, 0.1718),
    # the paper's 7 of 10
    (7, 10, 0.3968, 0.8922),
])
def test_wilson_interval_on_known_counts(successes, n, lo, hi):
    got = wilson(successes, n)
    assert got == pytest.approx((lo, hi), abs=5e-5)


def test_comparison_calls_30_percent_against_2_percent_significant_and_7_against_6_of_10_not():
    lost = Comparison(Table("a", 0, rows(140, 60)), Table("b", 0, rows(196, 4)))
    assert lost.difference == pytest.approx(0.28)
    assert lost.significant and lost.p_value < 1e-6
    close = Comparison(Table("a", 0, rows(7, 3)), Table("b", 0, rows(6, 4)))
    assert not close.significant and close.p_value > 0.5


def test_a_timeout_lost_at_a_door_is_a_dead_reckoning_failure_and_home_in_the_wrong_place_too():
    assert failure_cause({"outcome": "timeout", "pose_error": 0.6}) == "dead reckoning"
    assert failure_cause({"outcome": "timeout", "pose_error": 0.05}) == "timeout"
    wrong_home = {"seed": 1, "outcome": "returned_home", "sim_time": 300.0, "pose_error": 2.5}
    table = Table("t", 0, (wrong_home,) + rows(1, 0))
    assert table.successes == 1 and table.failures == {"dead reckoning": 1}


def test_run_seeds_depend_on_the_batch_seed_and_the_run_alone():
    assert [run_seed(2004, i) for i in range(5)] == [run_seed(2004, i) for i in range(5)]
    assert len({run_seed(2004, i) for i in range(100)}) == 100
    assert run_seed(2004, 0) != run_seed(2005, 0)


@pytest.fixture(scope="module")
def in_process() -> Table:
    return run_batch("fax_trials", RUNS, 2004, workers=1, overrides=SHORT)


def test_two_worker_processes_give_the_same_table_as_one(in_process):
    two = run_batch("fax_trials", RUNS, 2004, workers=2, overrides=SHORT)
    assert two.rows == in_process.rows
    assert two.json() == in_process.json()


def test_a_dask_cluster_gives_the_same_table_as_local_runs(in_process):
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, processes=False, protocol="tcp://", host="127.0.0.1",
                      dashboard_address=None) as cluster:
        on_dask = run_batch("fax_trials", RUNS, 2004, dask=cluster.scheduler_address, overrides=SHORT)
    assert on_dask.rows == in_process.rows


def test_batch_json_is_the_documented_table(in_process):
    result = CliRunner().invoke(main, ["batch", "--scenario", "fax_trials", "--runs", str(RUNS), "--seed", "2004",
                                       "--workers", "1", "--json", "--compare", SHORT, SHORT])
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert out["difference"] == 0.0 and out["significant"] is False
    table = out["a"]
    assert {"runs", "outcomes", "success_rate", "ci95", "per_run"} <= set(table)
    assert table["runs"] == RUNS and sum(table["outcomes"].values()) == RUNS
    assert table["per_run"] == [dict(r) for r in in_process.rows]
    assert table["ci95"][0] <= table["success_rate"] <= table["ci95"][1]


def test_batch_prints_the_papers_kind_of_table(in_process):
    result = CliRunner().invoke(main, ["batch", "--scenario", "fax_trials", "--runs", "1", "--seed", "2004",
                                       "--workers", "1"])
    assert result.exit_code == 0, result.output
    for text in ("success: delivered", "success: returned_home", "success rate", "95 % Wilson interval"):
        assert text in result.output


def test_a_bad_variant_is_bad_input_not_a_traceback():
    result = CliRunner().invoke(main, ["batch", "--scenario", "fax_trials", "--runs", "2",
                                       "--compare", "localisation=map", "localization=none"])
    assert result.exit_code == 1
    assert "localization" in result.output
