"""The executive on the real simulator: ticks, transitions, plans, exceptions, the event stream."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from missionctl.app import prepare, simulate
from missionctl.events import Event
from missionctl.report.log import JsonlLog

DATA = Path(__file__).parent / "data" / "exec"


def run(tmp_path: Path, mission: str, *, duration: float = 60, people: str = "", localization: str = "operator",
        events: str = "  - {at: 2 s, request: go, from: east}", seed: int = 7, world: str = "two_rooms.yaml"):
    """Run ``mission`` (CDL text) in a test world (two rooms by default); return (summary, events)."""
    (tmp_path / "m.cdl").write_text(textwrap.dedent(mission))
    (tmp_path / "s.yaml").write_text(textwrap.dedent(f"""\
        name: exec_test
        map: {DATA / world}
        mission: m.cdl
        seed: {seed}
        tick: 0.1 s
        duration: {duration} s
        clock: "09:00"
        robot:
          start: home
          odometry: {{distance_sigma: 0.0, heading_sigma_deg: 0.0, drift_deg_per_m: 0.0}}
        people:
        {people or '  []'}
        events:
        {events}
        localization: {localization}
        """).replace("people:\n  []", "people: []"))
    seen: list[Event] = []
    summary = simulate(prepare(str(tmp_path / "s.yaml")), listeners=[seen.append])
    return summary, seen


def of(events, kind):
    return [e for e in events if e.type == kind]


GO_EAST = """
    import "standard.cdl";
    motivation boredom = 0.2;
    process Bored every 5 s { boredom += 0.1; }
    mission GoEast {
        start state Idle: Stop();
        state Go: GoTo(requester) { on enter { say "going"; } }
        terminal state There: Stop() { on enter { outcome arrived; } }
        Idle -> Go when request(go);
        Go -> There when AtGoal(requester);
    }
"""


def test_a_planned_state_drives_through_the_door_leg_by_leg(tmp_path):
    summary, events = run(tmp_path, GO_EAST)
    assert summary.outcome == "arrived"
    plans = of(events, "plan")
    assert len(plans) == 1 and len(plans[0].waypoints) >= 2  # through the door, not through the wall
    assert plans[0].goal == (10.0, 4.0)  # the requester's place
    end = of(events, "sample")[-1].pose
    assert abs(end[0] - 10) < 0.6 and abs(end[1] - 4) < 0.6
    assert [(t["from"], t["to"]) for t in summary.transitions] == [("Idle", "Go"), ("Go", "There")]
    assert summary.transitions[0]["cause"] == "request(go)"
    assert summary.said[0]["text"] == "going"


def test_processes_run_every_period_and_samples_come_every_second(tmp_path):
    summary, events = run(tmp_path, GO_EAST)
    samples = {round(e.t, 1): e.motivations["boredom"] for e in of(events, "sample")}
    assert samples[4.0] == pytest.approx(0.2)
    assert samples[5.0] == pytest.approx(0.3)
    assert samples[12.0] == pytest.approx(0.4)
    times = sorted(samples)
    assert all(b - a <= 1.0 + 1e-6 for a, b in zip(times, times[1:]))


def test_transitions_are_tested_in_file_order_and_only_one_a_tick(tmp_path):
    summary, _ = run(tmp_path, """
        mission Order {
            start state Idle: Stop();
            state A: Stop();
            state B: Stop();
            terminal state End: Stop();
            Idle -> A when t > 1 s;
            Idle -> B when t > 1 s;
            A -> End when t > 1 s;
            B -> End when t > 1 s;
        }
    """)
    steps = [(t["from"], t["to"], t["t"]) for t in summary.transitions]
    assert [(a, b) for a, b, _ in steps] == [("Idle", "A"), ("A", "End")]
    assert steps[1][2] > steps[0][2]  # the second transition waits for the next tick


def test_previous_resumes_the_interrupted_plan_at_its_leg(tmp_path):
    summary, events = run(tmp_path, """
        import "standard.cdl";
        motivation paused = 0;
        mission Detour {
            start state Go: GoTo(far_east);
            state Pause: Stop();
            terminal state There: Stop() { on enter { outcome arrived; } }
            Go -> Pause when t > 12 s and paused < 0.5 { paused = 1; }
            Pause -> previous when time_in_state > 2 s;
            Go -> There when AtGoal(far_east);
        }
    """)
    assert [(t["from"], t["to"]) for t in summary.transitions] == [
        ("Go", "Pause"), ("Pause", "Go"), ("Go", "There")]
    assert len(of(events, "plan")) == 1  # resumed, not planned again
    assert summary.outcome == "arrived"


def test_an_exception_switches_state_and_is_recorded_with_its_cause(tmp_path):
    summary, events = run(tmp_path, GO_EAST.replace(
        "Go -> There when AtGoal(requester);",
        "Go -> There when AtGoal(requester);\n state Rest: Stop();\n"
        "exception Tired when boredom > 0.35 during Go -> Rest;"))
    assert summary.exceptions[0]["name"] == "Tired"
    assert summary.exceptions[0]["state"] == "Go"
    assert summary.exceptions[0]["target"] == "Rest"
    assert summary.exceptions[0]["t"] == pytest.approx(10.0)  # boredom 0.4 at t = 10 s
    assert ("Go", "Rest", "Tired") in [(t["from"], t["to"], t["cause"]) for t in summary.transitions]
    assert summary.outcome == "timeout"


BLOCKED = """
    import "standard.cdl";
    mission Blocked {
        start state Go: GoTo(east);
        terminal state There: Stop() { on enter { outcome arrived; } }
        Go -> There when AtGoal(east);
        exception Stuck when no_progress(8 s) -> STRATEGY;
    }
"""
BLOCKER = "  - {name: blocker, at: doorway}"


def test_no_progress_recovers_by_localization_then_restarts_the_plan(tmp_path):
    summary, events = run(tmp_path, BLOCKED.replace("STRATEGY", "recover localize"), people=BLOCKER, duration=45)
    stuck = [x for x in summary.exceptions if x["name"] == "Stuck"]
    assert stuck and stuck[0]["target"] == "recover localize"
    first = stuck[0]["t"]
    assert first >= 8.0
    localized = [e for e in of(events, "localized") if e.t > first]
    assert localized, "the robot localizes after the exception"
    replans = [e for e in of(events, "plan") if e.t >= localized[0].t]
    assert replans and replans[0].t == pytest.approx(localized[0].t)


def test_replan_plans_the_current_goal_again_from_where_the_robot_is(tmp_path):
    summary, events = run(tmp_path, BLOCKED.replace("STRATEGY", "replan"), people=BLOCKER, duration=30)
    stuck = [x for x in summary.exceptions if x["name"] == "Stuck"]
    assert stuck and stuck[0]["target"] == "replan"
    plans = of(events, "plan")
    assert len(plans) >= 2 and plans[1].t == pytest.approx(stuck[0]["t"])
    assert plans[1].start != plans[0].start


CHAIN = """
    mission Chain {
        start state Go: Stop();
        state Rest: Stop();
        state Walk: Stop();
        Go -> Go when false;
        exception Late when WHEN -> STRATEGIES;
    }
"""


def test_an_exception_fires_on_the_rising_edge_of_its_condition(tmp_path):
    summary, _ = run(tmp_path, CHAIN.replace("WHEN", "t > 3 s").replace("STRATEGIES", "Rest, Walk"), duration=10)
    assert [(x["t"], x["target"]) for x in summary.exceptions] == [(pytest.approx(3.1), "Rest")]


def test_successive_firings_in_one_stay_apply_the_chain_in_order(tmp_path):
    when = "t > 3 s and t < 4 s or t > 6 s and t < 7 s or t > 8 s"
    summary, events = run(tmp_path, CHAIN.replace("WHEN", when).replace("STRATEGIES", "Rest, Walk"), duration=10)
    assert [x["target"] for x in summary.exceptions] == ["Rest", "Walk"]  # in Walk, Walk does not fire
    assert [e.step for e in of(events, "exception")] == [1, 2]


def test_a_replan_with_no_plan_to_repair_applies_the_next_strategy_at_once(tmp_path):
    summary, events = run(tmp_path, CHAIN.replace("WHEN", "t > 3 s").replace("STRATEGIES", "replan, Rest"),
                          duration=10)
    (x,) = of(events, "exception")
    assert (x.target, x.step) == ("Rest", 2)
    assert "this state follows no plan" in x.failed[0]


def test_a_person_in_one_of_two_doors_is_gone_round_by_the_other(tmp_path):
    summary, events = run(tmp_path, """
        import "standard.cdl";
        mission Cross {
            start state Go: GoTo(east);
            terminal state There: Stop() { on enter { outcome arrived; } }
            Go -> There when AtGoal(east);
            exception Blocked when no_progress(10 s) -> replan;
        }
    """, people="  - {name: blocker, at: north_door}", world="two_doors.yaml", duration=120)
    assert summary.outcome == "arrived"
    first, *_ = of(events, "exception")
    (door,) = first.blocked
    assert door.at[0] == pytest.approx(6, abs=0.6) and door.at[1] > 3  # the north door's mouth
    detour = of(events, "plan")[1].waypoints
    assert any(y < 2 for _, y in detour), "the new plan goes by the south door"


def test_in_the_only_door_the_chain_ends_in_its_last_strategy(tmp_path):
    summary, events = run(tmp_path, BLOCKED.replace("STRATEGY", "replan, GiveUp").replace(
        "terminal state There", "terminal state GiveUp: Stop() { on enter { outcome gave_up; } }\n"
        "        terminal state There"), people=BLOCKER, duration=120)
    assert summary.outcome == "gave_up"
    (x,) = of(events, "exception")
    assert x.target == "GiveUp" and x.step == 2
    assert "avoids the blocked passage" in x.failed[0]


def test_a_lasting_contact_is_one_contact_event(tmp_path):
    summary, events = run(tmp_path, """
        mission Ram {
            start state Go: Push();
            Go -> Go when false;
        }
        assemblage Push { MoveToGoal((20, 1.5)); }
    """, duration=30)
    assert len(of(events, "contact")) == 1


def test_reactions_fire_once_per_rising_edge_and_state_blocks_every_period(tmp_path):
    summary, events = run(tmp_path, """
        motivation m = 0;
        on t > 3 s { m += 0.5; }
        mission Wait {
            start state Idle: Stop() { every 2 s { say "tick"; } }
            Idle -> Idle when false;
        }
    """, duration=9)
    assert len(of(events, "reaction")) == 1
    assert summary.motivations_final["m"] == 0.5
    assert [s["t"] for s in summary.said] == pytest.approx([2.0, 4.0, 6.0, 8.0])


def test_the_same_scenario_and_seed_give_the_same_log_byte_for_byte(tmp_path):
    logs = []
    for i in range(2):
        path = tmp_path / f"run{i}.jsonl"
        log = JsonlLog(path)
        (tmp_path / "m.cdl").write_text(textwrap.dedent(GO_EAST))
        run(tmp_path, GO_EAST)  # writes the scenario
        simulate(prepare(str(tmp_path / "s.yaml")), listeners=[log])
        log.close()
        logs.append(path.read_bytes())
    assert logs[0] == logs[1]
    lines = [json.loads(x) for x in logs[0].splitlines()]
    assert {"sample", "transition", "say", "outcome", "plan"} <= {x["type"] for x in lines}
    sample = next(x for x in lines if x["type"] == "sample")
    assert set(sample) >= {"t", "type", "state", "pose", "belief", "motivations"}


def test_a_circadian_rhythm_follows_the_scenarios_time_of_day(tmp_path):
    import math

    summary, events = run(tmp_path, """
        motivation sleepiness = 0;
        process Sleepiness every 1 min { sleepiness = 0.5 - 0.5 * cos(2 * pi * clock / 24 h); }
        mission Day { start state Idle: Stop(); Idle -> Idle when false; }
    """, duration=130)
    samples = {round(e.t): e.motivations["sleepiness"] for e in of(events, "sample")}
    for t in (60, 120):
        clock = 9 * 3600 + t  # the scenario starts at 09:00
        assert samples[t] == pytest.approx(0.5 - 0.5 * math.cos(2 * math.pi * clock / 86400), abs=1e-4)
    assert samples[59] == 0.0  # nothing before the first period


def test_a_requester_no_request_has_placed_holds_the_robot_with_a_plan_fault(tmp_path):
    """``requester`` was (0, 0) until a request said where: the robot planned to a corner of the map."""
    summary, seen = run(tmp_path, GO_EAST, duration=8, events="  - {at: 2 s, request: go}")
    [fault] = of(seen, "fault")
    assert fault.fault == "plan"
    assert fault.detail == ("the goal is not known yet (requester before a request says where it comes from, "
                            "sound_source before a sound is heard)")
    assert summary.outcome == "timeout" and summary.pursued == []  # no goal to judge the robot against
    samples = of(seen, "sample")
    assert max(abs(a - b) for s in samples for a, b in zip(s.pose[:2], samples[0].pose[:2])) < 0.05  # it held still


def test_fig7_of_a_mission_without_motivations_warns_of_nothing(tmp_path):
    import warnings

    from missionctl.report.plots import Recorder, plot_motivations
    from missionctl.report.record import as_record

    _, seen = run(tmp_path, GO_EAST.replace("motivation boredom = 0.2;", "").replace(
        "process Bored every 5 s { boredom += 0.1; }", ""), duration=4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # matplotlib's "No artists with labels" reached the user's terminal
        plot_motivations(Recorder.of(as_record(e) for e in seen), tmp_path / "7.png")
    assert (tmp_path / "7.png").stat().st_size > 0


def test_fig7_of_a_range_as_wide_as_floats_go_is_drawn_on_what_it_took(tmp_path):
    from missionctl.report.plots import Recorder, plot_motivations
    from missionctl.report.record import as_record

    wide = GO_EAST.replace("motivation boredom = 0.2;", "motivation boredom = 0.2 range 0 .. 1.7e308;")
    _, seen = run(tmp_path, wide, duration=12)
    plot_motivations(Recorder.of(as_record(e) for e in seen), tmp_path / "7.png")  # axis limits were inf: exit 70
    assert (tmp_path / "7.png").stat().st_size > 0
