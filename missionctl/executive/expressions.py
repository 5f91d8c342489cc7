"""Compiled expressions: conditions and effects as fast Python closures.

The executive evaluates every condition of the current state each tick, so
expressions are translated once into Python source and compiled to lambdas of
``(C, M, P)``: the executive's context (percept queries, places, the current
waypoint), the motivational vector, and this tick's Percepts.
"""

from __future__ import annotations

import math
from typing import Any, Callable

from missionctl.language import ast

Evaluator = Callable[[Any, dict[str, float], Any], Any]

#: built-in names read straight from the Percepts record
_PERCEPT_ATTRS = {"sound_level", "sound_bearing", "bumped"}
#: built-in names the executive context answers
_CONTEXT_ATTRS = {"t", "clock", "time_in_state", "requester", "sound_source"}
_MATH = {"sin": "_m.sin", "cos": "_m.cos", "exp": "_m.exp", "abs": "abs", "min": "min", "max": "max",
         "clamp": "_clamp"}
#: percept functions whose first argument is a bare symbol, not a value
_SYMBOLIC = {"button", "request", "door", "outside"}
_OPS = {"and": "and", "or": "or", "==": "==", "!=": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">=",
        "+": "+", "-": "-", "*": "*", "/": "/"}


def _clamp(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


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
        case ast.Name(id="pi"):
            return repr(math.pi)
        case ast.Name(id=n) if n in motivations:
            return f"M[{n!r}]"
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


def compile_expr(e: ast.Expr, motivations: frozenset[str]) -> Evaluator:
    """A closure ``f(C, M, P)`` computing ``e``."""
    code = f"lambda C, M, P: {source(e, motivations)}"
    return eval(code, {"_m": math, "_clamp": _clamp, "__builtins__": {"abs": abs, "min": min, "max": max}})
