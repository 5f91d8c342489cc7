"""The compiler: what a mission author gets from their text (the FSA, errors, warnings)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl.compiler import compile_file, compile_source
from missionctl.compiler import types as ty
from missionctl.diagnostics import BadInput
from missionctl.language import ast
from missionctl.language.printer import format_expr
from missionctl.resources import data_dir

MINIMAL = """
mission M {
    start state Idle: Stop();
    terminal state Done;
    Idle -> Done when time_in_state > 5 s;
}
"""


def errors(text: str) -> list[str]:
    with pytest.raises(BadInput) as e:
        compile_source(text)
    return [f"{d.span.line}:{d.span.col}: {d.message}" for d in e.value.diagnostics]


def warnings(text: str) -> list[str]:
    return [f"{w.span.line}:{w.span.col}: {w.message}" for w in compile_source(text).warnings]


# ------------------------------------------------------------- the fax mission
@pytest.fixture(scope="module")
def fax():
    return compile_file(data_dir("missions") / "fax_delivery.cdl")


def test_fax_mission_has_the_papers_motivations_and_processes(fax) -> None:
    assert {m.name: (m.initial, m.lo, m.hi) for m in fax.motivations} == {
        n: (0.5, 0.0, 1.0) for n in ("curiosity", "frustration", "homesickness", "anger")}
    drift = {p.name: (p.period, format_expr(p.effects[0].value), p.effects[0].op) for p in fax.processes}
    assert drift["Curiosity"] == (10.0, "0.045", "+=")
    assert drift["Frustration"] == (10.0, "0.035", "-=")
    assert drift["Homesickness"] == (10.0, "0.04", "+=")
    assert drift["Anger"] == (10.0, "0.03", "-=")
    assert fax.warnings == ()


def test_fax_mission_thresholds_and_strategies(fax) -> None:
    frustrated = next(x for x in fax.exceptions if x.name == "Frustrated")
    assert format_expr(frustrated.condition) == "frustration > 0.75"
    (corridor,) = frustrated.strategies
    assert corridor.kind == "state" and fax.state(corridor.target).behavior.planned_goal is not None
    lost = next(x for x in fax.exceptions if x.strategies[0].kind == "localize")
    assert format_expr(lost.condition) == "no_progress(30 s, 0.2 m)"
    give_up = next(t for t in fax.transitions if format_expr(t.condition) == "homesickness > 0.76")
    assert give_up.source == "WaitInCorridor"
    assert set(fax.outcomes) == {"delivered", "returned_home"}
    home = next(s for s in fax.states if s.terminal)
    assert [(a.target, a.op, format_expr(a.value)) for a in home.on_enter] == [("homesickness", "=", "0")]


def test_fax_mission_attends_sounds_and_habituates(fax) -> None:
    attend = [t for t in fax.transitions if t.target == "AttendSound"]
    assert attend and all(t.cause == "DetectSoundMotivated" for t in attend)
    cond = format_expr(attend[0].condition)
    assert cond == "sound_level > 3 and curiosity > 0.4"
    assert all(("DetectSoundMotivated", "curiosity", "-=", "0.015")
               in [(trigger, a.target, a.op, format_expr(a.value)) for trigger, a in t.effects] for t in attend)
    effect = attend[0].effects[0][1]  # the effect keeps where the library wrote it
    assert effect.span.short.startswith("standard.cdl:") and effect.span.line > 1
    assert any(t.source == "AttendSound" and t.target == "previous" for t in fax.transitions)
    assert any("anger > 0.75" in r.label and r.actions for r in fax.reactions)


def test_fax_mission_operator_events_are_consumed(fax) -> None:
    loaded = [t for t in fax.transitions if ("button", "fax_loaded") in t.consumes]
    assert {t.source for t in loaded} == {"AskForHelp", "GoToCorridor", "WaitInCorridor"}
    assert fax.transitions_from("Idle")[0].consumes == (("request", "fax_delivery"),)


def test_goto_is_flattened_into_weighted_primitives_with_a_waypoint(fax) -> None:
    b = fax.state("GoToFaxRoom").behavior
    assert b.text == "GoTo(fax_room)" and b.planned_goal == ast.Name("fax_room")
    assert [s.name for s in b.schemas] == ["MoveToGoal", "AvoidStaticObstacles", "Noise"]
    assert b.schemas[0].args == (("goal", ast.Waypoint()),)
    assert "fax_room" in fax.places and "home" in fax.places


def test_goto_arguments_reach_the_primitives() -> None:
    f = compile_source('import "standard.cdl";\n' + MINIMAL.replace(
        "start state Idle: Stop();",
        "start state Idle: GoTo(fax_room, avoid_gain = 1.0, sphere = 1.5 m, safety_margin = 0.5 m);"))
    schemas = {s.name: ({k: format_expr(v) for k, v in s.args}, format_expr(s.weight))
               for s in f.state("Idle").behavior.schemas}
    assert schemas == {"MoveToGoal": ({"goal": "<waypoint>"}, "1"),
                       "AvoidStaticObstacles": ({"sphere": "1.5 m", "safety_margin": "0.5 m"}, "1"),
                       "Noise": ({"persistence": "10"}, "0.1")}


# ------------------------------------------------------------- spec examples
SPEC_EXAMPLES = """
motivation curiosity = 0.5;
motivation frustration = 0.5;
motivation homesickness = 0.5;
motivation sleepiness = 0.5;
motivation anger = 0.5;
process Drift every 10 s { curiosity += 0.045; frustration -= 0.035; }
process Pining every 10 s during WaitInCorridor { homesickness += 0.08; }
process Sleepiness every 1 min { sleepiness = 0.5 - 0.5 * cos(2 * pi * clock / 24 h); }
trigger AtGoal(goal, tolerance = 0.5 m) = at_goal(goal, tolerance);
trigger DetectSoundMotivated = sound_level > 3 and curiosity > 0.4 { curiosity -= 0.015; }
on sound_level > 3 and curiosity <= 0.4 { anger += 0.1; }
assemblage GoTo(planned goal, move_gain = 1.0, avoid_gain = 1.0, sphere = 1.5 m,
                safety_margin = 0.5 m, noise_gain = 0.1, persistence = 10) {
    MoveToGoal(goal) * move_gain;
    AvoidStaticObstacles(sphere, safety_margin) * avoid_gain;
    Noise(persistence) * noise_gain;
}
assemblage Curious { Noise(10) * (0.1 + 0.5 * curiosity); }
mission FaxDelivery {
    start state Idle: Stop();
    state GoToFaxRoom: GoTo(fax_room) { on enter { say "I will fetch the fax."; } }
    state AskForHelp: Stop() {
        on enter { say "Could somebody please put the fax on my tray?"; }
        every 20 s { say "Please help me get the fax."; frustration += 0.2; }
    }
    terminal state Done: Stop() { on enter { outcome delivered; } }

    Idle -> GoToFaxRoom when request(fax_delivery);
    GoToFaxRoom -> AskForHelp when AtGoal(fax_room);
    AskForHelp -> Done when button(fax_loaded);
    GoToFaxRoom -> AttendSound when DetectSoundMotivated;
    AttendSound -> previous when time_in_state > 5 s;

    exception Frustrated when frustration > 0.75 during AskForHelp -> WaitInCorridor;
    exception Stuck when no_progress(30 s) -> recover localize;
    state AttendSound: Curious();
    state WaitInCorridor: Stop();
    WaitInCorridor -> GoToFaxRoom when homesickness > 0.76;
}
"""


def test_every_example_of_the_language_spec_compiles() -> None:
    f = compile_source(SPEC_EXAMPLES)
    assert f.name == "FaxDelivery" and f.start.name == "Idle"
    rhythm = next(p for p in f.processes if p.name == "Sleepiness")
    assert rhythm.period == 60.0
    noise = f.state("AttendSound").behavior.schemas[0]
    assert format_expr(noise.weight) == "0.1 + 0.5 * curiosity"
    stuck = next(x for x in f.exceptions if x.name == "Stuck")
    assert stuck.during == () and [x.kind for x in stuck.strategies] == ["localize"]


def test_the_behavior_library_compiles_for_a_mission_that_uses_all_of_it() -> None:
    f = compile_source('import "standard.cdl";\nmotivation curiosity = 0.5;\n' """
mission Tour {
    start state Wandering: Wander();
    state Fix: Localize();
    state Go: GoTo(door(lab), noise_gain = 0);
    state Listen: GoToSoundSource();
    terminal state Done;
    Wandering -> Fix when bumped;
    Fix -> Go when time_in_state > 2 s;
    Go -> Listen when DetectSoundMotivated;
    Listen -> Done when AtGoal(sound_source, 1 m);
}
""")
    assert [s.name for s in f.state("Fix").behavior.schemas] == ["Stop", "Localize"]
    go = f.state("Go").behavior
    assert format_expr(go.planned_goal) == "door(lab)"
    assert format_expr(go.schemas[2].weight) == "0"


# ------------------------------------------------------------------ lowering
def test_trigger_and_percept_defaults_are_filled_in_positionally() -> None:
    f = compile_source("""
trigger Near(goal, within = 2 m) = at_goal(tolerance = within, goal = goal);
mission M {
    start state A: Stop();
    terminal state B;
    A -> B when Near(home) or no_progress(distance = 1 m);
}
""")
    assert format_expr(f.transitions[0].condition) == "at_goal(home, 2 m) or no_progress(30 s, 1 m)"
    assert f.transitions[0].cause == "Near(home) or no_progress(distance = 1 m)"


def test_nested_assemblages_multiply_weights_and_pass_the_plan_through() -> None:
    f = compile_source("""
assemblage Base(planned goal, g = 1.0) { MoveToGoal(goal) * g; Noise(5) * 0.5; }
assemblage Outer(planned where) { Base(where, g = 2) * 3; }
mission M {
    start state A: Outer((4 m, 50 cm));
    terminal state B;
    A -> B when t > 1 min;
}
""")
    b = f.state("A").behavior
    assert format_expr(b.planned_goal) == "(4 m, 50 cm)"
    assert [(s.name, format_expr(s.weight)) for s in b.schemas] == [("MoveToGoal", "3 * 2"), ("Noise", "3 * 0.5")]
    assert b.schemas[0].args == (("goal", ast.Waypoint()),)


def test_any_means_every_other_non_terminal_state_in_file_order() -> None:
    f = compile_source("""
mission M {
    start state A: Stop();
    state B: Stop();
    state Panic: Stop();
    terminal state Done;
    A -> B when t > 1 s;
    any -> Panic when bumped;
    Panic -> Done when t > 9 s;
}
""")
    assert [(t.source, t.target) for t in f.transitions] == [
        ("A", "B"), ("A", "Panic"), ("B", "Panic"), ("Panic", "Done")]


def test_durations_are_seconds() -> None:
    f = compile_source("""
motivation x = 0.5;
process P every 500 ms { x += 0.01; }
mission M {
    start state A: Stop() { every 2 min { x -= 0.1; } }
    terminal state B;
    A -> B when time_in_state > 1.5 h;
}
""")
    assert f.processes[0].period == 0.5
    assert f.state("A").every[0][0] == 120.0


def test_a_motivation_range_of_its_own() -> None:
    f = compile_source("motivation hunger = 5 range 0 .. 10;" + MINIMAL)
    assert (f.motivations[0].initial, f.motivations[0].lo, f.motivations[0].hi) == (5.0, 0.0, 10.0)


def test_library_trigger_reading_an_undeclared_motivation_is_an_error_only_when_used() -> None:
    compile_source('import "standard.cdl";' + MINIMAL)
    msgs = errors('import "standard.cdl";\n' + MINIMAL.replace("time_in_state > 5 s", "DetectSoundMotivated"))
    assert any("unknown name 'curiosity'" in m for m in msgs)


# --------------------------------------------------------------------- errors
def test_every_error_of_a_file_in_one_run() -> None:
    msgs = errors("""motivation m = 0.5;
mission M {
    start state A: Stop();
    terminal state B;
    A -> C when m > 5 s;
    A -> B when sound_levle > 3;
    A -> B when t + 1 m > 2 s;
}
""")
    assert len(msgs) == 4, msgs
    assert msgs[0].startswith("5:10: unknown target state 'C'")
    assert msgs[1].startswith("5:17: cannot compare a number with a duration")
    assert msgs[2].startswith("6:17: unknown name 'sound_levle'")
    assert msgs[3].startswith("7:17: cannot add a length to a duration")


def test_type_rules() -> None:
    ok = """
motivation m = 0.5;
mission M {
    start state A: Stop();
    terminal state B;
    A -> B when sound_bearing > 0 and distance_to(home) / time_in_state < 1 m/s
        and sin(sound_bearing) < 0.5 and min(t, 5 s) > 2 s and clamp(m, 0.1, 0.9) > 0.2
        and t * 0.5 > 10 s and person_near() and abs(-m) < 1 and exp(m * 2) > 1
        and t * 0 >= 0 s and 0.0 * distance_to(home) < 1 m and t + 0 > 1 s and 0 < moved_distance;
}
"""
    compile_source(ok)  # a bare 0 is a number as a factor (t * 0 was a duration^2), the other side's type elsewhere
    assert any("cannot compare an angle with a length" in m
               for m in errors(MINIMAL.replace("time_in_state > 5 s", "sound_bearing > 2 m")))
    assert any("min() takes arguments of one type" in m
               for m in errors(MINIMAL.replace("time_in_state > 5 s", "min(t, 2 m) > 1 s")))
    assert any("expected a length for at_goal()'s argument 'tolerance'" in m
               for m in errors(MINIMAL.replace("time_in_state > 5 s", "at_goal(home, 5 s)")))


@settings(max_examples=40, deadline=None)
@given(lo=st.floats(-10, 10), hi=st.floats(-10, 10), init=st.floats(-20, 20))
def test_a_motivation_compiles_exactly_when_its_initial_value_is_in_a_proper_range(lo: float, hi: float,
                                                                                   init: float) -> None:
    text = f"motivation x = {init!r} range {lo!r} .. {hi!r};" + MINIMAL
    if lo < hi and lo <= init <= hi:
        assert compile_source(text).motivations[0].initial == init
    else:
        with pytest.raises(BadInput):
            compile_source(text)


@settings(max_examples=60, deadline=None)
@given(a=st.sampled_from([ty.NUMBER, ty.LENGTH, ty.DURATION, ty.ANGLE, ty.SPEED]),
       b=st.sampled_from([ty.NUMBER, ty.LENGTH, ty.DURATION, ty.ANGLE, ty.SPEED]))
def test_unit_algebra(a: ty.Type, b: ty.Type) -> None:
    assert ty.product(ty.NUMBER, a) == a
    assert ty.quotient(ty.product(a, b), b) == a
    assert ty.quotient(a, a) == ty.NUMBER
    assert ty.quotient(ty.LENGTH, ty.DURATION) == ty.SPEED
    assert str(ty.quotient(ty.NUMBER, ty.DURATION)) == "1/duration"


# ------------------------------------------------------------------- warnings
def test_unreachable_and_dead_end_states_are_warned_about() -> None:
    w = warnings("""mission M {
    start state A: Stop();
    state Stuck: Stop();
    state Island: Stop();
    terminal state Done;
    A -> Stuck when t > 1 s;
    A -> Done when t > 2 s;
    Island -> Done when t > 3 s;
}
""")
    assert "3:11: state 'Stuck' is a dead end: it is not terminal and nothing leads out of it" in w
    assert "4:11: state 'Island' is unreachable from the start state 'A'" in w


def test_shadowed_transitions_and_unreachable_thresholds_are_warned_about() -> None:
    w = warnings("""motivation m = 0.5;
mission M {
    start state A: Stop();
    terminal state B;
    A -> B when true;
    A -> B when m > 1.5;
    A -> B when bumped;
    A -> B when bumped;
}
""")
    assert any(x.startswith("6:5: never taken: the transition from 'A' on line 5 is always true") for x in w)
    assert "6:21: threshold 1.5 lies outside the range of 'm' (0 .. 1)" in w
    assert any("'m > 1' never holds" in x for x in warnings(MINIMAL.replace("time_in_state > 5 s", "m > 1")
                                                              .replace("mission", "motivation m = 0.5;\nmission")))
    assert len([x for x in w if "never taken" in x]) == 3


def test_a_dead_end_left_by_an_exception_is_no_dead_end() -> None:
    w = warnings("""motivation f = 0.5;
mission M {
    start state A: Stop();
    state Wait: Stop();
    terminal state Done;
    A -> Done when t > 1 s;
    exception Bored when f > 0.9 during A -> Wait;
    exception Done2 when f > 0.95 during Wait -> Done;
}
""")
    assert w == []


def test_a_bare_zero_stands_for_zero_of_any_quantity() -> None:
    f = compile_source(MINIMAL.replace("time_in_state > 5 s", "sound_bearing > 0 and distance_to(home) > 0"))
    assert format_expr(f.transitions[0].condition) == "sound_bearing > 0 and distance_to(home) > 0"
    assert errors(MINIMAL.replace("time_in_state > 5 s", "sound_bearing > 1"))


def test_the_example_of_the_language_tour_compiles() -> None:
    tour = (Path(__file__).resolve().parent.parent / "docs" / "language.md").read_text(encoding="utf-8")
    example = re.search(r"```\n(import .*?)```", tour, re.S)
    assert example is not None
    f = compile_source(example.group(1))
    assert f.name == "Patrol" and f.warnings == ()


@settings(max_examples=30, deadline=None)
@given(n=st.integers(2, 7), edges=st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), max_size=12))
def test_exactly_the_states_no_path_reaches_are_warned_unreachable(n: int, edges: list[tuple[int, int]]) -> None:
    edges = [(a % n, b % n) for a, b in edges]
    lines = ["mission M {", "    start state S0: Stop();"] + [f"    state S{i}: Stop();" for i in range(1, n)]
    lines += [f"    S{a} -> S{b} when t > {k + 1} s;" for k, (a, b) in enumerate(edges)] + ["}"]
    reached, frontier = {0}, [0]
    while frontier:
        here = frontier.pop()
        for a, b in edges:
            if a == here and b not in reached:
                reached.add(b)
                frontier.append(b)
    warned = {w.message.split("'")[1] for w in compile_source("\n".join(lines)).warnings if "unreachable" in w.message}
    assert warned == {f"S{i}" for i in range(n) if i not in reached}


def test_a_constant_argument_below_what_means_anything_is_a_warning_at_it() -> None:
    """Through the library's triggers and assemblages, to the built-in that gets the value: AtGoal(x, -1 m)
    never holds, and was checked without a word."""
    fsa = compile_source('import "standard.cdl";\nmission M {\n  start state A: GoTo(home, sphere = -1 m);\n'
                         "  state W: Wander(persistence = 0);\n  terminal state B;\n"
                         "  A -> W when AtGoal(home, -1 m) or person_near(-2 m);\n  W -> B when t > 5 s;\n}\n",
                         "neg.cdl")
    assert [(w.span.line, w.span.col, w.message) for w in fsa.warnings if "less than" in w.message] == [
        (3, 38, "AvoidStaticObstacles()'s sphere is -1 m, less than 0 m: it pushes from nothing"),
        (4, 33, "Noise()'s persistence is 0, less than 1: each direction is held one tick, as with 1"),
        (6, 28, "at_goal()'s tolerance is -1 m, less than 0 m: it can never hold"),
        (6, 49, "person_near()'s distance is -2 m, less than 0 m: it can never hold")]
    assert not [w for w in compile_source(MINIMAL).warnings if "less than" in w.message]
