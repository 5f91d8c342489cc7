"""missionctl batch: seeded trials give the same table wherever they run; the statistics are right on known counts."""

from __future__ import annotations

import json
import math
import threading

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl import events as ev
from missionctl.batch import DEAD_RECKONING, Comparison, Table, judge, run_batch, run_seed, wilson
from missionctl.batch.tables import batch_table
from missionctl.cli import main
from missionctl.deliberative.generate import office_data
from missionctl.report.summary import RunSummary, Summary

# short trials: a normal fax run ends in 180-250 s, so 300 s still shows deliveries and returns home
SHORT = "duration=300"
RUNS = 3


def rows(successes: int, failures: int) -> tuple[dict, ...]:
    won = [{"seed": i, "outcome": "delivered", "success": True, "failure": None} for i in range(successes)]
    lost = [{"seed": -i - 1, "outcome": "timeout", "success": False, "failure": "timeout"} for i in range(failures)]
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


def summary_of(*events: ev.Event) -> RunSummary:
    """The summary a run with these events would have."""
    listener = Summary("t", 0)
    for e in events:
        listener(e)
    return listener.result


def arrive(t: float, goal, tolerance: float, belief, truth, state: str = "GiveUp") -> ev.Trigger:
    """The trigger of an AtGoal believed reached at ``belief``, the robot truly at ``truth``."""
    return ev.Trigger(t, name="AtGoal(home)", state=state, goals=(ev.Goal(tuple(goal), tolerance),),
                      belief=(*belief, 0.0), pose=(*truth, 0.0))


def end(t: float, outcome: str, belief=(0.0, 0.0), truth=(0.0, 0.0), goals=()) -> ev.End:
    where = {"goals": tuple(ev.Goal(g, tol) for g, tol in goals), "belief": (*belief, 0.0),
             "pose": (*truth, 0.0)} if goals else {}
    return ev.End(t, outcome=outcome, sim_time=t, ticks=int(10 * t), state="GoToFaxRoom",
                  pose_error=math.dist(belief, truth), **where)


def outcome(t: float, name: str) -> ev.Outcome:
    return ev.Outcome(t, name=name)


PAPER = ("delivered", "returned_home")


def test_home_believed_but_truly_elsewhere_is_a_dead_reckoning_failure_and_a_near_miss_is_not():
    home = (2.0, 2.0)
    lost = summary_of(arrive(300.0, home, 0.5, (2.45, 2.0), (3.5, 2.5)), outcome(300.0, "returned_home"),
                      end(300.0, "returned_home", (2.45, 2.0), (3.5, 2.5)))
    verdict = judge(lost, PAPER)
    assert verdict["success"] is False and verdict["failure"] == DEAD_RECKONING
    assert verdict["lost"]["distance"] == pytest.approx(1.58, abs=0.01) and verdict["lost"]["state"] == "GiveUp"
    # at the tolerance's edge, 0.15 m off: truly 0.6 m from home, but the belief's error is no dead reckoning
    edge = summary_of(arrive(300.0, home, 0.5, (2.45, 2.0), (2.6, 2.0)), outcome(300.0, "returned_home"),
                      end(300.0, "returned_home", (2.45, 2.0), (2.6, 2.0)))
    assert judge(edge, PAPER) == {"success": True, "failure": None, "lost": None}


def test_a_delivery_stands_though_the_robot_then_got_lost_on_the_way_home():
    s = summary_of(outcome(150.0, "delivered"), arrive(200.0, (2.0, 2.0), 0.5, (2.4, 2.0), (5.0, 2.0)),
                   end(200.0, "delivered", (2.4, 2.0), (5.0, 2.0)))
    assert judge(s, PAPER)["success"] is True


def test_a_timeout_is_dead_reckoning_when_the_robot_believed_a_false_arrival_or_could_no_longer_arrive():
    fax = (24.0, 8.0)
    announced_elsewhere = summary_of(arrive(100.0, fax, 1.0, (24.9, 8.0), (27.0, 8.5), "DeliverFax"),
                                     end(600.0, "timeout", (24.9, 8.0), (27.0, 8.5)))
    assert judge(announced_elsewhere, PAPER)["failure"] == DEAD_RECKONING
    off = summary_of(end(600.0, "timeout", (10.0, 5.0), (10.0, 5.8), goals=[(fax, 0.5)]))
    assert judge(off, PAPER)["failure"] == DEAD_RECKONING
    assert judge(off, PAPER)["lost"] == {"t": 600.0, "state": "GoToFaxRoom", "goal": [24.0, 8.0], "tolerance": 0.5,
                                         "distance": 14.172, "error": 0.8}
    stuck = summary_of(end(600.0, "timeout", (10.0, 5.0), (10.0, 5.3), goals=[(fax, 0.5)]))
    assert judge(stuck, PAPER) == {"success": False, "failure": "timeout", "lost": None}


def test_an_outcome_that_is_no_success_is_a_failure_by_its_name():
    s = summary_of(outcome(80.0, "gave_up"), end(90.0, "gave_up"))
    assert judge(s, PAPER) == {"success": False, "failure": "gave_up", "lost": None}


points = st.tuples(st.floats(-20, 20), st.floats(-20, 20))


@settings(max_examples=300, deadline=None)
@given(goal=points, tolerance=st.floats(0.1, 2.0), bearing=st.floats(0, 2 * math.pi), inside=st.floats(0, 1),
       truth=points)
def test_dead_reckoning_needs_both_a_true_miss_and_a_belief_off_by_more_than_the_tolerance(goal, tolerance, bearing,
                                                                                           inside, truth):
    r = inside * tolerance  # the belief is within the tolerance: the goal is believed reached
    belief = (goal[0] + r * math.cos(bearing), goal[1] + r * math.sin(bearing))
    belief, truth = tuple(round(v, 3) for v in belief), tuple(round(v, 3) for v in truth)
    s = summary_of(arrive(50.0, goal, tolerance, belief, truth), outcome(50.0, "returned_home"),
                   end(50.0, "returned_home", belief, truth))
    verdict = judge(s, PAPER)
    truly, error = math.dist(truth, goal), math.dist(truth, belief)
    if truly <= tolerance - 2e-3 or error <= tolerance - 2e-3:
        assert verdict["success"]  # truly there, or off by less than the goal asks: never lost
    if truly > 2 * tolerance + 2e-3:
        assert verdict["failure"] == DEAD_RECKONING  # outside by more than the goal's whole tolerance: always lost


def test_run_seeds_depend_on_the_batch_seed_and_the_run_alone():
    assert [run_seed(2004, i) for i in range(5)] == [run_seed(2004, i) for i in range(5)]
    assert len({run_seed(2004, i) for i in range(100)}) == 100
    assert run_seed(2004, 0) != run_seed(2005, 0)


@pytest.fixture(scope="module")
def in_process() -> Table:
    return run_batch("fax_trials", RUNS, 2004, workers=1, overrides=SHORT)


def test_two_worker_processes_give_the_same_table_as_one(in_process):
    two = run_batch("fax_trials", 2, 2004, workers=2, overrides=SHORT)  # a run each, at once
    assert two.rows == in_process.rows[:2]
    assert two.json()["per_run"] == in_process.json()["per_run"][:2]


def test_runs_on_threads_of_one_worker_each_plan_on_their_own_map():
    """A Dask worker runs tasks on threads at once; GEOS's prepared geometries (a map's, a planner's) are not
    thread-safe, and two runs planning on one map crashed the worker. Each thread prepares its own."""
    from missionctl.batch import _prepared

    here = _prepared("fax_trials", SHORT)
    assert _prepared("fax_trials", SHORT) is here  # once per thread, not per run
    there: list[object] = []
    thread = threading.Thread(target=lambda: there.append(_prepared("fax_trials", SHORT)))
    thread.start()
    thread.join()
    assert there and there[0][0].floor_map is not here[0].floor_map


def test_a_dask_cluster_gives_the_same_table_as_local_runs(in_process):
    from distributed import LocalCluster

    # one worker of two threads: runs plan at once, in one process
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp://", host="127.0.0.1",
                      dashboard_address=None) as cluster:
        on_dask = run_batch("fax_trials", RUNS, 2004, dask=cluster.scheduler_address, overrides=SHORT)
    assert on_dask.rows == in_process.rows


def test_batch_json_is_the_documented_table(in_process):
    # run i's seed depends on the batch seed and i alone, so the first run is the in-process batch's first
    result = CliRunner().invoke(main, ["batch", "--scenario", "fax_trials", "--runs", "1", "--seed", "2004",
                                       "--workers", "1", "--json", "--compare", SHORT, SHORT])
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    assert out["difference"] == 0.0 and out["significant"] is False
    table = out["a"]
    assert {"runs", "outcomes", "success_rate", "ci95", "per_run"} <= set(table)
    assert table["runs"] == 1 and sum(table["outcomes"].values()) == 1
    assert table["per_run"] == [dict(r) for r in in_process.rows[:1]] == out["b"]["per_run"]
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


def test_both_variants_are_checked_before_any_run_and_their_errors_say_which(monkeypatch):
    import missionctl.batch as batch

    ran, execute = [], batch._execute
    monkeypatch.setattr(batch, "_execute", lambda *a: ran.append(a) or execute(*a))  # each batch, recorded
    result = CliRunner().invoke(main, ["batch", "--scenario", "fax_trials", "--runs", "2", "--workers", "1",
                                       "--compare", "duration=10 Min", "duraton=5"])
    assert result.exit_code == 1 and not ran, result.output
    assert result.output.startswith(
        "override A:1:10: error: duration: unknown unit 'Min' (a duration's units: ms, s, min, h); "
        "did you mean 'min'?\n    duration=10 Min\n")
    assert "override B:1:1: error: unknown key 'duraton' in the scenario\n    duraton=5\n    ^^^^^^^\n" \
        "    did you mean 'duration'?" in result.output
    assert result.output.rstrip().endswith("2 errors")


@pytest.mark.parametrize("args, message", [
    (["--compare", "duration=10", "seed=1"],
     "error: --compare duration=10: KEY=VALUE overrides a scenario's settings; give that scenario with --scenario"),
    (["--scenario", "fax_trials", "--compare", "duration", "seed=1"],
     "override A:1:1: error: cannot override 'duration': expected KEY=VALUE"),
])
def test_an_override_without_its_scenario_or_its_equals_sign_is_said_to_be_one(args, message):
    result = CliRunner().invoke(main, ["batch", "--runs", "2", *args])
    assert result.exit_code == 1 and message in result.output, result.output


def test_a_terminal_state_that_says_its_outcome_is_not_a_success_name(tmp_path):
    scenario = new_user(tmp_path, 3, 11, success="success: [Fetched, round_done]\n")
    result = CliRunner().invoke(main, ["batch", "--scenario", scenario, "--runs", "2", "--workers", "1"])
    assert result.exit_code == 1
    assert "fetch.yaml:9:11: error: success: a run never ends as 'Fetched': entering it says `outcome fetched;`" \
        in result.output and "did you mean 'fetched'?" in result.output


FETCH_OR_ROUND = """import "standard.cdl";

// A new user's mission: fetch a parcel from an office, or, when nobody hands it over, do a round instead.
mission FetchOrRound {{
    start state Idle: Stop();
    state Fetch: GoTo({office});
    state Ask: Stop() {{ on enter {{ say "May I have the parcel?"; }} }}
    state Bring: GoTo(home);
    state Round: GoTo(corridor_e);
    terminal state Fetched: Stop() {{ on enter {{ outcome fetched; }} }}
    terminal state RoundDone: Stop() {{ on enter {{ outcome round_done; }} }}

    Idle -> Fetch when request(parcel);
    Fetch -> Ask when AtGoal({office}, 1 m);  // the keeper stands there
    Ask -> Bring when button(parcel_given);
    Ask -> Round when time_in_state > 10 s;
    Bring -> Fetched when AtGoal(home);
    Round -> RoundDone when AtGoal(corridor_e);
}}
"""


def new_user(tmp_path, rooms: int, seed: int, success: str = "", odometry: str = "") -> str:
    """A generated office, the mission above to one of its offices, and a scenario: the file to give batch."""
    office = f"office_{rooms}"
    (tmp_path / "office.yaml").write_text(yaml.safe_dump(office_data(rooms, seed=seed)))
    (tmp_path / "fetch.cdl").write_text(FETCH_OR_ROUND.format(office=office))
    (tmp_path / "fetch.yaml").write_text(
        "map: office.yaml\nmission: fetch.cdl\nduration: 200 s\n"
        f"robot: {{start: home{', odometry: ' + odometry if odometry else ''}}}\n"
        f"people:\n  - {{name: keeper, at: {office}, button: parcel_given, response: 2 s, present: 0.5}}\n"
        f"events:\n  - {{at: 1 s, request: parcel, from: {office}}}\n" + success)
    return str(tmp_path / "fetch.yaml")


@pytest.mark.parametrize("rooms, seed", [(3, 11), (5, 4)])
def test_a_new_users_own_outcomes_are_counted_as_that_mission_names_them(tmp_path, capsys, rooms, seed):
    scenario = new_user(tmp_path, rooms, seed)
    table = run_batch(scenario, 6, seed, workers=1)
    assert table.success == ("fetched", "round_done")  # the mission's outcomes, as it names them
    # the keeper was there in some runs, not in others: both outcomes happen, and both are successes
    assert list(table.won) == ["fetched", "round_done"] and min(table.won.values()) >= 1 and table.successes >= 3
    for r in table.rows:  # the others: too slow for 200 s, or truly not where the robot believed it arrived
        assert r["success"] or r["failure"] in ("timeout", DEAD_RECKONING)
    batch_table(table)  # what `batch` prints of it (the command's own run: test_batch_prints_the_papers_kind_of_table)
    shown = capsys.readouterr().out
    assert "success: fetched" in shown and "success: round_done" in shown
    assert f"success rate {table.successes}/6" in shown


def test_a_scenario_says_which_outcomes_succeed_and_the_others_are_failures_by_name(tmp_path):
    table = run_batch(new_user(tmp_path, 3, 11, success="success: [fetched]\n"), 6, 11, workers=1)
    assert table.won == {"fetched": table.outcomes["fetched"]}
    assert table.failures["round_done"] == table.outcomes["round_done"] >= 1


def test_an_unknown_success_outcome_is_bad_input_at_its_place_with_a_suggestion(tmp_path):
    scenario = new_user(tmp_path, 3, 11, success="success: [fetched, round_dun]\n")
    result = CliRunner().invoke(main, ["batch", "--scenario", scenario, "--runs", "2", "--workers", "1"])
    assert result.exit_code == 1
    assert "fetch.yaml:9:20: error: success: 'round_dun' is not an outcome of mission FetchOrRound" in result.output
    assert "did you mean 'round_done'?" in result.output and "Traceback" not in result.output
    listed = new_user(tmp_path, 3, 11, success="success: fetched\n")
    result = CliRunner().invoke(main, ["batch", "--scenario", listed, "--runs", "2", "--workers", "1"])
    assert result.exit_code == 1 and "fetch.yaml:9:10: error: success must be a list of outcome names" in result.output


def test_with_perfect_odometry_no_run_is_lost_and_with_a_wild_drift_the_run_says_where(tmp_path):
    (tmp_path / "perfect").mkdir(), (tmp_path / "wild").mkdir()
    perfect = run_batch(new_user(tmp_path / "perfect", 5, 4, odometry="{distance_sigma: 0, heading_sigma_deg: 0, "
                                                          "drift_deg_per_m: 0}"), 4, 4, workers=1)
    assert DEAD_RECKONING not in perfect.failures and perfect.successes >= 3
    wild = run_batch(new_user(tmp_path / "wild", 5, 4, odometry="{drift_deg_per_m: 3}"), 4, 4, workers=1)
    lost = [r for r in wild.rows if r["failure"] == DEAD_RECKONING]
    assert lost, wild.rows
    for r in lost:  # the evidence: the robot was truly outside the goal, its belief off by more than the goal asks
        assert r["lost"]["error"] > r["lost"]["tolerance"]


def test_the_log_says_where_the_robot_believed_and_truly_was_as_each_goal_was_believed_reached(tmp_path):
    log = tmp_path / "run.jsonl"
    result = CliRunner().invoke(main, ["sim", "--scenario", new_user(tmp_path, 4, 2), "--seed", "3", "--log",
                                       str(log), "--quiet"])
    assert result.exit_code == 0, result.output
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    arrivals = [x for x in lines if x["type"] == "trigger" and x["name"].startswith("AtGoal")]
    assert arrivals and all(set(x) >= {"goals", "belief", "pose"} for x in arrivals)
    for x in arrivals:
        (g,) = x["goals"]
        assert math.dist(x["belief"][:2], g["goal"]) <= g["tolerance"] + 1e-3
    others = [x for x in lines if x["type"] == "trigger" and not x["name"].startswith("AtGoal")]
    assert others and not any("goals" in x for x in others)  # a button or a time names no goal
