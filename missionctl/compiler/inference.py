"""Types and units of expressions: what each expression is, and calls bound to what they call.

Every expression has a type (a bool, a number, a length, a point...; units
are types, ``compiler.types``), worked out bottom up and checked where it is
used, so ``10 s + 2 m`` or ``at_goal(5)`` is an error where it is written.
Trigger and assemblage parameters are untyped in the syntax: each takes the
type of its default, or of the first place its body uses it
(``at_goal(goal, ...)`` makes ``goal`` a point), which is why a hint of the
type wanted travels down. Names are looked up here too: a trigger's name is
its condition, a map's place is a point.
"""

from __future__ import annotations

from missionctl.compiler import types as ty
from missionctl.compiler.builtins import (
    BUILTINS,
    CLASS,
    FUNCTIONS,
    ROOM,
    SAME,
    SCHEMAS,
    SYMBOL,
    TRIG,
    Builtin,
    hides_a_place,
)
from missionctl.compiler.checker import Checker, ParamInfo, Scope, fmt
from missionctl.compiler.folding import fold, fold_call, is_zero, threshold, value
from missionctl.compiler.names import builtin_kind, describe
from missionctl.compiler.types import BOOL, LENGTH, NUMBER, POINT, STRING, UNKNOWN, Type
from missionctl.diagnostics import Span, did_you_mean
from missionctl.language import ast
from missionctl.language.limits import MAX_DEPTH
from missionctl.units import dimension

_COMPARE = ("<", "<=", ">", ">=", "==", "!=")


def expect(ck: Checker, e: ast.Expr, want: Type, scope: Scope, what: str) -> Type:
    """The type of ``e``, an error where it is not ``want`` (``what`` says which part it is)."""
    t = expr(ck, e, scope, want)
    if not ty.compatible(t, want) and not (is_zero(e) and want.is_quantity):
        type_error(ck, e, t, want, what)
    return t


def type_error(ck: Checker, e: ast.Expr, got: Type, want: Type, what: str) -> None:
    hint = None
    if isinstance(e, ast.Number) and e.unit is None and want.is_quantity and ty.example(want):
        hint = f"give it a unit, e.g. {ty.example(want)}"
    elif isinstance(e, ast.Name) and e.id in ck.a.motivations:
        hint = f"'{e.id}' is a motivation, a number"
    ck.error(f"expected {ty.article(want)} for {what}, got {ty.article(got)}", e.span, hint)


def expr(ck: Checker, e: ast.Expr, scope: Scope, hint: Type | None) -> Type:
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
    ck.level += 1
    if ck.level > ck.deepest:
        if ck.level > MAX_DEPTH:
            ck.level -= 1
            ck.too_deep(e.span)
            return UNKNOWN
        ck.deepest = ck.level
    t = UNKNOWN
    if isinstance(e, ast.Name):  # a trigger's name is its condition, checked inside it
        t = name(ck, e, scope, hint)
    elif isinstance(e, ast.Binary):
        t = binary(ck, e, scope, hint)
    elif isinstance(e, ast.Call):
        t = call(ck, e, scope, hint)
    elif isinstance(e, ast.Unary) and e.op == "not":
        expect(ck, e.operand, BOOL, scope, "`not`")
        t = BOOL
    elif isinstance(e, ast.Unary):
        t = expr(ck, e.operand, scope, hint)
        if not (t.is_quantity or t.is_unknown):
            ck.error(f"cannot negate {ty.article(t)}", e.span)
            t = UNKNOWN
        elif (v := value(ck, e.operand)) is not None:
            ck.consts[id(e)] = (e, -v)
    elif isinstance(e, ast.PointLit):
        for part in (e.x, e.y):
            got = expr(ck, part, scope, LENGTH)
            if not (got in (LENGTH, NUMBER) or got.is_unknown):
                ck.error(f"a point's coordinates are lengths, got {ty.article(got)}", part.span)
        t = POINT
    ck.level -= 1
    return t


def binary(ck: Checker, e: ast.Binary, scope: Scope, hint: Type | None) -> Type:
    op = e.op
    if op in ("and", "or"):
        expect(ck, e.left, BOOL, scope, f"`{op}`")
        expect(ck, e.right, BOOL, scope, f"`{op}`")
        return BOOL
    lt = expr(ck, e.left, scope, hint if op in "+-" else None)
    rt = expr(ck, e.right, scope, lt if op not in "*/" and not lt.is_unknown else None)
    if lt.is_unknown and not rt.is_unknown and op not in "*/":
        lt = expr(ck, e.left, scope, rt) if _is_param(e.left, scope) else lt
    if lt.is_unknown or rt.is_unknown:
        return BOOL if op in _COMPARE else UNKNOWN
    if op not in "*/":  # a bare 0 is of the other side's type where sums and comparisons need one; a factor is a number
        if is_zero(e.left) and rt.is_quantity:
            lt = rt
        if is_zero(e.right) and lt.is_quantity:
            rt = lt
    if op in _COMPARE:
        ok = lt == rt and (lt.is_quantity or op in ("==", "!="))
        if not ok:
            verb = "compare" if lt != rt else f"order {lt} values with"
            ck.error(f"cannot {verb} {ty.article(lt)} with {ty.article(rt)}" if lt != rt
                     else f"cannot use `{op}` on {lt} values", e.span, _unit_hint(ck, e.left, e.right, lt, rt))
        else:
            threshold(ck, e)
        return BOOL
    if op in ("+", "-"):
        if lt == rt == STRING and op == "+":
            return STRING
        if lt != rt or not lt.is_quantity:
            ck.error(f"cannot {'add' if op == '+' else 'subtract'} {ty.article(rt)} "
                     f"{'to' if op == '+' else 'from'} {ty.article(lt)}", e.span,
                     _unit_hint(ck, e.left, e.right, lt, rt))
            return UNKNOWN
        fold(ck, e)
        return lt
    if not (lt.is_quantity and rt.is_quantity):
        bad = lt if not lt.is_quantity else rt
        ck.error(f"cannot {'multiply' if op == '*' else 'divide'} {ty.article(bad)}", e.span)
        return UNKNOWN
    fold(ck, e)
    return ty.product(lt, rt) if op == "*" else ty.quotient(lt, rt)


def _unit_hint(ck: Checker, left: ast.Expr, right: ast.Expr, lt: Type, rt: Type) -> str | None:
    for side, other in ((left, rt), (right, lt)):
        if isinstance(side, ast.Number) and side.unit is None and ty.example(other):
            return f"give the number a unit, e.g. {ty.example(other)}"
        if isinstance(side, ast.Name) and side.id in ck.a.motivations:
            _, _, lo, hi = ck.a.motivations[side.id]
            return f"'{side.id}' is a motivation, a number in {fmt(lo)} .. {fmt(hi)}"
    return None


def _is_param(e: ast.Expr, scope: Scope) -> bool:
    return isinstance(e, ast.Name) and scope is not None and e.id in scope


def name(ck: Checker, e: ast.Name, scope: Scope, hint: Type | None) -> Type:
    n = e.id
    if scope is not None and n in scope:
        info = scope[n]
        if info.type.is_unknown and hint is not None and not hint.is_unknown:
            info.type = hint
        return info.type
    if n in ck.a.motivations:
        return NUMBER
    if hides_a_place(n):
        return BUILTINS[n].result or UNKNOWN
    if n in ck.a.triggers:
        call(ck, ast.Call(n, span=e.span), scope, hint)
        return BOOL
    fm = ck.a.floor_map
    if fm is not None and n in fm.places:
        ck.a.places[n] = None
        return POINT
    what = describe(ck, n, scope)
    if what:
        ck.error(f"'{n}' is {what}, not a value", e.span)
        return UNKNOWN
    if hint is UNKNOWN:  # an argument of something already reported
        return UNKNOWN
    if hint == POINT:
        if fm is not None:
            ck.error(f"unknown place '{n}' (not in map {fm.name})", e.span,
                     did_you_mean(n, fm.places) or f"places: {', '.join(sorted(fm.places))}")
            return UNKNOWN
        ck.a.places[n] = None
        return POINT
    names = [*ck.a.motivations, *(b.name for b in BUILTINS.values() if not b.callable), *ck.a.triggers,
             *(scope or {}), *(fm.places if fm is not None else ())]
    ck.error(f"unknown name '{n}'", e.span, did_you_mean(n, names))
    return UNKNOWN


def call(ck: Checker, c: ast.Call, scope: Scope, hint: Type | None) -> Type:
    n = c.func
    where = c.span_of("func") if c.parts.get("func") else c.span
    if n in ck.a.triggers:
        if not ck.check_body(n, where) or not ck.reach(n, where):
            return BOOL
        params = ck.a.params.get(n, {})
        bound = arguments(ck, c, list(params), {p: i.param.default is not None for p, i in params.items()})
        bound_arguments(ck, n, bound, params, scope)
        return BOOL
    b = BUILTINS.get(n)
    if b is not None and b.kind != "schema" and b.callable:
        return builtin_call(ck, c, b, scope)
    if n in ck.a.assemblages or n in SCHEMAS:
        ck.error(f"'{n}' is a behavior, not a value: it can only be a state's behavior or an assemblage "
                 f"member", where)
    elif b is not None or describe(ck, n, scope):
        ck.error(f"'{n}' is {describe(ck, n, scope) if not b else 'a built-in ' + builtin_kind(b)}, "
                 f"not a function", where)
    else:
        callables = [*ck.a.triggers, *(x.name for x in BUILTINS.values() if x.callable and x.kind != "schema")]
        ck.error(f"unknown function '{n}'", where, did_you_mean(n, callables))
    for arg in [*c.args, *(v for _, v in c.kwargs)]:
        expr(ck, arg, scope, UNKNOWN)
    return UNKNOWN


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


def _count(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}" if n else f"no {word}s"


def arguments(ck: Checker, call: ast.Call, names: list[str], has_default: dict[str, bool]) -> dict[str, ast.Expr]:
    """A call's arguments bound to ``names``; errors for extra, unknown, repeated and missing ones."""
    bound, problems = bind(call, names)
    for message, where in problems:
        ck.error(message, where or call.span)
    missing = [n for n in names if n not in bound and not has_default.get(n)]
    if missing and not problems:
        ck.error(f"{call.func}() is missing its argument{'s' if len(missing) > 1 else ''} "
                 f"{', '.join(repr(m) for m in missing)}", call.span)
    return bound


def bound_arguments(ck: Checker, func: str, bound: dict[str, ast.Expr], params: dict[str, ParamInfo],
                    scope: Scope) -> None:
    """Check a trigger's or assemblage's arguments against what its body made of each parameter."""
    for pname, arg in bound.items():
        info = params[pname]
        if info.symbol is not None:
            symbol_arg(ck, arg, info.symbol, func, scope)
        else:
            expect(ck, arg, info.type, scope, f"{func}'s parameter '{pname}'")


def symbol_arg(ck: Checker, arg: ast.Expr, kind: str, func: str, scope: Scope) -> None:
    """An argument that is a bare name (SYMBOL, ROOM, CLASS), not a value; rooms and classes checked with --map.

    A trigger's or assemblage's own parameter passed on so is marked, and checked where it is called.
    """
    if not isinstance(arg, ast.Name):
        example = {SYMBOL: "fax_loaded", ROOM: "fax_room", CLASS: "Purple"}[kind]
        ck.error(f"{func}() takes a bare name, such as {func}({example})", arg.span)
        return
    fm = ck.a.floor_map
    if scope is not None and arg.id in scope:
        scope[arg.id].symbol = kind
    elif kind == ROOM and fm is not None and arg.id not in fm.rooms:
        ck.error(f"unknown room '{arg.id}' (not in map {fm.name})", arg.span, did_you_mean(arg.id, fm.rooms))
    elif kind == CLASS and fm is not None:
        classes = sorted({o.cls for o in fm.objects})
        if arg.id not in classes:
            ck.warn(f"no object of class '{arg.id}' in map {fm.name}: {func}({arg.id}) never sees one",
                    arg.span, did_you_mean(arg.id, classes) or (
                        f"object classes: {', '.join(classes)}" if classes else "the map has no objects"))


def builtin_call(ck: Checker, c: ast.Call, b: Builtin, scope: Scope) -> Type:
    """A call of a built-in percept, function or motor schema, checked against its table entry."""
    params = list(b.params or ())
    names = [p.name for p in params]
    if b.variadic and len(c.args) > len(names):
        names += [f"{names[-1]}{i}" for i in range(len(c.args) - len(names))]
        params += [params[-1]] * (len(names) - len(params))
    bound = arguments(ck, c, names, {p: q.default is not None for p, q in zip(names, params)})
    same: Type | None = None
    for pname, param in zip(names, params):
        arg = bound.get(pname)
        if arg is None:
            continue
        what = f"{b.name}()'s argument '{param.name}'"
        if param.type in (SYMBOL, ROOM, CLASS):
            symbol_arg(ck, arg, str(param.type), b.name, scope)
        elif param.type == TRIG:
            t = expr(ck, arg, scope, None)
            if t not in (NUMBER, ty.ANGLE) and not t.is_unknown:
                ck.error(f"{b.name}() takes a number or an angle, got {ty.article(t)}", arg.span)
        elif param.type == SAME:
            t = expr(ck, arg, scope, same)
            if t.is_unknown or is_zero(arg):
                continue
            if not t.is_quantity:
                ck.error(f"{b.name}() takes quantities, got {ty.article(t)}", arg.span)
            elif same is None:
                same = t
            elif t != same:
                ck.error(f"{b.name}() takes arguments of one type: {ty.article(same)} and {ty.article(t)}",
                         arg.span)
        else:
            expect(ck, arg, param.type, scope, what)  # type: ignore[arg-type]
    if b.name in FUNCTIONS and c.args and not c.kwargs:
        fold_call(ck, c)
    if b.result is None:
        return same or (NUMBER if b.kind == "function" else UNKNOWN)
    return b.result
