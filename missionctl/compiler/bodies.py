"""Triggers and assemblages: each body checked once, its parameters inferred, and behaviors bound.

Triggers and assemblages of the main file are checked where they are
declared; those of imported files (the behavior library) when first used, so
a library trigger that reads a motivation (``DetectSoundMotivated`` reads
``curiosity``) costs nothing to a mission that does not use it, and an error
inside one says which use brought it. A body that uses itself is refused (the
FSA writes triggers and assemblages out where they are used). An assemblage
has at most one planned parameter: a behavior follows one plan.
"""

from __future__ import annotations

from dataclasses import replace

from missionctl.compiler import types as ty
from missionctl.compiler.builtins import BUILTINS, SCHEMAS
from missionctl.compiler.checker import Checker, ParamInfo, Scope
from missionctl.compiler.inference import arguments, bound_arguments, builtin_call, expect, expr, type_error
from missionctl.compiler.names import builtin_kind
from missionctl.compiler.statements import condition, effects
from missionctl.compiler.types import NUMBER, POINT, UNKNOWN
from missionctl.diagnostics import Span, did_you_mean
from missionctl.language import ast
from missionctl.language.limits import MAX_DEPTH


def ensure_checked(ck: Checker, name: str, used_at: Span | None) -> bool:
    """Check a trigger or assemblage body once; False while it is being checked (a cycle)."""
    if name in ck.checking:
        chain = " -> ".join(ck.checking[ck.checking.index(name):] + [name])
        ck.error(f"'{name}' uses itself ({chain}): triggers and assemblages cannot be recursive", used_at)
        return False
    if name in ck.checked:
        return True
    ck.checked.add(name)
    ck.checking.append(name)
    before = len(ck.a.diagnostics)
    entry, outer = ck.level, ck.deepest
    ck.deepest = entry
    try:
        if name in ck.a.triggers:
            trigger(ck, ck.a.triggers[name])
        else:
            assemblage(ck, ck.a.assemblages[name])
    finally:
        ck.checking.pop()
    ck.heights[name] = ck.deepest - entry
    ck.deepest = max(outer, ck.deepest)
    if used_at is not None:  # a library declaration: say which use of it brought the error
        ck.a.diagnostics[before:] = [
            replace(d, hint=d.hint or f"in {name}, used at {used_at}")
            if d.span is not None and d.span.path != used_at.path else d for d in ck.a.diagnostics[before:]]
    return True


def parameters(ck: Checker, owner: str, params: tuple[ast.Param, ...], may_plan: bool) -> dict[str, ParamInfo]:
    """A body's parameters, each typed by its default where it has one (planned ones are points)."""
    infos: dict[str, ParamInfo] = {}
    planned = 0
    for p in params:
        where = p.span_of("name")
        if p.name in infos:
            ck.error(f"parameter '{p.name}' appears twice in {owner}", where)
            continue
        info = ParamInfo(p)
        if p.planned:
            planned += 1
            if not may_plan:
                ck.error(f"only an assemblage's parameter can be planned (in trigger {owner})", where)
            elif planned > 1:
                ck.error(f"{owner} has a second planned parameter; the planner fills in only one goal", where)
            info.type = POINT
        if p.default is not None:
            t = expr(ck, p.default, None, info.type if p.planned else None)
            if p.planned and not ty.compatible(t, POINT):
                type_error(ck, p.default, t, POINT, f"the planned parameter '{p.name}'")
            info.type = POINT if p.planned else t
        infos[p.name] = info
    ck.a.params[owner] = infos
    return infos


def trigger(ck: Checker, d: ast.TriggerDecl) -> None:
    scope = parameters(ck, d.name, d.params, may_plan=False)
    condition(ck, d.condition, scope, f"trigger {d.name}")
    effects(ck, d.effects, scope, f"trigger {d.name}")


def assemblage(ck: Checker, d: ast.AssemblageDecl) -> None:
    scope = parameters(ck, d.name, d.params, may_plan=True)
    own_planned = next((p.name for p in d.params if p.planned), None)
    other_goal: ast.Member | None = None
    for m in d.members:
        planned_arg = behavior_call(ck, m.call, scope, inside=d.name)
        if planned_arg is not None and not (isinstance(planned_arg, ast.Name) and planned_arg.id == own_planned):
            if own_planned is not None:
                ck.error(f"{m.call.func}'s planned goal must be {d.name}'s planned parameter "
                         f"'{own_planned}': a behavior follows one plan", planned_arg.span)
            elif other_goal is not None:
                ck.error(f"a second planned goal in {d.name} (the first is {other_goal.call.func}'s, "
                         f"line {other_goal.span.line if other_goal.span else '?'}): a behavior follows "
                         f"one plan", m.call.span)
            else:
                other_goal = m
        if m.weight is not None:
            expect(ck, m.weight, NUMBER, scope, "a member's weight")


def behavior_call(ck: Checker, call: ast.Call, scope: Scope, inside: str | None = None) -> ast.Expr | None:
    """Check a state's behavior or an assemblage member; returns the argument of its planned parameter."""
    ck.level += 1
    try:
        return _behavior(ck, call, scope, inside)
    finally:
        ck.level -= 1


def _behavior(ck: Checker, call: ast.Call, scope: Scope, inside: str | None) -> ast.Expr | None:
    name = call.func
    where = call.span_of("func") if call.parts.get("func") else call.span
    if ck.level > MAX_DEPTH:
        ck.too_deep(where)
        return None
    ck.deepest = max(ck.deepest, ck.level)
    if name in ck.a.assemblages and name != inside:
        if not ensure_checked(ck, name, where) or not ck.reach(name, where):
            return None
        params = ck.a.params.get(name, {})
        bound = arguments(ck, call, list(params), {p: i.param.default is not None for p, i in params.items()})
        bound_arguments(ck, name, bound, params, scope)
        planned = next((p for p, i in params.items() if i.param.planned), None)
        return bound.get(planned) if planned else None
    if name in SCHEMAS:
        builtin_call(ck, call, SCHEMAS[name], scope)
        return None
    if name == inside:
        ck.error(f"'{name}' uses itself: an assemblage cannot contain itself", where)
    elif name in ck.a.triggers:
        ck.error(f"'{name}' is a trigger, not a behavior: use it in a `when` condition", where)
    elif name in BUILTINS:
        ck.error(f"'{name}' is a built-in {builtin_kind(BUILTINS[name])}, not a motor schema", where)
    else:
        known = [*ck.a.assemblages, *SCHEMAS]
        ck.error(f"unknown assemblage or motor schema '{name}'", where,
                 did_you_mean(name, known) or f"motor schemas: {', '.join(SCHEMAS)}")
    for arg in [*call.args, *(v for _, v in call.kwargs)]:
        expr(ck, arg, scope, UNKNOWN)
    return None
