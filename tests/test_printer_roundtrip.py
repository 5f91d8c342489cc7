"""Printing an AST and parsing it again gives the same AST; broken text never ends in a traceback."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
from mutation import mutate, tokens

from missionctl.diagnostics import BadInput
from missionctl.language import ast
from missionctl.language.parser import KEYWORDS, MAX_SYNTAX_ERRORS, parse
from missionctl.language.printer import format_action, format_expr, format_module
from missionctl.units import UNITS

REPO = Path(__file__).parent.parent
SHIPPED = sorted([*REPO.glob("missions/*.cdl"), *REPO.glob("behaviors/*.cdl")])

names = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,5}", fullmatch=True).filter(lambda n: n not in KEYWORDS)
numbers = st.builds(
    ast.Number,
    st.one_of(st.integers(-10**6, 10**6).map(float),
              st.floats(-1e9, 1e9, allow_nan=False, allow_infinity=False)),
    st.one_of(st.none(), st.sampled_from(sorted(UNITS))))
strings = st.builds(ast.String, st.text(st.characters(blacklist_categories=("Cs",)), max_size=12))
leaves = st.one_of(numbers, strings, st.builds(ast.Bool, st.booleans()), st.builds(ast.Name, names))
OPS = ["or", "and", "<", "<=", ">", ">=", "==", "!=", "+", "-", "*", "/"]


def _compound(inner: st.SearchStrategy[ast.Expr]) -> st.SearchStrategy[ast.Expr]:
    return st.one_of(
        st.builds(ast.Binary, st.sampled_from(OPS), inner, inner),
        st.builds(ast.Unary, st.just("not"), inner),
        # "-3" is the number -3, so a negation of a literal number is not something parse() makes
        st.builds(ast.Unary, st.just("-"), inner.filter(lambda e: not isinstance(e, ast.Number))),
        st.builds(ast.PointLit, inner, inner),
        st.builds(ast.Call, names, st.lists(inner, max_size=3).map(tuple),
                  st.lists(st.tuples(names, inner), max_size=2).map(tuple)),
    )


exprs = st.recursive(leaves, _compound, max_leaves=12)
actions = st.one_of(
    st.builds(ast.Assign, names, st.sampled_from(["+=", "-=", "="]), exprs),
    st.builds(ast.Say, exprs),
    st.builds(ast.Outcome, names))
action_lists = st.lists(actions, max_size=3).map(tuple)
name_lists = st.lists(names, min_size=1, max_size=3).map(tuple)
params = st.lists(st.builds(ast.Param, names, st.one_of(st.none(), exprs), st.booleans()), max_size=3).map(tuple)
calls = st.builds(ast.Call, names, st.lists(exprs, max_size=2).map(tuple),
                  st.lists(st.tuples(names, exprs), max_size=1).map(tuple))


@st.composite
def triggers(draw: st.DrawFn) -> ast.TriggerDecl:
    ps = draw(params)
    return ast.TriggerDecl(draw(names), ps, draw(exprs), draw(action_lists), has_params=bool(ps) or draw(st.booleans()))


@st.composite
def assemblages(draw: st.DrawFn) -> ast.AssemblageDecl:
    ps = draw(params)
    members = draw(st.lists(st.builds(ast.Member, calls, st.one_of(st.none(), exprs)), max_size=3))
    return ast.AssemblageDecl(draw(names), ps, tuple(members), has_params=bool(ps) or draw(st.booleans()))


state_items = st.one_of(
    st.builds(ast.OnEnter, action_lists), st.builds(ast.OnExit, action_lists),
    st.builds(ast.Every, exprs, action_lists), st.builds(ast.Reaction, exprs, action_lists))


@st.composite
def states(draw: st.DrawFn) -> ast.StateDecl:
    items = tuple(draw(st.lists(state_items, max_size=2)))
    return ast.StateDecl(draw(names), draw(st.booleans()), draw(st.booleans()), draw(st.one_of(st.none(), calls)),
                         items, has_body=bool(items) or draw(st.booleans()))


@st.composite
def transitions(draw: st.DrawFn) -> ast.Transition:
    body = draw(action_lists)
    return ast.Transition(draw(st.one_of(st.just(("any",)), name_lists)),
                          draw(st.one_of(st.just("previous"), names)), draw(exprs), body,
                          has_body=bool(body) or draw(st.booleans()))


strategies = st.one_of(st.builds(ast.Strategy, st.just("state"), names),
                       st.sampled_from([ast.Strategy("localize"), ast.Strategy("replan")]))


@st.composite
def exceptions(draw: st.DrawFn) -> ast.ExceptionDecl:
    chain = tuple(draw(st.lists(strategies, min_size=1, max_size=3)))
    return ast.ExceptionDecl(draw(names), draw(exprs), draw(st.one_of(st.just(()), name_lists)), chain)


missions = st.builds(ast.MissionDecl, names, st.lists(
    st.one_of(states(), transitions(), exceptions(), st.builds(ast.Reaction, exprs, action_lists),
              st.builds(ast.Setting, names, exprs)),
    max_size=5).map(tuple))
items = st.one_of(
    st.builds(ast.Import, st.text(st.characters(blacklist_categories=("Cs",)), max_size=10)),
    st.builds(ast.MotivationDecl, names, exprs, st.one_of(st.none(), st.tuples(exprs, exprs))),
    st.builds(ast.ProcessDecl, names, exprs, st.one_of(st.just(()), name_lists), action_lists),
    st.builds(ast.Reaction, exprs, action_lists), triggers(), assemblages(), missions)
modules = st.builds(ast.Module, st.just("gen.cdl"), st.lists(items, max_size=4).map(tuple))


@settings(max_examples=100, deadline=None)
@given(modules)
def test_print_then_parse_gives_the_same_ast(module: ast.Module) -> None:
    text = format_module(module)
    again = parse(text, "printed.cdl")
    assert again == module, text
    assert format_module(again) == text


@settings(max_examples=150, deadline=None)
@given(exprs)
def test_expressions_print_with_only_the_parentheses_they_need(e: ast.Expr) -> None:
    text = format_expr(e)
    assert parse(f"motivation x = {text};").items[0].initial == e, text


def test_shipped_missions_and_behaviors_round_trip() -> None:
    assert SHIPPED, "no shipped .cdl files found"
    for path in SHIPPED:
        module = parse(path.read_text(encoding="utf-8"), str(path))
        assert parse(format_module(module)) == module, path


def test_printer_reads_like_the_spec() -> None:
    rate = ast.Binary("-", ast.Number(0.5), ast.Binary("*", ast.Number(0.5), ast.Call("cos", (
        ast.Binary("/", ast.Binary("*", ast.Binary("*", ast.Number(2), ast.Name("pi")), ast.Name("clock")),
                   ast.Number(24, "h")),))))
    assert format_expr(rate) == "0.5 - 0.5 * cos(2 * pi * clock / 24 h)"
    assert format_expr(ast.Binary("-", ast.Name("a"), ast.Binary("-", ast.Name("b"), ast.Name("c")))) == "a - (b - c)"
    assert format_expr(ast.Unary("not", ast.Binary("or", ast.Name("a"), ast.Name("b")))) == "not (a or b)"
    assert format_expr(ast.Call("MoveToGoal", (ast.Waypoint(),))) == "MoveToGoal(<waypoint>)"
    assert format_action(ast.Say(ast.String('say "hi"'))) == 'say "say \\"hi\\"";'


@st.composite
def mutated(draw: st.DrawFn) -> str:
    """A shipped or spec-like file with tokens deleted, duplicated or swapped."""
    path = draw(st.sampled_from(SHIPPED))
    return " ".join(mutate(draw, tokens(path.read_text(encoding="utf-8")), 4))


@settings(max_examples=200, deadline=None)
@given(mutated())
def test_mutated_sources_give_an_ast_or_located_errors(text: str) -> None:
    try:
        module = parse(text, "mutant.cdl")
    except BadInput as e:
        assert 1 <= len(e.diagnostics) <= MAX_SYNTAX_ERRORS
        lines = [d.span.line for d in e.diagnostics]
        assert lines == sorted(lines)  # in the order of the file, each a separate mistake
        for d in e.diagnostics:
            assert d.span is not None and d.span.path == "mutant.cdl"
            assert 1 <= d.span.line <= text.count("\n") + 1
            assert "Traceback" not in d.render({"mutant.cdl": text})
        return
    assert parse(format_module(module)) == module
