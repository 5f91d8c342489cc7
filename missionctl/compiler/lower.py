"""Lowering: a checked program -> the FSA the executive runs (``compiler.fsa``).

Everything named is resolved here, once, so the executive never looks a name
up: trigger calls are inlined into the conditions that use them (their
effects gathered onto the transitions they guard), assemblages are flattened
into weighted primitive motor schemas with their arguments substituted (a
``Waypoint()`` where the ``planned`` parameter was), ``any`` is expanded,
built-in calls get every default filled in positionally, periods are seconds.

Writing triggers out can multiply an expression (a trigger used twice in a
trigger used twice...) and flattening can multiply schemas; the written-out
expression cannot grow past the language's limits (``limits.TooComplex``, as
it is built) nor a behavior past MAX_SCHEMAS, so each such statement is an
error at its line, and the lowering's work stays bounded.
"""

from __future__ import annotations

from dataclasses import replace

from missionctl.compiler import fsa
from missionctl.compiler.analysis import Analysis
from missionctl.compiler.builtins import BUILTINS, CLASS, SCHEMAS
from missionctl.compiler.folding import children, const_value
from missionctl.compiler.inference import bind
from missionctl.compiler.structure import expanded_transitions
from missionctl.diagnostics import BadInput, Span
from missionctl.language import ast
from missionctl.language.limits import LIMITS_HINT, MAX_SCHEMAS, TooComplex
from missionctl.language.printer import format_expr

_ONE = ast.Number(1.0)
Subst = dict[str, ast.Expr]


class _TooManySchemas(Exception):
    """A behavior flattens to more than MAX_SCHEMAS motor schemas."""


def lower(a: Analysis) -> fsa.FSA:
    """The FSA of an analysis without errors."""
    return _Lowering(a).build()


class _Lowering:
    def __init__(self, a: Analysis):
        self.a = a
        self.at: ast.Node | None = None  # the statement being lowered, for an error beyond the limits

    def build(self) -> fsa.FSA:
        """The FSA, or BadInput at the statement that, written out, is beyond the limits."""
        try:
            return self.lowered()
        except TooComplex as e:
            raise BadInput.at(f"{_what(self.at)}, written out with its triggers and assemblages, is {e.message}",
                              _where(self.at), hint=LIMITS_HINT) from None
        except _TooManySchemas:
            raise BadInput.at(f"{_what(self.at)} flattens to more than {MAX_SCHEMAS:,} motor schemas",
                              _where(self.at), hint=LIMITS_HINT) from None

    def lowered(self) -> fsa.FSA:
        a, m = self.a, self.a.mission
        assert m is not None
        states = tuple(self.state(s) for s in m.states)
        transitions = tuple(self.transition(src, t) for src, t in expanded_transitions(m, a.states))
        reactions = tuple(self.reaction(r, "") for r in (*a.reactions, *m.reactions))
        processes = tuple(self.process(p) for p in a.processes)
        exceptions = tuple(self.exception(x) for x in m.exceptions)
        settings = tuple(self.setting(st) for st in m.settings)
        outcomes: dict[str, None] = {}
        for act in _all_actions(a):
            if isinstance(act, ast.Outcome):
                outcomes[act.name] = None
        return fsa.FSA(
            name=m.name,
            source=a.program.main.path,
            motivations=tuple(fsa.Motivation(n, init, lo, hi) for n, (_, init, lo, hi) in a.motivations.items()),
            processes=processes,
            reactions=reactions,
            states=states,
            transitions=transitions,
            exceptions=exceptions,
            places=tuple(a.places),
            outcomes=tuple(outcomes),
            settings=settings,
            warnings=tuple(a.warnings),
        )

    def process(self, p: ast.ProcessDecl) -> fsa.Process:
        self.at = p
        return fsa.Process(p.name, float(const_value(p.period) or 0.0), p.during, self.actions(p.effects))

    def setting(self, st: ast.Setting) -> tuple[str, ast.Expr]:
        self.at = st
        return st.name, self.inline(st.value, {}, None)

    # ------------------------------------------------------------------ FSA
    def state(self, s: ast.StateDecl) -> fsa.State:
        self.at = s
        behavior = self.behavior(s.assemblage or ast.Call("Stop"))
        on_enter: list[ast.Action] = []
        on_exit: list[ast.Action] = []
        every: list[tuple[float, tuple[ast.Action, ...]]] = []
        reactions: list[fsa.Reaction] = []
        for item in s.items:
            if isinstance(item, ast.OnEnter):
                on_enter += self.actions(item.actions)
            elif isinstance(item, ast.OnExit):
                on_exit += self.actions(item.actions)
            elif isinstance(item, ast.Every):
                every.append((float(const_value(item.period) or 0.0), self.actions(item.actions)))
            else:
                reactions.append(self.reaction(item, f"{s.name}: "))
                self.at = s
        return fsa.State(s.name, behavior, s.start, s.terminal, tuple(on_enter), tuple(on_exit), tuple(every),
                         tuple(reactions), span=s.span)

    def transition(self, source: str, t: ast.Transition) -> fsa.Transition:
        self.at = t
        effects: list[tuple[str, ast.Action]] = []
        condition = self.inline(t.condition, {}, effects)
        return fsa.Transition(source, t.target, condition, self.actions(t.actions), format_expr(t.condition),
                              _consumes(condition), span=t.span, effects=tuple(effects))

    def exception(self, x: ast.ExceptionDecl) -> fsa.ExceptionRule:
        self.at = x
        effects: list[tuple[str, ast.Action]] = []
        condition = self.inline(x.condition, {}, effects)
        return fsa.ExceptionRule(x.name, condition, x.during, x.strategies, tuple(effects),
                                 _consumes(condition), span=x.span)

    def reaction(self, r: ast.Reaction, prefix: str) -> fsa.Reaction:
        self.at = r
        return fsa.Reaction(f"{prefix}on {format_expr(r.condition)}", self.inline(r.condition, {}, None),
                            self.actions(r.actions))

    def actions(self, actions: tuple[ast.Action, ...], subst: Subst | None = None) -> tuple[ast.Action, ...]:
        out: list[ast.Action] = []
        for act in actions:
            if isinstance(act, ast.Assign):
                out.append(replace(act, value=self.inline(act.value, subst or {}, None)))
            elif isinstance(act, ast.Say):
                out.append(replace(act, text=self.inline(act.text, subst or {}, None)))
            else:
                out.append(act)
        return tuple(out)

    # ------------------------------------------------------------ behaviors
    def behavior(self, call: ast.Call) -> fsa.Behavior:
        planned: list[ast.Expr] = []
        schemas = self.schemas(call, {}, _ONE, planned, None)
        return fsa.Behavior(call.func, format_expr(call), tuple(schemas), planned[0] if planned else None)

    def schemas(self, call: ast.Call, subst: Subst, weight: ast.Expr, planned: list[ast.Expr],
                inside: str | None) -> list[fsa.Schema]:
        decl = self.a.assemblages.get(call.func) if call.func != inside else None
        if decl is None:
            spec = SCHEMAS[call.func]
            args = self.builtin_args(call, subst, None).args
            return [fsa.Schema(call.func, tuple((p.name, _named(a) if p.type == CLASS else a)
                                                for p, a in zip(spec.params or (), args)), weight)]
        inner = self.user_args(call, decl.params, subst)
        for p in decl.params:
            if p.planned:
                goal = inner[p.name]
                if not isinstance(goal, ast.Waypoint):
                    planned.append(goal)
                inner[p.name] = ast.Waypoint(span=goal.span)
        out: list[fsa.Schema] = []
        for member in decl.members:
            w = self.inline(member.weight, inner, None) if member.weight is not None else _ONE
            out += self.schemas(member.call, inner, _times(weight, w), planned, decl.name)
            if len(out) > MAX_SCHEMAS:
                raise _TooManySchemas()
        return out

    # ---------------------------------------------------------- expressions
    def user_args(self, call: ast.Call, params: tuple[ast.Param, ...], subst: Subst) -> Subst:
        """A trigger's or assemblage's parameters bound to this call's inlined arguments (or defaults)."""
        bound, _ = bind(call, [p.name for p in params])
        args: Subst = {}
        for p in params:
            if p.name in bound:
                args[p.name] = self.inline(bound[p.name], subst, None)
            elif p.default is not None:
                args[p.name] = self.inline(p.default, {}, None)
        return args

    def builtin_args(self, call: ast.Call, subst: Subst, effects: list[tuple[str, ast.Action]] | None) -> ast.Call:
        spec = BUILTINS[call.func]
        params = list(spec.params or ())
        if spec.variadic and len(call.args) > len(params):
            return replace(call, args=tuple(self.inline(x, subst, effects) for x in call.args), kwargs=())
        bound, _ = bind(call, [p.name for p in params])
        args = []
        for p in params:
            arg = bound.get(p.name, p.default)
            if arg is None:
                break
            args.append(self.inline(arg, subst, effects))
        if not call.kwargs and len(args) == len(call.args) and all(a is b for a, b in zip(args, call.args)):
            return call
        return ast.Call(call.func, tuple(args), span=call.span)

    def inline(self, e: ast.Expr, subst: Subst, effects: list[tuple[str, ast.Action]] | None) -> ast.Expr:
        """``e`` with parameters substituted and trigger calls replaced by their conditions.

        The effects of the triggers inlined go to ``effects``, each with its trigger's
        name; they keep the span of the statement in the trigger's declaration.
        """
        if isinstance(e, ast.Name):
            if e.id in subst:
                return subst[e.id]
            if e.id in self.a.triggers:
                return self.inline(ast.Call(e.id, span=e.span), subst, effects)
            return e
        if isinstance(e, ast.Call):
            decl = self.a.triggers.get(e.func)
            if decl is not None:
                inner = self.user_args(e, decl.params, subst)
                if effects is not None:
                    effects += [(decl.name, act) for act in self.actions(decl.effects, inner)]
                return self.inline(decl.condition, inner, effects)
            return self.builtin_args(e, subst, effects)
        if isinstance(e, ast.Unary):
            operand = self.inline(e.operand, subst, effects)
            return e if operand is e.operand else ast.Unary(e.op, operand, span=e.span)
        if isinstance(e, ast.Binary):
            left, right = self.inline(e.left, subst, effects), self.inline(e.right, subst, effects)
            return e if left is e.left and right is e.right else ast.Binary(e.op, left, right, span=e.span)
        if isinstance(e, ast.PointLit):
            x, y = self.inline(e.x, subst, effects), self.inline(e.y, subst, effects)
            return e if x is e.x and y is e.y else ast.PointLit(x, y, span=e.span)
        return e


def _what(at: ast.Node | None) -> str:
    """The statement ``at``, in a message."""
    if isinstance(at, (ast.StateDecl, ast.ProcessDecl, ast.ExceptionDecl)):
        return f"{_KIND[type(at)]} {at.name}"
    return {ast.Transition: "this transition", ast.Reaction: "this reaction", ast.Setting: "this setting"}.get(
        type(at), "this statement")


def _where(at: ast.Node | None) -> Span | None:
    return at.span_of("name") if isinstance(at, (ast.StateDecl, ast.ProcessDecl, ast.ExceptionDecl)) else (
        at.span if at is not None else None)


_KIND = {ast.StateDecl: "state", ast.ProcessDecl: "process", ast.ExceptionDecl: "exception"}


def _named(e: ast.Expr) -> ast.Expr:
    """A bare name a motor schema takes (an object class) as the string the executive passes it."""
    return ast.String(e.id, span=e.span) if isinstance(e, ast.Name) else e


def _times(a: ast.Expr, b: ast.Expr) -> ast.Expr:
    """``a * b`` without the ones."""
    if a == _ONE:
        return b
    if b == _ONE:
        return a
    return ast.Binary("*", a, b, span=b.span or a.span)  # a fault in the product is said at the inner weight


def _consumes(condition: ast.Expr) -> tuple[tuple[str, str], ...]:
    """The operator events (``button``/``request``) a condition tests, which taking it consumes."""
    found: dict[tuple[str, str], None] = {}
    stack = [condition]
    while stack:
        e = stack.pop()
        if isinstance(e, ast.Call) and e.func in ("button", "request") and e.args and isinstance(e.args[0], ast.Name):
            found[(e.func, e.args[0].id)] = None
        stack.extend(reversed(list(children(e))))
    return tuple(found)


def _all_actions(a: Analysis) -> list[ast.Action]:
    m = a.mission
    assert m is not None
    out: list[ast.Action] = [act for r in (*a.reactions, *m.reactions) for act in r.actions]
    for s in m.states:
        for item in s.items:
            out += item.actions
    for t in m.transitions:
        out += t.actions
    return out
