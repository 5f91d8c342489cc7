"""Semantic analysis: names, types and units, calls, the FSA's rules, and warnings.

It walks a loaded program once and collects every error it finds (a user
fixes a file in one pass, not one error per run), then the warnings a mission
author wants to hear about: states nothing reaches, non-terminal dead ends,
transitions an earlier one shadows, thresholds a motivation can never cross.

Declarations of all files form one namespace. Triggers and assemblages of the
main file are checked where they are declared; those of imported files (the
behavior library) when first used, so a library trigger that reads a
motivation (``DetectSoundMotivated`` reads ``curiosity``) costs nothing to a
mission that does not use it. Trigger and assemblage parameters are untyped in
the syntax: each takes the type of its default, or of the first place its body
uses it (``at_goal(goal, ...)`` makes ``goal`` a point).

It keeps to the language's limits (``language.limits``) as it goes: it counts
the levels it is inside, the triggers and assemblages it checks on their first
use included, and knows how deep each one goes written out, so no use nests
deeper than MAX_DEPTH (nor does the walk); it folds constant arithmetic, so a
division by a constant zero or a constant that overflows is an error where it
is written (it would stop every run that reaches it); and it counts the
FSA's edges (``any`` expanded, exceptions once per state they guard) and its
exceptions, which later steps compare in pairs.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import Any

from missionctl.compiler import types as ty
from missionctl.compiler.builtins import BUILTINS, CLASS, ROOM, SAME, SCHEMAS, SETTINGS, SYMBOL, TRIG, Builtin
from missionctl.compiler.fsa import guarded
from missionctl.compiler.types import BOOL, DURATION, LENGTH, NUMBER, POINT, STRING, UNKNOWN, Type
from missionctl.diagnostics import Diagnostic, Span, did_you_mean
from missionctl.language import ast
from missionctl.language.limits import LIMITS_HINT, MAX_DEPTH, MAX_EDGES, MAX_EXCEPTIONS
from missionctl.units import dimension

#: what the language calls each kind of declaration, for messages
_KIND = {ast.MotivationDecl: "motivation", ast.ProcessDecl: "process", ast.TriggerDecl: "trigger",
         ast.AssemblageDecl: "assemblage", ast.MissionDecl: "mission"}


@dataclass
class ParamInfo:
    """A trigger or assemblage parameter and the type inferred for it so far."""

    param: ast.Param
    type: Type = UNKNOWN
    symbol: str | None = None  # SYMBOL, ROOM or CLASS when the body passes it on as a bare name


@dataclass
class Analysis:
    """What the lowering needs: the resolved namespace, and every diagnostic found."""

    program: Any
    floor_map: Any = None
    diagnostics: list[Diagnostic] = field(default_factory=list)
    motivations: dict[str, tuple[ast.MotivationDecl, float, float, float]] = field(default_factory=dict)
    triggers: dict[str, ast.TriggerDecl] = field(default_factory=dict)
    assemblages: dict[str, ast.AssemblageDecl] = field(default_factory=dict)
    processes: list[ast.ProcessDecl] = field(default_factory=list)
    reactions: list[ast.Reaction] = field(default_factory=list)
    mission: ast.MissionDecl | None = None
    states: dict[str, ast.StateDecl] = field(default_factory=dict)
    places: dict[str, None] = field(default_factory=dict)  # map places used, in order of first use
    params: dict[str, dict[str, ParamInfo]] = field(default_factory=dict)  # decl name -> its parameters

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.is_error]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if not d.is_error]


def analyse(program: Any, floor_map: Any = None) -> Analysis:
    """Check a loaded program (``language.imports.Program``); diagnostics in file order."""
    checker = _Checker(Analysis(program, floor_map))
    checker.run()
    a = checker.a
    seen: set[tuple[Any, str]] = set()
    unique = []
    for d in a.diagnostics:
        if (d.span, d.message) not in seen:
            seen.add((d.span, d.message))
            unique.append(d)
    order = {m.path: i for i, m in enumerate(program.modules)}
    a.diagnostics = sorted(unique, key=lambda d: (order.get(d.span.path, -1), d.span.line, d.span.col)
                           if d.span else (-2, 0, 0))
    return a


def bind(call: ast.Call, names: list[str]) -> tuple[dict[str, ast.Expr], list[tuple[str, Span | None]]]:
    """Match a call's arguments to parameter ``names``: (name -> argument, problems with where)."""
    bound: dict[str, ast.Expr] = {}
    problems: list[tuple[str, Span | None]] = []
    for i, arg in enumerate(call.args):
        if i < len(names):
            bound[names[i]] = arg
        else:
            problems.append((f"{call.func}() takes {_count(len(names), 'argument')}, got {len(call.args)}",
                             arg.span))
            break
    for i, (key, arg) in enumerate(call.kwargs):
        where = call.span_of("kwargs", i) if call.parts.get("kwargs") else arg.span
        if key not in names:
            hint = did_you_mean(key, names)
            problems.append((f"{call.func}() has no parameter '{key}'"
                             + (f" ({hint})" if hint else f" (its parameters: {', '.join(names) or 'none'})"),
                             where))
        elif key in bound:
            problems.append((f"{call.func}() got '{key}' twice", where))
        else:
            bound[key] = arg
    return bound, problems


def const_value(e: ast.Expr) -> float | bool | None:
    """The value of a constant expression in SI (``0.5``, ``10 s``, ``-0.5 * pi``), else None."""
    if isinstance(e, ast.Number):
        return e.si
    if isinstance(e, ast.Bool):
        return e.value
    if isinstance(e, ast.Name) and e.id == "pi":
        return math.pi
    if isinstance(e, ast.Unary):
        v = const_value(e.operand)
        if v is None:
            return None
        return (not v) if e.op == "not" else -v
    if isinstance(e, ast.Binary):
        a, b = const_value(e.left), const_value(e.right)
        if a is None or b is None:
            return None
        try:
            return _BINARY[e.op](a, b)
        except (ZeroDivisionError, KeyError, TypeError):
            return None
    if isinstance(e, ast.Call) and e.func in _FUNCTIONS and not e.kwargs:
        args = [const_value(x) for x in e.args]
        if any(v is None for v in args):
            return None
        try:
            return _FUNCTIONS[e.func](*args)
        except (TypeError, ValueError, OverflowError):
            return None
    return None


_BINARY: dict[str, Any] = {
    "+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b, "/": lambda a, b: a / b,
    "<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
    "==": lambda a, b: a == b, "!=": lambda a, b: a != b,
    "and": lambda a, b: bool(a) and bool(b), "or": lambda a, b: bool(a) or bool(b)}
_FUNCTIONS: dict[str, Any] = {"sin": math.sin, "cos": math.cos, "exp": math.exp, "abs": abs, "min": min,
                              "max": max, "clamp": lambda x, lo, hi: min(max(x, lo), hi)}


def children(e: ast.Expr) -> Iterator[ast.Expr]:
    """The sub-expressions of ``e``."""
    if isinstance(e, ast.Unary):
        yield e.operand
    elif isinstance(e, ast.Binary):
        yield e.left
        yield e.right
    elif isinstance(e, ast.PointLit):
        yield e.x
        yield e.y
    elif isinstance(e, ast.Call):
        yield from e.args
        yield from (v for _, v in e.kwargs)


def _count(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}" if n else f"no {word}s"


def _is_zero(e: ast.Expr) -> bool:
    """A bare ``0``: it stands for zero of any quantity (``sound_bearing > 0``)."""
    return isinstance(e, ast.Number) and e.unit is None and e.value == 0


class _Checker:
    def __init__(self, a: Analysis):
        self.a = a
        self.sources: dict[str, str] = getattr(a.program, "sources", {}) or {}
        self.main_path: str = a.program.main.path
        self.checked: set[str] = set()  # triggers / assemblages whose bodies were checked
        self.checking: list[str] = []  # the chain being checked, for cycles
        self.level = 0  # how many expressions, triggers and assemblages the walk is inside
        self.deepest = 0  # the deepest level reached since the trigger or assemblage being checked began
        self.heights: dict[str, int] = {}  # trigger or assemblage -> the levels it adds where it is used
        self.consts: dict[int, tuple[ast.Expr, float]] = {}  # id -> (node, its value): constant arithmetic
        self.entered: set[str | None] | None = None  # states something enters (for `previous`), when asked
        self.decl_at: dict[str, Span | None] = {}
        self.lines: dict[str, list[str]] = {}  # path -> its lines, for the source line of a diagnostic

    # ------------------------------------------------------------ diagnostics
    def error(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self._add(message, span, hint, "error")

    def warn(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self._add(message, span, hint, "warning")

    def _add(self, message: str, span: Span | None, hint: str | None, severity: str) -> None:
        line = None
        if span is not None and span.path in self.sources:
            if span.path not in self.lines:
                self.lines[span.path] = self.sources[span.path].splitlines()
            lines = self.lines[span.path]
            line = lines[span.line - 1] if 0 < span.line <= len(lines) else None
        if span is None:
            span = Span(self.main_path, 1, 1)
        self.a.diagnostics.append(Diagnostic(message, span, severity, hint, line))

    # -------------------------------------------------------------- the walk
    def run(self) -> None:
        self.declare()
        for decl, *_ in list(self.a.motivations.values()):
            self.motivation(decl)
        for decl in list(self.a.triggers.values()) + list(self.a.assemblages.values()):
            if decl.span is None or decl.span.path == self.main_path:
                self.ensure_checked(decl.name, None)
        for p in self.a.processes:
            self.process(p)
        for r in self.a.reactions:
            self.reaction(r, None)
        if self.a.mission is not None:
            self.mission(self.a.mission)

    def declare(self) -> None:
        missions: list[ast.MissionDecl] = []
        for module in self.a.program.modules:
            for item in module.items:
                if isinstance(item, ast.Import):
                    continue
                if isinstance(item, ast.Reaction):
                    self.a.reactions.append(item)
                    continue
                if isinstance(item, ast.MissionDecl):
                    missions.append(item)
                    continue
                self.declare_name(item)
        if not missions:
            self.error("no mission in this file: declare one with `mission NAME { ... }`",
                       Span(self.main_path, 1, 1))
        for extra in missions[1:]:
            self.error(f"a second mission '{extra.name}': a file compiles to exactly one mission "
                       f"('{missions[0].name}' is declared at {missions[0].span})", extra.span_of("name"))
        if missions:
            self.a.mission = missions[0]
            for s in missions[0].states:
                if s.name in self.a.states:
                    self.error(f"state '{s.name}' is declared twice (first at {self.a.states[s.name].span})",
                               s.span_of("name"))
                else:
                    self.a.states[s.name] = s

    def declare_name(self, item: Any) -> None:
        name, where = item.name, item.span_of("name")
        kind = _KIND[type(item)]
        if name in BUILTINS and not (kind == "assemblage" and name in SCHEMAS):
            self.error(f"'{name}' is a built-in {_builtin_kind(BUILTINS[name])}; choose another name for "
                       f"this {kind}", where)
            return
        if name in self.decl_at:
            self.error(f"'{name}' is already declared at {self.decl_at[name]}", where)
            return
        self.decl_at[name] = item.span
        if isinstance(item, ast.MotivationDecl):
            self.a.motivations[name] = (item, 0.0, 0.0, 1.0)
        elif isinstance(item, ast.ProcessDecl):
            self.a.processes.append(item)
        elif isinstance(item, ast.TriggerDecl):
            self.a.triggers[name] = item
        elif isinstance(item, ast.AssemblageDecl):
            self.a.assemblages[name] = item

    # ------------------------------------------------------------ motivations
    def motivation(self, m: ast.MotivationDecl) -> None:
        lo, hi = 0.0, 1.0
        if m.range is not None:
            got = [self.constant(e, NUMBER, "a motivation's range") for e in m.range]
            if got[0] is not None and got[1] is not None:
                if got[0] >= got[1]:
                    self.error(f"empty range {_fmt(got[0])} .. {_fmt(got[1])}: the low end must be below the "
                               f"high end", m.range[0].span)
                else:
                    lo, hi = got[0], got[1]
        initial = self.constant(m.initial, NUMBER, "a motivation's initial value")
        if initial is not None and not lo <= initial <= hi:
            self.error(f"initial value {_fmt(initial)} of '{m.name}' is outside its range {_fmt(lo)} .. {_fmt(hi)}",
                       m.initial.span)
            initial = min(max(initial, lo), hi)
        self.a.motivations[m.name] = (m, initial if initial is not None else lo, lo, hi)

    def constant(self, e: ast.Expr, want: Type, what: str) -> float | None:
        """A compile-time constant of type ``want`` (periods, ranges, initial values)."""
        t = self.expr(e, None, want)
        if not ty.compatible(t, want) and not (_is_zero(e) and want.is_quantity):
            self.type_error(e, t, want, what)
            return None
        v = const_value(e)
        if v is None or isinstance(v, bool):
            if not t.is_unknown:
                self.error(f"{what} must be a constant, such as {ty.example(want) or '0.5'}", e.span)
            return None
        return float(v)

    def duration(self, e: ast.Expr, what: str) -> None:
        v = self.constant(e, DURATION, what)
        if v is not None and v <= 0:
            self.error(f"{what} must be longer than 0 s", e.span)

    # ------------------------------------------------------ triggers & assemblages
    def ensure_checked(self, name: str, used_at: Span | None) -> bool:
        """Check a trigger or assemblage body once; False while it is being checked (a cycle)."""
        if name in self.checking:
            chain = " -> ".join(self.checking[self.checking.index(name):] + [name])
            self.error(f"'{name}' uses itself ({chain}): triggers and assemblages cannot be recursive", used_at)
            return False
        if name in self.checked:
            return True
        self.checked.add(name)
        self.checking.append(name)
        before = len(self.a.diagnostics)
        entry, outer = self.level, self.deepest
        self.deepest = entry
        try:
            if name in self.a.triggers:
                self.trigger(self.a.triggers[name])
            else:
                self.assemblage(self.a.assemblages[name])
        finally:
            self.checking.pop()
        self.heights[name] = self.deepest - entry
        self.deepest = max(outer, self.deepest)
        if used_at is not None:  # a library declaration: say which use of it brought the error
            self.a.diagnostics[before:] = [
                replace(d, hint=d.hint or f"in {name}, used at {used_at}")
                if d.span is not None and d.span.path != used_at.path else d for d in self.a.diagnostics[before:]]
        return True

    def reach(self, name: str, where: Span | None) -> bool:
        """A use of trigger or assemblage ``name`` here, written out: within MAX_DEPTH? (an error if not)."""
        level = self.level + self.heights.get(name, 0)
        if level > MAX_DEPTH:
            self.error(f"nested too deeply: '{name}' written out here would nest {level} levels deep, more than "
                       f"{MAX_DEPTH}", where, LIMITS_HINT)
            return False
        self.deepest = max(self.deepest, level)
        return True

    def too_deep(self, span: Span | None) -> None:
        """The walk reached MAX_DEPTH inside the triggers and assemblages being checked."""
        chain = self.checking if len(self.checking) <= 6 else [*self.checking[:3], "...", *self.checking[-2:]]
        self.error(f"nested too deeply: written out, {' -> '.join(chain) or 'this'} nest more than {MAX_DEPTH} "
                   "levels of operators, calls, triggers and assemblages", span, LIMITS_HINT)

    def parameters(self, owner: str, params: tuple[ast.Param, ...], may_plan: bool) -> dict[str, ParamInfo]:
        infos: dict[str, ParamInfo] = {}
        planned = 0
        for p in params:
            where = p.span_of("name")
            if p.name in infos:
                self.error(f"parameter '{p.name}' appears twice in {owner}", where)
                continue
            info = ParamInfo(p)
            if p.planned:
                planned += 1
                if not may_plan:
                    self.error(f"only an assemblage's parameter can be planned (in trigger {owner})", where)
                elif planned > 1:
                    self.error(f"{owner} has a second planned parameter; the planner fills in only one goal",
                               where)
                info.type = POINT
            if p.default is not None:
                t = self.expr(p.default, None, info.type if p.planned else None)
                if p.planned and not ty.compatible(t, POINT):
                    self.type_error(p.default, t, POINT, f"the planned parameter '{p.name}'")
                info.type = POINT if p.planned else t
            infos[p.name] = info
        self.a.params[owner] = infos
        return infos

    def trigger(self, d: ast.TriggerDecl) -> None:
        scope = self.parameters(d.name, d.params, may_plan=False)
        self.condition(d.condition, scope, f"trigger {d.name}")
        self.effects(d.effects, scope, f"trigger {d.name}")

    def assemblage(self, d: ast.AssemblageDecl) -> None:
        scope = self.parameters(d.name, d.params, may_plan=True)
        own_planned = next((p.name for p in d.params if p.planned), None)
        other_goal: ast.Member | None = None
        for m in d.members:
            planned_arg = self.behavior_call(m.call, scope, inside=d.name)
            if planned_arg is not None and not (isinstance(planned_arg, ast.Name) and planned_arg.id == own_planned):
                if own_planned is not None:
                    self.error(f"{m.call.func}'s planned goal must be {d.name}'s planned parameter "
                               f"'{own_planned}': a behavior follows one plan", planned_arg.span)
                elif other_goal is not None:
                    self.error(f"a second planned goal in {d.name} (the first is {other_goal.call.func}'s, "
                               f"line {other_goal.span.line if other_goal.span else '?'}): a behavior follows "
                               f"one plan", m.call.span)
                else:
                    other_goal = m
            if m.weight is not None:
                self.expect(m.weight, NUMBER, scope, "a member's weight")

    def behavior_call(self, call: ast.Call, scope: dict[str, ParamInfo] | None,
                      inside: str | None = None) -> ast.Expr | None:
        """Check a state's behavior or an assemblage member; returns the argument of its planned parameter."""
        self.level += 1
        try:
            return self.behavior(call, scope, inside)
        finally:
            self.level -= 1

    def behavior(self, call: ast.Call, scope: dict[str, ParamInfo] | None, inside: str | None) -> ast.Expr | None:
        name = call.func
        where = call.span_of("func") if call.parts.get("func") else call.span
        if self.level > MAX_DEPTH:
            self.too_deep(where)
            return None
        self.deepest = max(self.deepest, self.level)
        if name in self.a.assemblages and name != inside:
            if not self.ensure_checked(name, where) or not self.reach(name, where):
                return None
            params = self.a.params.get(name, {})
            bound = self.arguments(call, list(params), {p: i.param.default is not None for p, i in params.items()})
            self.bound_arguments(name, bound, params, scope)
            planned = next((p for p, i in params.items() if i.param.planned), None)
            return bound.get(planned) if planned else None
        if name in SCHEMAS:
            self.builtin_call(call, SCHEMAS[name], scope)
            return None
        if name == inside:
            self.error(f"'{name}' uses itself: an assemblage cannot contain itself", where)
        elif name in self.a.triggers:
            self.error(f"'{name}' is a trigger, not a behavior: use it in a `when` condition", where)
        elif name in BUILTINS:
            self.error(f"'{name}' is a built-in {_builtin_kind(BUILTINS[name])}, not a motor schema", where)
        else:
            known = [*self.a.assemblages, *SCHEMAS]
            self.error(f"unknown assemblage or motor schema '{name}'", where,
                       did_you_mean(name, known) or f"motor schemas: {', '.join(SCHEMAS)}")
        for arg in [*call.args, *(v for _, v in call.kwargs)]:
            self.expr(arg, scope, UNKNOWN)
        return None

    def arguments(self, call: ast.Call, names: list[str], has_default: dict[str, bool]) -> dict[str, ast.Expr]:
        bound, problems = bind(call, names)
        for message, where in problems:
            self.error(message, where or call.span)
        missing = [n for n in names if n not in bound and not has_default.get(n)]
        if missing and not problems:
            self.error(f"{call.func}() is missing its argument{'s' if len(missing) > 1 else ''} "
                       f"{', '.join(repr(m) for m in missing)}", call.span)
        return bound

    # ------------------------------------------------------------- statements
    def process(self, p: ast.ProcessDecl) -> None:
        self.duration(p.period, f"the period of process {p.name}")
        self.state_list(p.during, p, "during")
        self.effects(p.effects, None, f"process {p.name}")

    def state_list(self, names: tuple[str, ...], node: ast.Node, part: str) -> None:
        if self.a.mission is None:
            return
        for i, name in enumerate(names):
            if name not in self.a.states:
                self.error(f"unknown state '{name}'", node.span_of(part, i),
                           did_you_mean(name, self.a.states))

    def effects(self, actions: tuple[ast.Action, ...], scope: dict[str, ParamInfo] | None, owner: str) -> None:
        for act in actions:
            if not isinstance(act, ast.Assign):
                word = "say" if isinstance(act, ast.Say) else "outcome"
                self.error(f"`{word}` is not a motivation effect: {owner} may only change motivations "
                           f"(say and outcome belong in states, transitions and reactions)", act.span)
        self.actions(actions, scope)

    def actions(self, actions: tuple[ast.Action, ...], scope: dict[str, ParamInfo] | None) -> None:
        for act in actions:
            if isinstance(act, ast.Assign):
                self.assign(act, scope)
            elif isinstance(act, ast.Say):
                self.expect(act.text, STRING, scope, "say")

    def assign(self, act: ast.Assign, scope: dict[str, ParamInfo] | None) -> None:
        name, where = act.target, act.span_of("target")
        if name not in self.a.motivations:
            what = self.describe(name, scope)
            if what:
                self.error(f"only motivations can be written: '{name}' is {what}", where)
            else:
                self.error(f"unknown motivation '{name}'", where,
                           did_you_mean(name, self.a.motivations) or "declare it: `motivation "
                           f"{name} = 0.5;`")
        self.expect(act.value, NUMBER, scope, f"a change of '{name}'")

    def reaction(self, r: ast.Reaction, scope: dict[str, ParamInfo] | None) -> None:
        self.condition(r.condition, scope, "a reaction")
        self.actions(r.actions, scope)

    def condition(self, e: ast.Expr, scope: dict[str, ParamInfo] | None, what: str) -> None:
        self.expect(e, BOOL, scope, f"the condition of {what}")

    # ---------------------------------------------------------------- mission
    def mission(self, m: ast.MissionDecl) -> None:
        starts = [s for s in m.states if s.start]
        if not starts:
            self.error(f"mission {m.name} has no start state: mark one `start state NAME`", m.span_of("name"))
        for extra in starts[1:]:
            self.error(f"a second start state '{extra.name}' ('{starts[0].name}' is the start state): "
                       f"a mission has exactly one", extra.span_of("name"))
        self.counts(m)
        for s in m.states:
            if s.assemblage is not None:
                self.behavior_call(s.assemblage, None)
            for item in s.items:
                if isinstance(item, ast.Every):
                    self.duration(item.period, f"`every` in state {s.name}")
                    self.actions(item.actions, None)
                elif isinstance(item, ast.Reaction):
                    self.reaction(item, None)
                else:
                    self.actions(item.actions, None)
        for t in m.transitions:
            self.transition(t)
        names: dict[str, ast.ExceptionDecl] = {}
        for x in m.exceptions:
            if x.name in names:
                self.error(f"exception '{x.name}' is declared twice (first at {names[x.name].span})",
                           x.span_of("name"))
            names[x.name] = x
            self.exception(x)
        for r in m.reactions:
            self.reaction(r, None)
        self.settings(m.settings)
        if starts and not any(d.is_error for d in self.a.diagnostics):
            self.graph_warnings(m, starts[0])

    def counts(self, m: ast.MissionDecl) -> None:
        """At most MAX_EXCEPTIONS exceptions, and MAX_EDGES edges: transitions once ``any`` is expanded, and
        the states each exception guards (every non-terminal one without ``during``)."""
        if len(m.exceptions) > MAX_EXCEPTIONS:
            self.error(f"too many exceptions: {len(m.exceptions):,}, at most {MAX_EXCEPTIONS:,}",
                       m.exceptions[MAX_EXCEPTIONS].span_of("name"), LIMITS_HINT)
            return
        others = sum(1 for s in m.states if not s.terminal)
        count = 0
        for item in m.items:
            if isinstance(item, ast.Transition) and item.sources == ("any",):
                target = self.a.states.get(item.target)
                count += others - (target is not None and not target.terminal)
            elif isinstance(item, ast.Transition):
                count += len(item.sources)
            elif isinstance(item, ast.ExceptionDecl):
                count += len(item.during) if item.during else others
            else:
                continue
            if count > MAX_EDGES:
                self.error(f"too many transitions and exceptions: with `any` expanded to the other non-terminal "
                           f"states ({others:,}) and each exception counted once per state it guards, more than "
                           f"{MAX_EDGES:,} by this one", item.span, LIMITS_HINT)
                return

    def settings(self, settings: tuple[ast.Setting, ...]) -> None:
        """Drive settings: known names, once each, speeds; a constant one positive (and within the Nomad's reach)."""
        from missionctl.platform import MAX_SPEED

        seen: dict[str, ast.Setting] = {}
        for st in settings:
            where = st.span_of("name")
            spec = SETTINGS.get(st.name)
            if spec is None:
                hint = did_you_mean(st.name, SETTINGS) or f"settings: {', '.join(SETTINGS)}"
                if st.name in self.a.motivations:
                    hint = f"a motivation is written in an action (on enter {{ {st.name} = ...; }}); {hint}"
                self.error(f"unknown setting '{st.name}'", where, hint)
                continue
            if st.name in seen:
                self.error(f"'{st.name}' is set twice (first at {seen[st.name].span})", where)
            seen[st.name] = st
            self.expect(st.value, spec.type, None, f"the setting '{st.name}'")
            v = const_value(st.value)
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                if v <= 0:
                    self.error(f"'{st.name}' must be faster than 0 m/s", st.value.span)
                elif st.name != "base_speed" and v > MAX_SPEED + 1e-9:
                    self.warn(f"'{st.name}' {v:g} m/s is beyond the Nomad 200's {MAX_SPEED:g} m/s: it drives at "
                              f"{MAX_SPEED:g} m/s at most", st.value.span)

    def transition(self, t: ast.Transition) -> None:
        if t.sources != ("any",):
            for i, src in enumerate(t.sources):
                if src not in self.a.states:
                    self.error(f"unknown state '{src}'", t.span_of("sources", i),
                               did_you_mean(src, self.a.states))
                elif self.a.states[src].terminal:
                    self.warn(f"never taken: '{src}' is terminal, the mission ends when it is entered",
                              t.span_of("sources", i))
        if t.target != "previous" and t.target not in self.a.states:
            self.error(f"unknown target state '{t.target}'", t.span_of("target"),
                       did_you_mean(t.target, [*self.a.states, "previous"]))
        if t.target == "previous" and t.sources != ("any",) and self.a.mission is not None:
            if self.entered is None:
                self.entered = {o.target for o in self.a.mission.transitions} | {
                    st.target for x in self.a.mission.exceptions for st in x.strategies}
            for src in t.sources:
                s = self.a.states.get(src)
                if s is not None and s.start and src not in self.entered:
                    self.error(f"'{src}' is the start state and nothing enters it, so it has no previous state",
                               t.span_of("target"))
        self.condition(t.condition, None, "a transition")
        self.actions(t.actions, None)

    def exception(self, x: ast.ExceptionDecl) -> None:
        self.condition(x.condition, None, f"exception {x.name}")
        self.state_list(x.during, x, "during")
        for i, st in enumerate(x.strategies):
            if st.kind != "state":
                continue
            if st.target == "previous":
                self.error("an exception cannot go to `previous`: name a state, `recover localize` or `replan`",
                           x.span_of("strategies", i))
            elif st.target not in self.a.states:
                self.error(f"unknown target state '{st.target}'", x.span_of("strategies", i),
                           did_you_mean(st.target or "", self.a.states))
            elif i < len(x.strategies) - 1 and st.target not in guarded(x.during, self.a.states.values()):
                self.warn(f"never applied: after exception '{x.name}' sends the robot to '{st.target}', which it "
                          "does not guard, the stay is over and the chain starts again",
                          x.span_of("strategies", i + 1), "put the state last in the chain")

    def graph_warnings(self, m: ast.MissionDecl, start: ast.StateDecl) -> None:
        import networkx as nx

        g = nx.DiGraph()
        g.add_nodes_from(self.a.states)
        edges = expanded_transitions(m, self.a.states)
        for src, t in edges:
            if t.target != "previous":
                g.add_edge(src, t.target)
        for x in m.exceptions:
            for st in x.strategies:
                if st.kind == "state" and st.target in self.a.states:
                    for src in guarded(x.during, self.a.states.values()):
                        g.add_edge(src, st.target)
        for src, t in edges:  # `previous` leads back to whatever entered the source
            if t.target == "previous":
                for pred in list(g.predecessors(src)):
                    g.add_edge(src, pred)
        reached = nx.descendants(g, start.name) | {start.name}
        sources = {src for src, _ in edges}
        for s in m.states:
            if s.name not in reached:
                self.warn(f"state '{s.name}' is unreachable from the start state '{start.name}'",
                          s.span_of("name"))
            elif not s.terminal and g.out_degree(s.name) == 0 and s.name not in sources:
                self.warn(f"state '{s.name}' is a dead end: it is not terminal and nothing leads out of it",
                          s.span_of("name"), f"mark it `terminal state {s.name}` or add a transition from it")
        always: dict[str, ast.Transition] = {}
        earlier = _Earlier()
        for src, t in edges:
            first = always.get(src)
            same = earlier.first_with(src, t)
            if first is not None:
                self.warn(f"never taken: the transition from '{src}' on line {first.span.line if first.span else '?'}"
                          f" is always true and is tested first", t.span)
            elif same is not None:
                self.warn(f"never taken: the transition from '{src}' on line {same.span.line if same.span else '?'}"
                          f" has the same condition and is tested first", t.span)
            if const_value(t.condition) is True and first is None:
                always[src] = t

    # ------------------------------------------------------------ expressions
    def expect(self, e: ast.Expr, want: Type, scope: dict[str, ParamInfo] | None, what: str) -> Type:
        t = self.expr(e, scope, want)
        if not ty.compatible(t, want) and not (_is_zero(e) and want.is_quantity):
            self.type_error(e, t, want, what)
        return t

    def type_error(self, e: ast.Expr, got: Type, want: Type, what: str) -> None:
        hint = None
        if isinstance(e, ast.Number) and e.unit is None and want.is_quantity and ty.example(want):
            hint = f"give it a unit, e.g. {ty.example(want)}"
        elif isinstance(e, ast.Name) and e.id in self.a.motivations:
            hint = f"'{e.id}' is a motivation, a number"
        self.error(f"expected {ty.article(want)} for {what}, got {ty.article(got)}", e.span, hint)

    def expr(self, e: ast.Expr, scope: dict[str, ParamInfo] | None, hint: Type | None) -> Type:
        """The type of ``e``; ``hint`` is the type wanted there (places, parameter inference).

        Past a leaf, one level deeper: beyond MAX_DEPTH (only triggers and assemblages checked
        inside each other reach it: the parser refuses deeper text) it goes no further.
        """
        if isinstance(e, ast.Number):
            return ty.BY_NAME[dimension(e.unit)]
        if isinstance(e, ast.String):
            return STRING
        if isinstance(e, ast.Bool):
            return BOOL
        if isinstance(e, ast.Waypoint):
            return POINT
        self.level += 1
        if self.level > self.deepest:
            if self.level > MAX_DEPTH:
                self.level -= 1
                self.too_deep(e.span)
                return UNKNOWN
            self.deepest = self.level
        t = UNKNOWN
        if isinstance(e, ast.Name):  # a trigger's name is its condition, checked inside it
            t = self.name(e, scope, hint)
        elif isinstance(e, ast.Binary):
            t = self.binary(e, scope, hint)
        elif isinstance(e, ast.Call):
            t = self.call(e, scope, hint)
        elif isinstance(e, ast.Unary) and e.op == "not":
            self.expect(e.operand, BOOL, scope, "`not`")
            t = BOOL
        elif isinstance(e, ast.Unary):
            t = self.expr(e.operand, scope, hint)
            if not (t.is_quantity or t.is_unknown):
                self.error(f"cannot negate {ty.article(t)}", e.span)
                t = UNKNOWN
            elif (v := self.value(e.operand)) is not None:
                self.consts[id(e)] = (e, -v)
        elif isinstance(e, ast.PointLit):
            for part in (e.x, e.y):
                got = self.expr(part, scope, LENGTH)
                if not (got in (LENGTH, NUMBER) or got.is_unknown):
                    self.error(f"a point's coordinates are lengths, got {ty.article(got)}", part.span)
            t = POINT
        self.level -= 1
        return t

    def binary(self, e: ast.Binary, scope: dict[str, ParamInfo] | None, hint: Type | None) -> Type:
        op = e.op
        if op in ("and", "or"):
            self.expect(e.left, BOOL, scope, f"`{op}`")
            self.expect(e.right, BOOL, scope, f"`{op}`")
            return BOOL
        lt = self.expr(e.left, scope, hint if op in "+-" else None)
        rt = self.expr(e.right, scope, lt if op not in "*/" and not lt.is_unknown else None)
        if lt.is_unknown and not rt.is_unknown and op not in "*/":
            lt = self.expr(e.left, scope, rt) if self._is_param(e.left, scope) else lt
        if lt.is_unknown or rt.is_unknown:
            return BOOL if op in _COMPARE else UNKNOWN
        if _is_zero(e.left) and rt.is_quantity:
            lt = rt
        if _is_zero(e.right) and lt.is_quantity:
            rt = lt
        if op in _COMPARE:
            ok = lt == rt and (lt.is_quantity or op in ("==", "!="))
            if not ok:
                verb = "compare" if lt != rt else f"order {lt} values with"
                self.error(f"cannot {verb} {ty.article(lt)} with {ty.article(rt)}" if lt != rt
                           else f"cannot use `{op}` on {lt} values", e.span, self.unit_hint(e.left, e.right, lt, rt))
            else:
                self.threshold(e)
            return BOOL
        if op in ("+", "-"):
            if lt == rt == STRING and op == "+":
                return STRING
            if lt != rt or not lt.is_quantity:
                self.error(f"cannot {'add' if op == '+' else 'subtract'} {ty.article(rt)} "
                           f"{'to' if op == '+' else 'from'} {ty.article(lt)}", e.span,
                           self.unit_hint(e.left, e.right, lt, rt))
                return UNKNOWN
            self.fold(e)
            return lt
        if not (lt.is_quantity and rt.is_quantity):
            bad = lt if not lt.is_quantity else rt
            self.error(f"cannot {'multiply' if op == '*' else 'divide'} {ty.article(bad)}", e.span)
            return UNKNOWN
        self.fold(e)
        return ty.product(lt, rt) if op == "*" else ty.quotient(lt, rt)

    def value(self, e: ast.Expr) -> float | None:
        """The value of a constant quantity (in SI) the walk has met, else None."""
        if isinstance(e, ast.Number):
            return e.si
        if isinstance(e, ast.Name):
            return math.pi if e.id == "pi" else None
        known = self.consts.get(id(e))
        return known[1] if known is not None and known[0] is e else None

    def fold(self, e: ast.Binary) -> None:
        """Constant arithmetic: its value, or an error where it divides by zero or overflows."""
        a, b = self.value(e.left), self.value(e.right)
        if e.op == "/" and b == 0:
            self.error("division by zero: the divisor is the constant 0", e.right.span,
                       "every run that evaluates this would stop with a fault")
        elif a is not None and b is not None:
            v = _BINARY[e.op](a, b)
            if math.isfinite(v):
                self.consts[id(e)] = (e, v)
            else:
                self.error(f"the constant {_fmt(a)} {e.op} {_fmt(b)} overflows: numbers reach about 1.8e308",
                           e.span, "every run that evaluates this would stop with a fault")

    def unit_hint(self, left: ast.Expr, right: ast.Expr, lt: Type, rt: Type) -> str | None:
        for side, other in ((left, rt), (right, lt)):
            if isinstance(side, ast.Number) and side.unit is None and ty.example(other):
                return f"give the number a unit, e.g. {ty.example(other)}"
            if isinstance(side, ast.Name) and side.id in self.a.motivations:
                return f"'{side.id}' is a motivation, a number in {_range_text(self.a.motivations[side.id])}"
        return None

    def threshold(self, e: ast.Binary) -> None:
        """Warn about a motivation compared with a constant it can never reach (or only just: ``m > 1``)."""
        flipped = {"<": ">", ">": "<", "<=": ">=", ">=": "<=", "==": "==", "!=": "!="}
        for m, c, op in ((e.left, e.right, e.op), (e.right, e.left, flipped[e.op])):
            if isinstance(m, ast.Name) and m.id in self.a.motivations:
                v = const_value(c)
                if not isinstance(v, (int, float)) or isinstance(v, bool):
                    continue
                _, _, lo, hi = self.a.motivations[m.id]
                if not lo <= v <= hi:
                    self.warn(f"threshold {_fmt(v)} lies outside the range of '{m.id}' ({_fmt(lo)} .. {_fmt(hi)})",
                              c.span)
                elif (op == ">" and v == hi) or (op == "<" and v == lo):
                    self.warn(f"'{m.id} {op} {_fmt(v)}' never holds: '{m.id}' is clamped to {_fmt(lo)} .. {_fmt(hi)}",
                              c.span)

    def _is_param(self, e: ast.Expr, scope: dict[str, ParamInfo] | None) -> bool:
        return isinstance(e, ast.Name) and scope is not None and e.id in scope

    def name(self, e: ast.Name, scope: dict[str, ParamInfo] | None, hint: Type | None) -> Type:
        n = e.id
        if scope is not None and n in scope:
            info = scope[n]
            if info.type.is_unknown and hint is not None and not hint.is_unknown:
                info.type = hint
            return info.type
        if n in self.a.motivations:
            return NUMBER
        b = BUILTINS.get(n)
        if b is not None and not b.callable:
            return b.result or UNKNOWN
        if n in self.a.triggers:
            self.call(ast.Call(n, span=e.span), scope, hint)
            return BOOL
        fm = self.a.floor_map
        if fm is not None and n in fm.places:
            self.a.places[n] = None
            return POINT
        what = self.describe(n, scope)
        if what:
            self.error(f"'{n}' is {what}, not a value", e.span)
            return UNKNOWN
        if hint is UNKNOWN:  # an argument of something already reported
            return UNKNOWN
        if hint == POINT:
            if fm is not None:
                self.error(f"unknown place '{n}' (not in map {fm.name})", e.span,
                           did_you_mean(n, fm.places) or f"places: {', '.join(sorted(fm.places))}")
                return UNKNOWN
            self.a.places[n] = None
            return POINT
        names = [*self.a.motivations, *(b.name for b in BUILTINS.values() if not b.callable), *self.a.triggers,
                 *(scope or {}), *(fm.places if fm is not None else ())]
        self.error(f"unknown name '{n}'", e.span, did_you_mean(n, names))
        return UNKNOWN

    def describe(self, n: str, scope: dict[str, ParamInfo] | None) -> str | None:
        """What a name is, when it is not something that can be read or written here."""
        if scope is not None and n in scope:
            return "a parameter"
        if n in self.a.states:
            return "a state"
        if n in self.a.assemblages:
            return "an assemblage"
        if n in BUILTINS:
            b = BUILTINS[n]
            return f"a built-in {_builtin_kind(b)}" + ("" if not b.callable else " (call it with parentheses)")
        if n in self.a.triggers:
            return "a trigger"
        if any(p.name == n for p in self.a.processes):
            return "a process"
        return None

    def call(self, c: ast.Call, scope: dict[str, ParamInfo] | None, hint: Type | None) -> Type:
        n = c.func
        where = c.span_of("func") if c.parts.get("func") else c.span
        if n in self.a.triggers:
            if not self.ensure_checked(n, where) or not self.reach(n, where):
                return BOOL
            params = self.a.params.get(n, {})
            bound = self.arguments(c, list(params), {p: i.param.default is not None for p, i in params.items()})
            self.bound_arguments(n, bound, params, scope)
            return BOOL
        b = BUILTINS.get(n)
        if b is not None and b.kind != "schema" and b.callable:
            return self.builtin_call(c, b, scope)
        if n in self.a.assemblages or n in SCHEMAS:
            self.error(f"'{n}' is a behavior, not a value: it can only be a state's behavior or an assemblage "
                       f"member", where)
        elif b is not None or self.describe(n, scope):
            self.error(f"'{n}' is {self.describe(n, scope) if not b else 'a built-in ' + _builtin_kind(b)}, "
                       f"not a function", where)
        else:
            callables = [*self.a.triggers, *(x.name for x in BUILTINS.values() if x.callable and x.kind != "schema")]
            self.error(f"unknown function '{n}'", where, did_you_mean(n, callables))
        for arg in [*c.args, *(v for _, v in c.kwargs)]:
            self.expr(arg, scope, UNKNOWN)
        return UNKNOWN

    def symbol_arg(self, arg: ast.Expr, kind: str, func: str, scope: dict[str, ParamInfo] | None) -> None:
        """An argument that is a bare name (SYMBOL, ROOM, CLASS), not a value; rooms and classes checked with --map.

        A trigger's or assemblage's own parameter passed on so is marked, and checked where it is called.
        """
        if not isinstance(arg, ast.Name):
            example = {SYMBOL: "fax_loaded", ROOM: "fax_room", CLASS: "Purple"}[kind]
            self.error(f"{func}() takes a bare name, such as {func}({example})", arg.span)
            return
        fm = self.a.floor_map
        if scope is not None and arg.id in scope:
            scope[arg.id].symbol = kind
        elif kind == ROOM and fm is not None and arg.id not in fm.rooms:
            self.error(f"unknown room '{arg.id}' (not in map {fm.name})", arg.span, did_you_mean(arg.id, fm.rooms))
        elif kind == CLASS and fm is not None:
            classes = sorted({o.cls for o in fm.objects})
            if arg.id not in classes:
                self.warn(f"no object of class '{arg.id}' in map {fm.name}: {func}({arg.id}) never sees one",
                          arg.span, did_you_mean(arg.id, classes) or (
                              f"object classes: {', '.join(classes)}" if classes else "the map has no objects"))

    def bound_arguments(self, func: str, bound: dict[str, ast.Expr], params: dict[str, ParamInfo],
                        scope: dict[str, ParamInfo] | None) -> None:
        """Check a trigger's or assemblage's arguments against what its body made of each parameter."""
        for pname, arg in bound.items():
            info = params[pname]
            if info.symbol is not None:
                self.symbol_arg(arg, info.symbol, func, scope)
            else:
                self.expect(arg, info.type, scope, f"{func}'s parameter '{pname}'")

    def builtin_call(self, c: ast.Call, b: Builtin, scope: dict[str, ParamInfo] | None) -> Type:
        params = list(b.params or ())
        names = [p.name for p in params]
        if b.variadic and len(c.args) > len(names):
            names += [f"{names[-1]}{i}" for i in range(len(c.args) - len(names))]
            params += [params[-1]] * (len(names) - len(params))
        bound = self.arguments(c, names, {p: q.default is not None for p, q in zip(names, params)})
        same: Type | None = None
        for pname, param in zip(names, params):
            arg = bound.get(pname)
            if arg is None:
                continue
            what = f"{b.name}()'s argument '{param.name}'"
            if param.type in (SYMBOL, ROOM, CLASS):
                self.symbol_arg(arg, str(param.type), b.name, scope)
            elif param.type == TRIG:
                t = self.expr(arg, scope, None)
                if t not in (NUMBER, ty.ANGLE) and not t.is_unknown:
                    self.error(f"{b.name}() takes a number or an angle, got {ty.article(t)}", arg.span)
            elif param.type == SAME:
                t = self.expr(arg, scope, same)
                if t.is_unknown or _is_zero(arg):
                    continue
                if not t.is_quantity:
                    self.error(f"{b.name}() takes quantities, got {ty.article(t)}", arg.span)
                elif same is None:
                    same = t
                elif t != same:
                    self.error(f"{b.name}() takes arguments of one type: {ty.article(same)} and {ty.article(t)}",
                               arg.span)
            else:
                self.expect(arg, param.type, scope, what)  # type: ignore[arg-type]
        if b.name in _FUNCTIONS and c.args and not c.kwargs:
            self.fold_call(c)
        if b.result is None:
            return same or (NUMBER if b.kind == "function" else UNKNOWN)
        return b.result

    def fold_call(self, c: ast.Call) -> None:
        """A function of constants: its value, or an error where it overflows (``exp(800)``)."""
        args = [self.value(a) for a in c.args]
        if any(v is None for v in args):
            return
        try:
            v = _FUNCTIONS[c.func](*args)
        except (OverflowError, ValueError, TypeError):
            v = math.inf
        if isinstance(v, (int, float)) and math.isfinite(v):
            self.consts[id(c)] = (c, v)
        else:
            limit = " (exp overflows beyond about 709.78)" if c.func == "exp" else ""
            self.error(f"the constant {c.func}({', '.join(_fmt(a) for a in args)}) overflows{limit}", c.span,
                       "every run that evaluates this would stop with a fault")


_COMPARE = ("<", "<=", ">", ">=", "==", "!=")


class _Earlier:
    """The transitions from each state so far, to find the first with a given condition: compared one by one
    while a state has few (equality stops at the first difference), by hash once it has many (one by one,
    3,000 transitions from a state took 16 s)."""

    FEW = 8

    def __init__(self) -> None:
        self.lists: dict[str, list[ast.Transition]] = {}
        self.indexes: dict[str, dict[ast.Expr, ast.Transition]] = {}

    def first_with(self, src: str, t: ast.Transition) -> ast.Transition | None:
        """The first transition from ``src`` with ``t``'s condition, before ``t``; then ``t`` is one of them."""
        before = self.lists.setdefault(src, [])
        if len(before) < self.FEW:
            same = next((o for o in before if o.condition == t.condition), None)
        else:
            index = self.indexes.get(src)
            if index is None:
                index = self.indexes[src] = {}
                for o in before:
                    index.setdefault(o.condition, o)
            same = index.setdefault(t.condition, t)
            same = same if same is not t else None
        before.append(t)
        return same


def expanded_transitions(m: ast.MissionDecl, states: dict[str, ast.StateDecl]) -> list[tuple[str, ast.Transition]]:
    """(source, transition) in file order, ``any`` expanded to every other non-terminal state."""
    out = []
    for t in m.transitions:
        if t.sources == ("any",):
            out += [(s, t) for s, d in states.items() if not d.terminal and s != t.target]
        else:
            out += [(s, t) for s in t.sources if s in states]
    return out


def _builtin_kind(b: Builtin) -> str:
    return {"percept": "percept", "function": "function", "constant": "constant", "schema": "motor schema"}[b.kind]


def _fmt(v: float) -> str:
    return f"{v:g}"


def _range_text(m: tuple[ast.MotivationDecl, float, float, float]) -> str:
    return f"{_fmt(m[2])} .. {_fmt(m[3])}"

