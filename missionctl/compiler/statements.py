"""Motivations, processes, actions and reactions: what changes motivations, and when.

A motivation's range and initial value, a process's period and an ``every``'s
are constants, known before a run. Only motivations can be written; triggers
and processes only change motivations (``say`` and ``outcome`` belong to
states, transitions and reactions).
"""

from __future__ import annotations

from missionctl.compiler import types as ty
from missionctl.compiler.checker import Checker, Scope, fmt
from missionctl.compiler.folding import const_value, is_zero
from missionctl.compiler.inference import expect, expr, type_error
from missionctl.compiler.names import describe
from missionctl.compiler.types import BOOL, DURATION, NUMBER, STRING, Type
from missionctl.diagnostics import did_you_mean
from missionctl.events import RUN_OUTCOMES
from missionctl.language import ast


def motivation(ck: Checker, m: ast.MotivationDecl) -> None:
    """A motivation's range and initial value, into the analysis (initial clamped into the range)."""
    lo, hi = 0.0, 1.0
    if m.range is not None:
        got = [constant(ck, e, NUMBER, "a motivation's range") for e in m.range]
        if got[0] is not None and got[1] is not None:
            if got[0] >= got[1]:
                ck.error(f"empty range {fmt(got[0])} .. {fmt(got[1])}: the low end must be below the "
                         f"high end", m.range[0].span)
            else:
                lo, hi = got[0], got[1]
    initial = constant(ck, m.initial, NUMBER, "a motivation's initial value")
    if initial is not None and not lo <= initial <= hi:
        ck.error(f"initial value {fmt(initial)} of '{m.name}' is outside its range {fmt(lo)} .. {fmt(hi)}",
                 m.initial.span)
        initial = min(max(initial, lo), hi)
    ck.a.motivations[m.name] = (m, initial if initial is not None else lo, lo, hi)


def constant(ck: Checker, e: ast.Expr, want: Type, what: str) -> float | None:
    """A compile-time constant of type ``want`` (periods, ranges, initial values)."""
    t = expr(ck, e, None, want)
    if not ty.compatible(t, want) and not (is_zero(e) and want.is_quantity):
        type_error(ck, e, t, want, what)
        return None
    v = const_value(e)
    if v is None or isinstance(v, bool):
        if not t.is_unknown:
            ck.error(f"{what} must be a constant, such as {ty.example(want) or '0.5'}", e.span)
        return None
    return float(v)


def duration(ck: Checker, e: ast.Expr, what: str) -> None:
    """A period: a constant duration, longer than 0 s."""
    v = constant(ck, e, DURATION, what)
    if v is not None and v <= 0:
        ck.error(f"{what} must be longer than 0 s", e.span)


def process(ck: Checker, p: ast.ProcessDecl) -> None:
    duration(ck, p.period, f"the period of process {p.name}")
    state_list(ck, p.during, p, "during")
    effects(ck, p.effects, None, f"process {p.name}")


def state_list(ck: Checker, names: tuple[str, ...], node: ast.Node, part: str) -> None:
    """``during`` names: states of the mission."""
    if ck.a.mission is None:
        return
    for i, name in enumerate(names):
        if name not in ck.a.states:
            ck.error(f"unknown state '{name}'", node.span_of(part, i), did_you_mean(name, ck.a.states))


def effects(ck: Checker, actions_: tuple[ast.Action, ...], scope: Scope, owner: str) -> None:
    """The actions of a trigger or a process: changes of motivations only."""
    for act in actions_:
        if not isinstance(act, ast.Assign):
            word = "say" if isinstance(act, ast.Say) else "outcome"
            ck.error(f"`{word}` is not a motivation effect: {owner} may only change motivations "
                     f"(say and outcome belong in states, transitions and reactions)", act.span)
    actions(ck, actions_, scope)


def actions(ck: Checker, actions_: tuple[ast.Action, ...], scope: Scope) -> None:
    for act in actions_:
        if isinstance(act, ast.Assign):
            assign(ck, act, scope)
        elif isinstance(act, ast.Say):
            expect(ck, act.text, STRING, scope, "say")
        elif isinstance(act, ast.Outcome) and act.name in RUN_OUTCOMES:
            ck.error(f"`outcome {act.name};`: '{act.name}' is the run's own outcome when {RUN_OUTCOMES[act.name]}, "
                     "so batch could not tell them apart", act.span, "name the mission's outcome otherwise")


def assign(ck: Checker, act: ast.Assign, scope: Scope) -> None:
    name, where = act.target, act.span_of("target")
    if name not in ck.a.motivations:
        what = describe(ck, name, scope)
        if what:
            ck.error(f"only motivations can be written: '{name}' is {what}", where)
        else:
            ck.error(f"unknown motivation '{name}'", where,
                     did_you_mean(name, ck.a.motivations) or f"declare it: `motivation {name} = 0.5;`")
    expect(ck, act.value, NUMBER, scope, f"a change of '{name}'")


def reaction(ck: Checker, r: ast.Reaction, scope: Scope) -> None:
    condition(ck, r.condition, scope, "a reaction")
    actions(ck, r.actions, scope)


def condition(ck: Checker, e: ast.Expr, scope: Scope, what: str) -> None:
    expect(ck, e, BOOL, scope, f"the condition of {what}")
