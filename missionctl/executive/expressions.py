"""Compiled expressions: conditions and effects as fast Python closures.

The executive evaluates every condition of the current state each tick, so
expressions are translated once into Python source and compiled to lambdas of
``(C, M, P)``: the executive's context (percept queries, places, the current
waypoint), the motivational vector, and this tick's Percepts.

Motivations are integers in units of 1e-9 (``motivation.vector``). Where an
expression is made only of motivations and constants, by ``+``, ``-``,
negation and integer multiples (``homesickness > 0.76``, ``anger > frustration``,
``curiosity += 0.045``), it is compiled in those integers, so it is exact; any
other expression reads a motivation as its decimal, a float.

Each closure is compiled under its expression's ``file:line:col`` (its code's
file name, and a name in its globals), so when evaluating it fails at run time
(``x / 0``, ``exp(1000)``, a write of ``inf``), ``fault_of`` finds in the error's
traceback which expression of the mission it was, at no cost on the way there.
The language's limits keep the source of every expression far below what
Python's compiler refuses (200 nested brackets: each level of an expression
adds one, the code around it three).
"""

from __future__ import annotations

import functools
import traceback
from collections.abc import Callable, Mapping
from types import CodeType
from typing import Any, NamedTuple, TypeGuard

from missionctl.compiler.builtins import BUILTINS, CONSTANTS, FUNCTIONS
from missionctl.compiler.folding import children, const_value
from missionctl.diagnostics import Span
from missionctl.fixedpoint import SCALE, Exact, NotFinite, fixed
from missionctl.language import ast

#: a compiled expression: f(context, motivations in units of 1e-9, percepts)
Evaluator = Callable[[Any, Mapping[str, int], Any], Any]

#: built-in values read straight from the Percepts record (the rest of the table's percepts: the Context's)
_PERCEPT_ATTRS = frozenset(b.name for b in BUILTINS.values() if b.sensed)
#: built-in values the executive context answers
_CONTEXT_ATTRS = frozenset(b.name for b in BUILTINS.values() if b.kind == "percept" and not b.callable
                           and not b.sensed)
#: built-in functions, each called in compiled code by its name in the globals (``_f_sin``)
_MATH = {name: f"_f_{name}" for name in FUNCTIONS}
#: percept functions whose first argument is a bare symbol, not a value
_SYMBOLIC = frozenset(b.name for b in BUILTINS.values() if b.kind == "percept" and b.symbolic)
_OPS = {"and": "and", "or": "or", "==": "==", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">=",
        "+": "+", "-": "-", "*": "*", "/": "/"}


def source(e: ast.Expr, motivations: frozenset[str]) -> str:
    """Python source for ``e`` in terms of ``C``, ``M`` and ``P``."""
    match e:
        case ast.Number():
            return repr(float(e.si))
        case ast.Bool(value=v):
            return repr(bool(v))
        case ast.String(value=v):
            return repr(v)
        case ast.Waypoint():
            return "C.waypoint"
        case ast.Name(id=n) if n in CONSTANTS:
            return repr(CONSTANTS[n])
        case ast.Name(id=n) if n in motivations:
            return f"(M[{n!r}] / {float(SCALE)!r})"
        case ast.Name(id=n) if n in _PERCEPT_ATTRS:
            return f"P.{n}"
        case ast.Name(id=n) if n in _CONTEXT_ATTRS:
            return f"C.{n}"
        case ast.Name(id=n):
            return f"C.place({n!r})"
        case ast.PointLit(x=x, y=y):
            return f"({source(x, motivations)}, {source(y, motivations)})"
        case ast.Unary(op="not", operand=o):
            return f"(not {source(o, motivations)})"
        case ast.Unary(op=op, operand=o):
            return f"({op}{source(o, motivations)})"
        case ast.Binary(op=op, left=l, right=r) if op in _COMPARE and _reads(e, motivations):
            left, right = exact(l, motivations), exact(r, motivations)
            if left is not None and right is not None:
                return f"({left} {op} {right})"
            return f"({source(l, motivations)} {op} {source(r, motivations)})"
        case ast.Binary(op=op, left=l, right=r):
            return f"({source(l, motivations)} {_OPS[op]} {source(r, motivations)})"
        case ast.Call(func=f, args=args) if f in _MATH:
            return f"{_MATH[f]}({', '.join(source(a, motivations) for a in args)})"
        case ast.Call(func=f, args=args) if f in _SYMBOLIC:
            first = args[0].id if isinstance(args[0], ast.Name) else source(args[0], motivations)
            rest = "".join(", " + source(a, motivations) for a in args[1:])
            return f"C.{f}({first!r}{rest})"
        case ast.Call(func=f, args=args):
            return f"C.{f}({', '.join(source(a, motivations) for a in args)})"
    raise TypeError(f"cannot evaluate {e!r}")


def exact(e: ast.Expr, motivations: frozenset[str]) -> str | None:
    """Python source for ``e`` in units of 1e-9, when it can be computed exactly there; else None."""
    match e:
        case ast.Name(id=n) if n in motivations:
            return f"M[{n!r}]"
        case ast.Unary(op="-", operand=o):
            inner = exact(o, motivations)
            return None if inner is None else f"(-{inner})"
        case ast.Binary(op="+" | "-" as op, left=l, right=r):
            left, right = exact(l, motivations), exact(r, motivations)
            return None if left is None or right is None else f"({left} {op} {right})"
        case ast.Binary(op="*", left=l, right=r):
            for factor, other in ((l, r), (r, l)):
                k = const_value(factor)
                inner = exact(other, motivations)
                if _integral(k) and inner is not None:
                    return f"({int(k)} * {inner})"
            return _constant(e)
    return _constant(e)


def _constant(e: ast.Expr) -> str | None:
    v = const_value(e)
    return None if v is None or isinstance(v, bool) else repr(fixed(v))


def _integral(k: object) -> TypeGuard[float]:
    """A number (not a bool) with no fractional part."""
    return isinstance(k, (int, float)) and not isinstance(k, bool) and float(k).is_integer()


def _reads(e: ast.Expr, motivations: frozenset[str]) -> bool:
    """Whether ``e`` reads a motivation."""
    match e:
        case ast.Name(id=n):
            return n in motivations
        case ast.Unary(operand=o):
            return _reads(o, motivations)
        case ast.Binary(left=l, right=r):
            return _reads(l, motivations) or _reads(r, motivations)
        case ast.Call(args=args):
            return any(_reads(a, motivations) for a in args)
    return False


_COMPARE = ("<", "<=", ">", ">=", "==", "!=")
_GLOBALS = {**{code: FUNCTIONS[name] for name, code in _MATH.items()}, "_fixed": fixed, "__builtins__": {}}
#: the name, in a compiled expression's globals, of where the expression was written
_WHERE = "__mission_span__"


def _compile(code: str, e: ast.Expr) -> Evaluator:
    """``eval(code)`` (a ``lambda C, M, P``) under ``e``'s position, which ``fault_of`` reads back from a traceback."""
    where = _where(e)
    namespace = {**_GLOBALS, _WHERE: where}
    evaluator: Evaluator = eval(_code(code, str(where) if where else "<mission>"), namespace)
    return evaluator


@functools.lru_cache(maxsize=4096)
def _code(code: str, filename: str) -> CodeType:
    """Python's compile of an expression, once a process: most of an executive's start, and a batch, or a
    bench's repeats, start one per run."""
    return compile(code, filename, "eval")


def _where(e: ast.Expr) -> Span | None:
    """Where ``e`` was written: its span, or its first part's (the compiler's products of weights have none)."""
    stack = [e]
    while stack:
        x = stack.pop()
        if x.span is not None:
            return x.span
        stack.extend(reversed(list(children(x))))
    return None


class Fault(NamedTuple):
    """A run-time arithmetic fault of the mission: what went wrong, in which expression."""

    message: str
    span: Span | None


def fault_of(error: BaseException) -> Fault | None:
    """The mission's fault ``error`` is, if a compiled expression raised it (itself, or through ``fixed``
    refusing what it computed); None when it came from anywhere else (a bug of ours, not the mission's)."""
    if not isinstance(error, (ArithmeticError, ValueError)):
        return None
    frames = [frame for frame, _ in traceback.walk_tb(error.__traceback__)]
    if frames and frames[-1].f_code is fixed.__code__:
        frames.pop()
    if not frames or _WHERE not in frames[-1].f_globals:
        return None
    if isinstance(error, ZeroDivisionError):
        what = "division by zero"
    elif isinstance(error, NotFinite):
        what = f"a motivation cannot be written: {error}"
    elif isinstance(error, OverflowError):
        what = "a result beyond the range of numbers, about 1.8e308"
    else:
        what = f"a function outside its domain ({error})"
    return Fault(what, frames[-1].f_globals[_WHERE])


def compile_expr(e: ast.Expr, motivations: frozenset[str]) -> Evaluator:
    """A closure ``f(C, M, P)`` computing ``e``."""
    return _compile(f"lambda C, M, P: {source(e, motivations)}", e)


def compile_effect(value: ast.Expr, motivations: frozenset[str]) -> Evaluator:
    """A closure ``f(C, M, P)`` computing the operand of a motivation effect, in units of 1e-9."""
    code = exact(value, motivations) or f"_fixed({source(value, motivations)})"
    return _compile(f"lambda C, M, P: {code}", value)


def compile_reads(e: ast.Expr, motivations: frozenset[str]) -> Callable[[Any, Any, Any], dict[str, Any]]:
    """A closure ``f(C, M, P)`` giving what condition ``e`` reads: its motivations, percepts and percept calls.

    Keys are as the condition prints (``homesickness``, ``at_goal(fax_room, 0.5 m)``);
    motivations are their exact decimals, other numbers are rounded to 1e-4, and
    a number that is not finite (the distance to an object never seen) is None.
    """
    from missionctl.language.printer import format_expr

    leaves: dict[str, ast.Expr] = {}

    def walk(x: ast.Expr) -> None:
        match x:
            case ast.Name(id=n) if n in motivations or n in _PERCEPT_ATTRS or n in ("t", "clock", "time_in_state"):
                leaves.setdefault(n, x)
            case ast.Call(func=f, args=args) if f in _MATH:
                for a in args:
                    walk(a)
            case ast.Call():
                leaves.setdefault(format_expr(x), x)
            case ast.Unary(operand=o):
                walk(o)
            case ast.Binary(left=l, right=r):
                walk(l)
                walk(r)

    walk(e)
    keys = tuple(leaves)
    exact_keys = frozenset(k for k in keys if k in motivations)
    values = _compile(f"lambda C, M, P: ({''.join(source(x, motivations) + ', ' for x in leaves.values())})", e)

    def reads(C: Any, M: Any, P: Any) -> dict[str, Any]:
        return {k: Exact(v) if k in exact_keys else v for k, v in zip(keys, values(C, M, P))}

    return reads
