"""The paper's showcase: the fax-delivery mission in the office, scenario by scenario (section 4, Fig. 7)."""

from __future__ import annotations

import pytest

from missionctl.app import prepare, simulate
from missionctl.events import Event


def run(name: str, seed: int | None = None):
    events: list[Event] = []
    summary = simulate(prepare(name), seed, [events.append])
    return summary, events


@pytest.fixture(scope="module")
def no_helpers():
    return run("no_helpers")


def test_no_helpers_tells_the_story_of_fig_7_in_order(no_helpers):
    summary, _ = no_helpers
    path = [(t["from"], t["to"], t["cause"]) for t in summary.transitions]
    assert path == [
        ("Idle", "GoToFaxRoom", "request(fax_delivery)"),
        ("GoToFaxRoom", "AskForHelp", "AtGoal(fax_room)"),
        ("AskForHelp", "GoToCorridor", "Frustrated"),
        ("GoToCorridor", "WaitInCorridor", "AtGoal(outside(fax_room, 1 m))"),
        ("WaitInCorridor", "GiveUp", "homesickness > 0.76"),
        ("GiveUp", "Home", "AtGoal(home)"),
    ]
    assert summary.outcome == "returned_home"
    assert summary.motivations_final["homesickness"] == 0.0


def test_no_helpers_happens_near_the_papers_times(no_helpers):
    summary, events = no_helpers
    frustrated = summary.exceptions[0]
    assert frustrated["name"] == "Frustrated" and frustrated["target"] == "GoToCorridor"
    assert 90 <= frustrated["t"] <= 140  # the paper: "around T = 110 seconds"
    at = {t["to"]: t["t"] for t in summary.transitions}
    assert 140 <= at["GiveUp"] <= 230  # homesickness faster from about 170 s, then over 0.76
    assert 200 <= at["Home"] <= 400  # the paper: home at about 320 s


def test_frustration_and_anger_jump_at_the_fax_room_and_homesickness_rises_faster_in_the_corridor(no_helpers):
    _, events = no_helpers
    samples = [e for e in events if e.type == "sample"]

    def value(name, t):
        return min(samples, key=lambda e: abs(e.t - t)).motivations[name]

    def state_span(state):
        ts = [e.t for e in samples if e.state == state]
        return ts[0], ts[-1]

    ask0, _ = state_span("AskForHelp")
    jump, _ = state_span("GoToCorridor")  # the unanswered requests' jump is what raised the exception
    assert value("frustration", jump) - value("frustration", ask0) > 0.4
    assert value("frustration", jump) > 0.75
    assert value("anger", jump) - value("anger", ask0) > 0.3
    def rate(state):  # homesickness gained per second in a stay, from the writes made during it
        moves = [e for e in events if e.type == "transition"]
        t0 = next(e.t for e in moves if e.to == state)
        t1 = next(e.t for e in moves if e.from_ == state)
        gained = sum(e.after - e.before for e in events if e.type == "write"
                     and e.name == "homesickness" and t0 < e.t <= t1 and e.op != "=")
        return gained / (t1 - t0)

    assert rate("WaitInCorridor") > 1.5 * rate("GoToFaxRoom")
    assert all(0.0 <= v <= 1.0 for e in samples for v in e.motivations.values())


def test_with_a_helper_the_fax_is_loaded_delivered_and_announced():
    summary, _ = run("helpers")
    assert summary.outcome == "delivered"
    states = [t["to"] for t in summary.transitions]
    assert states == ["GoToFaxRoom", "AskForHelp", "DeliverFax", "AnnounceFax", "GoHome", "Home"]
    said = [s["text"] for s in summary.said]
    assert "There is a fax for you. Please take it from my tray." in said
    assert not summary.exceptions


def test_clapping_is_attended_then_habituated_to_then_warned_against():
    summary, events = run("clapping")
    assert summary.outcome == "delivered"
    steps = [(t["from"], t["to"]) for t in summary.transitions]
    first = steps.index(("DeliverFax", "AttendSound"))
    resumed = next(i for i, s in enumerate(steps) if s == ("AttendSound", "DeliverFax") and i > first)
    assert resumed > first  # attended, then the plan resumed
    assert any(e.type == "say" and e.text == "Yes? I heard you." for e in events)
    samples = [e for e in events if e.type == "sample"]
    attended = next(e.t for e in events if e.type == "say" and e.text == "Yes? I heard you.")
    ignored = [e for e in events if e.type == "reaction" and "curiosity <= 0.4" in e.label]
    assert ignored and ignored[0].t > attended
    # ignored once curiosity is down to 0.4: the next sample shows at most one Curiosity step (+0.045) more
    after = next(e for e in samples if e.t >= ignored[0].t)
    assert after.motivations["curiosity"] <= 0.4 + 0.045 + 1e-9
    warned = [e for e in events if e.type == "say" and "stop clapping" in e.text]
    assert warned and warned[0].t > ignored[0].t
    angry = [e for e in events if e.type == "reaction" and "anger > 0.75" in e.label]
    assert angry and angry[0].t == warned[0].t  # the warning is anger crossing 0.75 while the clapping goes on


def test_runs_are_reproducible_and_seeds_matter():
    a, _ = run("helpers", seed=3)
    b, _ = run("helpers", seed=3)
    c, _ = run("helpers", seed=4)
    assert a == b
    assert a.pose_error != c.pose_error
