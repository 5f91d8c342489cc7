"""The parser: the spec's examples become the AST a reader expects; bad text a precise syntax error."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from missionctl.diagnostics import BadInput
from missionctl.language import ast
from missionctl.language.imports import load_program
from missionctl.language.parser import KEYWORDS, parse
from missionctl.units import UNITS

BROKEN = Path(__file__).parent / "broken"
REPO = Path(__file__).parent.parent


def error(text: str) -> str:
    """The first diagnostic of ``text``, rendered as the CLI shows it."""
    with pytest.raises(BadInput) as e:
        parse(text, "m.cdl")
    return e.value.diagnostics[0].render({"m.cdl": text})


def expr(text: str) -> ast.Expr:
    module = parse(f"motivation x = {text};")
    return module.items[0].initial


def test_spec_mission_example_parses_into_states_transitions_and_exceptions() -> None:
    text = """
    mission FaxDelivery {
        start state Idle: Stop();
        state GoToFaxRoom: GoTo(fax_room) { on enter { say "I will fetch the fax."; } }
        state AskForHelp: Stop() {
            on enter { say "Could somebody please put the fax on my tray?"; }
            every 20 s { say "Please help me get the fax."; frustration += 0.2; }
        }
        terminal state Done: Stop() { on enter { outcome delivered; } }
        Idle -> GoToFaxRoom when request(fax_delivery);
        AttendSound -> previous when time_in_state > 5 s;
        exception Frustrated when frustration > 0.75 during AskForHelp -> WaitInCorridor;
        exception Stuck when no_progress(30 s) -> recover localize;
    }"""
    (mission,) = parse(text).items
    assert [s.name for s in mission.states] == ["Idle", "GoToFaxRoom", "AskForHelp", "Done"]
    assert mission.states[0].start and mission.states[3].terminal
    assert mission.states[1].assemblage == ast.Call("GoTo", (ast.Name("fax_room"),))
    every = mission.states[2].items[1]
    assert every == ast.Every(ast.Number(20, "s"), (ast.Say(ast.String("Please help me get the fax.")),
                                                   ast.Assign("frustration", "+=", ast.Number(0.2))))
    assert mission.transitions[1].target == "previous"
    frustrated, stuck = mission.exceptions
    assert (frustrated.during, frustrated.strategies) == (("AskForHelp",), (ast.Strategy("state", "WaitInCorridor"),))
    assert stuck.strategies == (ast.Strategy("localize"),)


def test_an_exception_takes_a_chain_of_strategies_in_order() -> None:
    (mission,) = parse("""mission M { start state A;
        exception Stuck when no_progress(30 s) during A -> recover localize, replan, GiveUp; }""").items
    (stuck,) = mission.exceptions
    assert stuck.strategies == (ast.Strategy("localize"), ast.Strategy("replan"), ast.Strategy("state", "GiveUp"))
    assert [str(x) for x in stuck.strategies] == ["recover localize", "replan", "GiveUp"]
    assert stuck.span_of("strategies", 2).col == stuck.span_of("strategies", 1).col + len("replan, ")


def test_top_level_declarations_of_the_spec() -> None:
    text = """
    import "standard.cdl";
    motivation homesickness = 0.5 range 0 .. 2;
    process Pining every 10 s during WaitInCorridor, Home { homesickness += 0.08; }
    trigger AtGoal(goal, tolerance = 0.5 m) = at_goal(goal, tolerance);
    trigger DetectSoundMotivated = sound_level > 3 and curiosity > 0.4 { curiosity -= 0.015; }
    on sound_level > 3 and curiosity <= 0.4 { anger += 0.1; }
    assemblage GoTo(planned goal, noise_gain = 0.1) {
        MoveToGoal(goal);
        Noise(10) * (0.1 + 0.5 * curiosity);
    }"""
    imp, motivation, process, at_goal, detect, reaction, goto = parse(text).items
    assert imp == ast.Import("standard.cdl")
    assert motivation.range == (ast.Number(0), ast.Number(2))
    assert process.during == ("WaitInCorridor", "Home") and process.period == ast.Number(10, "s")
    assert at_goal.params[1] == ast.Param("tolerance", ast.Number(0.5, "m")) and at_goal.has_params
    assert detect.effects == (ast.Assign("curiosity", "-=", ast.Number(0.015)),) and not detect.has_params
    assert reaction.actions == (ast.Assign("anger", "+=", ast.Number(0.1)),)
    assert goto.params[0].planned and goto.members[0].weight is None
    assert goto.members[1].weight == ast.Binary("+", ast.Number(0.1),
                                                ast.Binary("*", ast.Number(0.5), ast.Name("curiosity")))


def test_precedence_and_associativity() -> None:
    a, b, c = ast.Name("a"), ast.Name("b"), ast.Name("c")
    assert expr("a - b - c") == ast.Binary("-", ast.Binary("-", a, b), c)
    assert expr("a + b * c") == ast.Binary("+", a, ast.Binary("*", b, c))
    assert expr("not a > b and c") == ast.Binary("and", ast.Unary("not", ast.Binary(">", a, b)), c)
    assert expr("a or b and c") == ast.Binary("or", a, ast.Binary("and", b, c))
    assert expr("-a * b") == ast.Binary("*", ast.Unary("-", a), b)
    assert expr("(a, -3 m)") == ast.PointLit(a, ast.Number(-3, "m"))
    assert expr("clamp(a, lo = 0, hi = 1)") == ast.Call("clamp", (a,), (("lo", ast.Number(0)), ("hi", ast.Number(1))))


@pytest.mark.parametrize("text, number", [
    ("12", ast.Number(12)), ("-3", ast.Number(-3)), ("1e-3", ast.Number(0.001)),
    ("10 s", ast.Number(10, "s")), ("22.5 deg", ast.Number(22.5, "deg")), ("24h", ast.Number(24, "h")),
    ("1.5 m/s", ast.Number(1.5, "m/s")), ("5 min", ast.Number(5, "min")), ("3 in", ast.Number(3, "in")),
    ("2 ms", ast.Number(2, "ms")), ("7 mm", ast.Number(7, "mm")),
])
def test_numbers_carry_their_units(text: str, number: ast.Number) -> None:
    assert expr(text) == number


@pytest.mark.parametrize("unit", list(UNITS))
def test_every_unit_of_the_units_table_is_a_unit_of_the_language(unit: str) -> None:
    """units.UNITS is the one list of units: the grammar's is made from it, so a unit added there is one here."""
    assert expr(f"2.5 {unit}") == expr(f"2.5{unit}") == ast.Number(2.5, unit)


@pytest.mark.parametrize("text", ["3 sec", "3 km", "3 kph", "3 hr"])
def test_a_unit_outside_the_units_table_is_unknown(text: str) -> None:
    assert f"unknown unit '{text.split()[1]}'" in error(f"motivation x = {text};")


def test_units_never_swallow_names() -> None:
    assert expr("min(a, 5 min)") == ast.Call("min", (ast.Name("a"), ast.Number(5, "min")))
    assert expr("s * m") == ast.Binary("*", ast.Name("s"), ast.Name("m"))
    assert expr("in_room") == ast.Name("in_room")
    assert "unknown unit 'sec'" in error("motivation x = 3 sec;")


def test_a_unit_does_not_reach_across_lines() -> None:
    module = parse("trigger T = x > 3\n;\nmotivation m = 1;")
    assert module.items[0].condition == ast.Binary(">", ast.Name("x"), ast.Number(3))


def test_strings_comments_and_escapes() -> None:
    text = '/* a\nblock */ mission M { // line\n start state A { on enter { say "say \\"hi\\" \\\\ \\n"; } } }'
    (mission,) = parse(text).items
    assert mission.states[0].items[0].actions[0].text == ast.String('say "hi" \\ \n')


def test_spans_point_at_what_was_written() -> None:
    text = "mission M {\n    start state Idle: Stop();\n    Idle, Idle -> Done when t > 5 s;\n}\n"
    mission = parse(text, "m.cdl").items[0]
    state, transition = mission.items
    assert str(state.span) == "m.cdl:2:5" and str(state.span_of("name")) == "m.cdl:2:17"
    assert str(transition.span_of("sources", 1)) == "m.cdl:3:11"
    assert str(transition.span_of("target")) == "m.cdl:3:19"
    number = transition.condition.right
    assert (number.span.line, number.span.col, number.span.end_col) == (3, 33, 36)


def test_every_keyword_is_reserved() -> None:
    for word in sorted(KEYWORDS):
        message = error(f"motivation {word} = 0.5;")
        assert f"found the reserved keyword '{word}'" in message, message


@pytest.mark.parametrize("text, where, message", [
    ("motivation x = 1", "1:17", "expected ';', 'range' or an operator, found the end of the file"),
    ("mission M { A ->", "1:17", "expected a state name or 'previous', found the end of the file"),  # was a TypeError
    ("mission M { state A: Stop() }", "1:29", "expected ';' or '{', found '}'"),
    ("mission M { state 3; }", "1:19", "expected a state name, found the number 3"),
    ("mission M { A -> start when x; }", "1:18", "expected a state name, found the reserved keyword 'start'"),
    ("motivation x = ;", "1:16", "expected an expression, found ';'"),
    ('import foo;', "1:8", "expected a string, found 'foo'"),
    ("mission M { state A { say \"x\"; } }", "1:23", "expected a state item"),
    ("mission M { motivation x = 1; }", "1:13", "expected a state, transition, exception or reaction or '}'"),
    ("motivation x = 0.5 rnage 0 .. 1;", "1:20", "found 'rnage'"),
    ("motivation x = 1; /* open\nmission M {}", "1:19", "unterminated comment"),
    ('motivation x = "abc;\nmission M {}', "1:16", "unterminated string"),
])
def test_syntax_errors_say_what_was_expected(text: str, where: str, message: str) -> None:
    rendered = error(text)
    assert rendered.startswith(f"m.cdl:{where}: error: "), rendered
    assert message in rendered.splitlines()[0]
    assert "^" in rendered and "Traceback" not in rendered


def test_hints_suggest_the_fix() -> None:
    assert "did you mean 'range'?" in error("motivation x = 0.5 rnage 0 .. 1;")
    assert "use '==' to compare" in error("mission M { A -> B when x = 1; }")
    assert "go outside the mission" in error("mission M { motivation x = 1; }")
    assert 'write the path in quotes' in error("import foo;")


def _expectations(path: Path) -> list[tuple[str, str, str]]:
    return re.findall(r"^// expect: (\d+):(\d+): (.*)$", path.read_text(), re.M)


LANGUAGE_CORPUS = sorted(p for p in BROKEN.glob("*.cdl") if p.name.startswith(("syntax_", "import_")))


@pytest.mark.parametrize("path", LANGUAGE_CORPUS, ids=lambda p: p.stem)
def test_broken_corpus_syntax_and_import_errors(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)
    shown = str(path.relative_to(REPO))
    with pytest.raises(BadInput) as e:
        load_program(shown)
    lines = [d.render() for d in e.value.diagnostics]
    expected = _expectations(path)
    assert expected, f"{shown} has no '// expect:' line"
    for line, col, message in expected:
        prefix = f"{shown}:{line}:{col}: error: "
        assert any(r.startswith(prefix) and message in r.splitlines()[0] for r in lines), "\n".join(lines)


def test_the_language_half_of_the_corpus_is_a_dozen_kinds() -> None:
    assert len(LANGUAGE_CORPUS) >= 12


def test_syntax_errors_of_several_statements_are_all_reported_once_each() -> None:
    text = ("motivation x = 0.5\n"            # 1: missing ';'
            "motivation y = 0.2;\n"
            "mission M {\n"
            "    start state A: Stop()\n"     # 4: missing ';'
            "    state B: Stop();\n"
            "    A -> B when t > 1 s\n"       # 6: missing ';'
            "    B -> A when true;\n"
            "}\n")
    with pytest.raises(BadInput) as e:
        parse(text, "three.cdl")
    spans = [(d.span.line, d.span.col) for d in e.value.diagnostics]
    assert spans == [(2, 1), (5, 5), (7, 5)]  # each where the parser saw the mistake, no cascades
    assert all(d.message.startswith("expected ';'") for d in e.value.diagnostics)
