"""The motivational timeline (`check --timeline`): predictions from the text, checked against simulated runs."""

from __future__ import annotations

import functools
import json
import math
import re
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from missionctl.app import prepare, simulate
from missionctl.cli import main
from missionctl.compiler import compile_file, compile_source
from missionctl.compiler.timeline import Entry, TravelModel, timeline
from missionctl.deliberative.loaders import load_map
from missionctl.deliberative.preview import planned_legs
from missionctl.events import Event
from missionctl.fixedpoint import fixed
from missionctl.resources import data_dir

DATA = Path(__file__).parent / "data"
FAX = data_dir("missions") / "fax_delivery.cdl"
OFFICE = data_dir("maps") / "office.yaml"
TICK = 0.1


@functools.cache
def fax_timeline(path: Path = FAX):
    """The fax mission's FSA and timeline with the shipped office (once: several tests read them, none changes them)."""
    office = load_map(OFFICE)
    fsa = compile_file(path, floor_map=office)
    return fsa, timeline(fsa, planned_legs(fsa, office), office.places["home"].pose[2])


def condition(tl, state: str, text: str):
    return next(c for c in tl.conditions if c.state == state and c.text == text)


@pytest.fixture(scope="module")
def no_helpers() -> list[Event]:
    events: list[Event] = []
    simulate(prepare("no_helpers"), None, [events.append])
    return events


def entered(events: list[Event], state: str) -> float:
    return next(e.t for e in events if e.type == "transition" and e.to == state)


def test_the_give_up_is_predicted_in_a_window_that_holds_the_simulated_one(no_helpers):
    """From the text and the map alone: homesickness > 0.76 in WaitInCorridor, 10-60 s after entering.

    The window is wide because the text does not say how long the trips take (the
    travel model's interval) nor when the request comes (which sets how long the
    robot asks for help before it is frustrated, and the phase of the reset
    homesickness against the processes' 10 s); the simulated give-up lies in it.
    """
    _, tl = fax_timeline()
    give_up = condition(tl, "WaitInCorridor", "homesickness > 0.76")
    waited = entered(no_helpers, "GiveUp") - entered(no_helpers, "WaitInCorridor")
    assert give_up.earliest <= waited <= give_up.latest
    assert not give_up.on_entry and not give_up.never
    frustrated = condition(tl, "AskForHelp", "frustration > 0.75")
    asked = entered(no_helpers, "GoToCorridor") - entered(no_helpers, "AskForHelp")
    assert (frustrated.earliest, frustrated.latest) == (30.0, 45.0)  # every 15 s: the 2nd or 3rd request
    assert frustrated.earliest <= asked <= frustrated.latest


def test_from_where_the_run_entered_the_corridor_the_give_up_is_predicted_to_the_tick(no_helpers):
    """Given the entry the simulation had (time and motivations), the prediction is exact, well within a period."""
    fsa, _ = fax_timeline()
    t0 = entered(no_helpers, "WaitInCorridor")
    values = [e for e in no_helpers if e.type == "sample" and e.t <= t0][-1].motivations
    box = {m: (fixed(v), fixed(v)) for m, v in values.items()}
    entry = Entry((t0, t0), box, {m: (0, frozenset({lo})) for m, (lo, _) in box.items()})
    give_up = condition(timeline(fsa, start=("WaitInCorridor", entry)), "WaitInCorridor", "homesickness > 0.76")
    waited = entered(no_helpers, "GiveUp") - t0
    assert give_up.earliest == give_up.latest
    assert abs(give_up.earliest - waited) <= TICK + 1e-9


def test_without_the_reset_on_accepting_the_request_the_give_up_already_holds_on_entry(tmp_path):
    """Appendix B's homesickness alone (0.5, +0.04 every 10 s) is past 0.76 before the robot reaches the corridor."""
    text = FAX.read_text()
    edited = text.replace("Idle -> GoToFaxRoom when request(fax_delivery) { homesickness = 0; }",
                          "Idle -> GoToFaxRoom when request(fax_delivery);")
    assert edited != text
    mission = tmp_path / "fax_appendix_b.cdl"
    mission.write_text(edited)
    result = CliRunner().invoke(main, ["check", "--timeline", str(mission), "--map", "office",
                                       "--lib", str(data_dir("behaviors")), "--json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    give_up = next(c for c in doc["conditions"] if c["state"] == "WaitInCorridor")
    line = next(i for i, s in enumerate(edited.splitlines(), 1) if "WaitInCorridor -> GiveUp" in s)
    assert give_up["on_entry"] and give_up["at"] == f"fax_appendix_b.cdl:{line}:5"
    assert any(w["at"] == give_up["at"] and "already holds on entering WaitInCorridor" in w["message"]
               for w in doc["warnings"])
    assert f"fax_appendix_b.cdl:{line}:5: warning: 'homesickness > 0.76' already holds" in result.stderr


def test_the_fax_missions_give_up_is_flagged_as_decided_by_a_threshold_met_exactly():
    """From 0 at +0.04 steps homesickness equals 0.76 on the way up: `>` waits one more step than `>=` would."""
    _, tl = fax_timeline()
    give_up = condition(tl, "WaitInCorridor", "homesickness > 0.76")
    assert give_up.exact == ["homesickness > 0.76"]
    assert any("threshold met exactly" in w.message and w.span.line == 74 for w in tl.warnings)
    assert not condition(tl, "AskForHelp", "frustration > 0.75").exact  # 0.5 - k x 0.035 + j x 0.35: never 0.75


def test_a_condition_that_can_never_hold_is_a_warning_with_its_place():
    fsa = compile_source("motivation m = 0.5;\nprocess Down every 10 s { m -= 0.1; }\n"
                         "mission M {\n  start state A;\n  terminal state B;\n  A -> B when m > 0.6;\n}\n", "never.cdl")
    tl = timeline(fsa)
    [c] = tl.conditions
    assert c.never and c.earliest is None and c.latest is None
    [w] = tl.warnings
    assert "can never hold in A" in w.message and w.span.short == "never.cdl:6:3"


@pytest.mark.parametrize("hi", ["1e300", "1.7e308"])
def test_a_range_as_wide_as_numbers_go_gets_its_timeline(hi):
    """A range too wide to cross in the horizon once overflowed the float of its crossing time (exit 70)."""
    fsa = compile_source(f"motivation m = 0 range 0 .. {hi};\nprocess P every 10 s {{ m += 1; }}\n"
                         "mission M {\n  start state A;\n  terminal state B;\n  A -> B when m >= 5;\n}\n", "wide.cdl")
    [c] = timeline(fsa).conditions
    assert c.earliest == c.latest == 50.0  # the fifth step, whatever the range's end


def test_a_fast_process_leaves_the_slow_ones_their_firings_and_no_false_never():
    """The firings the timeline follows were used up writer by writer: a process every second took them all before
    one every minute fired, and the condition only the slow one can meet was said never to hold."""
    fsa = compile_source("motivation s = 0;\nprocess Q every 1 s { s += 1e-9; }\n"
                         "process D every 1 min { s = 0.5 - 0.5 * cos(2 * pi * clock / 24 h); }\n"
                         "mission M {\n  start state A;\n  terminal state B;\n  A -> B when s > 0.99999;\n}\n",
                         "fast.cdl")
    tl = timeline(fsa)
    [c] = tl.conditions
    assert not c.never and c.earliest == 60.0  # D's first firing
    assert not any("can never hold" in w.message for w in tl.warnings)


def test_a_motivation_no_firing_writes_keeps_its_verdict_past_the_cut():
    """Where the firings run out, only what they write becomes unknown: a condition on a motivation nothing
    writes can still be said never to hold, and the next state enters with it as it was."""
    fsa = compile_source("motivation s = 0;\nmotivation calm = 0.3;\nprocess Q every 1 ms { s += 1e-9; }\n"
                         "mission M {\n  start state A;\n  state B;\n  terminal state C;\n"
                         "  A -> B when t > 10 s;\n  B -> C when calm > 0.5;\n}\n", "calm.cdl")
    tl = timeline(fsa)
    [c] = tl.conditions
    assert c.never and c.entry["calm"] == (fixed(0.3), fixed(0.3))
    assert any("'calm > 0.5' can never hold in B" in w.message for w in tl.warnings)


def test_check_timeline_json_has_the_documented_shape():
    result = CliRunner().invoke(main, ["check", "--timeline", str(FAX), "--map", "office", "--json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert set(doc) >= {"conditions", "warnings"}
    for c in doc["conditions"]:
        assert set(c) >= {"at", "text", "state", "earliest", "latest", "expected", "on_entry", "never"}
        assert re.fullmatch(r"[\w.]+\.cdl:\d+:\d+", c["at"])
    assert {c["state"] for c in doc["conditions"]} >= {"AskForHelp", "WaitInCorridor"}
    sound = next(c for c in doc["conditions"] if c["state"] == "GoToFaxRoom")
    assert sound["latest"] is None  # a percept decides it: never sure to hold
    for w in doc["warnings"]:
        assert set(w) == {"at", "message"}


def test_the_travel_model_prices_turning_on_the_spot_and_at_corners_apart():
    model = TravelModel()
    leg = TravelModel.geometry([(0, 0), (4, 0), (4, 3)], math.pi)  # facing west: half a turn, then a corner
    assert (leg.length, round(leg.spin), round(leg.corners)) == (7.0, 180, 90)
    assert math.isclose(leg.heading, math.pi / 2)
    lo, nominal, hi = model.time(leg)
    assert math.isclose(nominal, 7.0 / model.speed + 180 * model.spin_cost + 90 * model.corner_cost)
    assert (lo, hi) == (model.low * nominal, model.high * nominal)
    assert model.time(TravelModel.geometry([(0, 0), (10, 0)], None))[0] == 10 / 0.5  # the speed limit binds
    from missionctl.executive.executive import BASE_SPEED, MAX_SPEED

    assert (model.speed, model.fastest) == (BASE_SPEED, MAX_SPEED)  # the executive's own speeds


REQUESTED = """motivation m = 0;
process Rise every 10 s { m += 0.1; }
mission Errand {
    start state Idle;
    state Wait;
    terminal state Done;
    Idle -> Wait when request(go) { m = 0; }
    Wait -> Done when m > 0.25;
}
"""


def test_a_scenarios_request_time_makes_the_entry_and_the_prediction_exact(tmp_path):
    """Without a scenario the request may come at any time, so the first firing after it is anywhere in a period;
    with the scenario's request at 13 s, Wait is entered at 13 s and m passes 0.25 at 40 s, as the simulator says."""
    fsa = compile_source(REQUESTED, "errand.cdl")
    free = condition(timeline(fsa), "Wait", "m > 0.25")
    assert (free.earliest, free.latest) == (20.0, 30.0)
    told = timeline(fsa, events={("request", "go"): (13.0,)})
    assert told.entries["Wait"].t == (13.0, 13.0)
    at = condition(told, "Wait", "m > 0.25")
    assert at.earliest == at.latest == at.expected[0] == 27.0
    (tmp_path / "errand.cdl").write_text(REQUESTED)
    (tmp_path / "errand.yaml").write_text(yaml.safe_dump({
        "name": "errand", "map": str(DATA / "sim_room.yaml"), "mission": "errand.cdl", "tick": f"{TICK} s",
        "duration": "60 s", "robot": {"start": "home"}, "events": [{"at": "13 s", "request": "go"}]}))
    events: list[Event] = []
    simulate(prepare(str(tmp_path / "errand.yaml")), None, [events.append])
    assert entered(events, "Done") - entered(events, "Wait") == pytest.approx(27.0, abs=TICK)
    assert "Wait" not in timeline(fsa, events={}).entries  # a request the scenario never sends never comes


def test_without_the_request_time_no_expected_give_up_can_be_within_a_period_of_every_run():
    """Why `expected` needs the scenario: with every trip at its nominal time, a request at once and one after
    frustration is gone by the fax room (the robot asks 15 s longer, and the request's phase against the processes'
    10 s differs) expect give-ups more than a period apart; the text alone gives a window holding both."""
    office = load_map(OFFICE)
    fsa = compile_file(FAX, floor_map=office)
    legs, heading = planned_legs(fsa, office), office.places["home"].pose[2]
    expected = {at: condition(timeline(fsa, legs, heading, events={("request", "fax_delivery"): (at,)}),
                              "WaitInCorridor", "homesickness > 0.76").expected for at in (0.1, 50.0)}
    assert all(lo == hi for lo, hi in expected.values())
    spread = max(lo for lo, _ in expected.values()) - min(lo for lo, _ in expected.values())
    assert spread > 10.0, expected
    free = condition(fax_timeline()[1], "WaitInCorridor", "homesickness > 0.76")
    assert free.expected[0] <= min(lo for lo, _ in expected.values()) and \
        max(lo for lo, _ in expected.values()) <= free.expected[1]  # the text alone: a window holding them all


#: no_helpers' seeds the give-up is checked on: odometry noise varies the trips
SEEDS = range(7)


def test_with_the_scenarios_request_time_the_expected_give_up_is_within_a_process_period_of_the_simulated(
        no_helpers):
    """The must-show: `check --timeline --scenario no_helpers` expects the give-up 43 s after reaching the corridor
    (every trip at its nominal time, the request at the scenario's 5 s); the scenario's own run (seed 1) gives up
    within a process period (10 s) of it, and so do all but one of seeds 0-6: a robot that reaches the corridor
    late waits less (docs/timeline.md has seeds 0-39: 37 of 37 within the period)."""
    result = CliRunner().invoke(main, ["check", "--timeline", str(FAX), "--scenario", "no_helpers", "--json"])
    assert result.exit_code == 0, result.output
    give_up = next(c for c in json.loads(result.stdout)["conditions"] if c["state"] == "WaitInCorridor")
    expected, same = give_up["expected"]
    assert expected == same and give_up["earliest"] <= expected <= give_up["latest"]
    prepared = prepare("no_helpers", overrides="duration=240 s")  # given up by 170 s
    waited = {}
    for seed in SEEDS:
        events: list[Event] = no_helpers if seed == 1 else []  # seed 1 is the scenario's own run, the fixture's
        if seed != 1:
            simulate(prepared, seed, [events.append])
        if any(e.type == "transition" and e.to == "GiveUp" for e in events):
            waited[seed] = entered(events, "GiveUp") - entered(events, "WaitInCorridor")
    assert len(waited) >= len(SEEDS) - 1 and 1 in waited  # the scenario's own seed among them; a stuck robot has none
    off = {s: w for s, w in waited.items() if abs(w - expected) > 10.0 + 1e-6}
    assert 1 not in off and len(off) <= 1, (expected, waited)


# ---- generated missions: only processes write, so the prediction is exact
@st.composite
def process_missions(draw) -> tuple[str, int]:
    """Text of a chain of states S0 -> S1 -> ... whose motivated transitions only processes' writes decide."""
    names = ["a", "b", "c"][:draw(st.integers(1, 3))]
    n = draw(st.integers(2, 4))
    states = [f"S{i}" for i in range(n)]
    lines = [f"motivation {m} = {draw(st.integers(0, 100)) / 100:g};" for m in names]
    for i in range(draw(st.integers(1, 4))):
        during = draw(st.lists(st.sampled_from(states[:-1]), max_size=2, unique=True))
        lines.append(f"process P{i} every {draw(st.sampled_from([1, 2, 3, 5, 10]))} s"
                     + (f" during {', '.join(during)}" if during else "")
                     + f" {{ {draw(st.sampled_from(names))} {draw(st.sampled_from(['+=', '-=']))} "
                       f"{draw(st.integers(1, 25)) / 100:g}; }}")
    lines.append("mission Gen {")
    kinds = ["start "] + [""] * (n - 2) + ["terminal "]
    lines += [f"    {kind}state {s};" for kind, s in zip(kinds, states)]
    for a, b in zip(states, states[1:]):
        atoms = [f"{draw(st.sampled_from(names))} {draw(st.sampled_from(['>', '>=', '<', '<=']))} "
                 f"{draw(st.integers(0, 100)) / 100:g}" for _ in range(draw(st.integers(1, 2)))]
        lines.append(f"    {a} -> {b} when {' and '.join(atoms)};")
    lines.append("}")
    return "\n".join(lines) + "\n", n


DURATION = 150.0


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("generated")


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(generated=process_missions())
def test_with_only_processes_writing_the_predicted_earliest_time_is_the_simulated_crossing(folder, generated):
    text, n = generated
    (folder / "gen.cdl").write_text(text)
    (folder / "gen.yaml").write_text(yaml.safe_dump({
        "name": "gen", "map": str(DATA / "sim_room.yaml"), "mission": "gen.cdl", "seed": 1, "tick": f"{TICK} s",
        "duration": f"{DURATION:g} s", "clock": "09:00", "robot": {"start": "home"}}))
    prepared = prepare(str(folder / "gen.yaml"))
    events: list[Event] = []
    simulate(prepared, None, [events.append])
    taken = {e.from_: e.t for e in events if e.type == "transition"}
    tl = timeline(prepared.mission)
    t_in = 0.0
    for i in range(n - 1):
        state = f"S{i}"
        c = next(c for c in tl.conditions if c.state == state)
        assert c.earliest == c.latest or c.earliest is None  # exact entries: no window
        if c.earliest is None or t_in + c.earliest > DURATION - 1:
            assert state not in taken or c.earliest is not None, text
            break
        assert state in taken, text
        assert abs(taken[state] - t_in - c.earliest) <= TICK + 1e-6, text
        t_in = taken[state]


def test_check_scenario_goes_with_timeline_and_a_wrong_name_is_a_clear_error():
    alone = CliRunner().invoke(main, ["check", str(FAX), "--scenario", "no_helpers"])
    assert alone.exit_code == 2 and "--scenario goes with --timeline" in alone.output
    wrong = CliRunner().invoke(main, ["check", "--timeline", str(FAX), "--scenario", "no_helper"])
    assert wrong.exit_code == 1 and "no scenario named 'no_helper'" in wrong.output
    assert "no_helpers" in wrong.output and "Traceback" not in wrong.output  # did you mean
