"""Constant arithmetic: the values of constant expressions, and what they tell before a run.

A division by a constant zero, or a constant that overflows, would stop every
run that reaches it, so it is an error where it is written; a motivation
compared with a constant it can never reach is a condition that never (or
always) holds, so it is a warning. The lowering, the timeline and the executive
read constants (periods, weights, thresholds) with ``const_value``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

from missionctl.compiler.builtins import CONSTANTS, FUNCTIONS
from missionctl.compiler.checker import Checker, fmt
from missionctl.language import ast


def const_value(e: ast.Expr) -> float | bool | None:
    """The value of a constant expression in SI (``0.5``, ``10 s``, ``-0.5 * pi``), else None."""
    if isinstance(e, ast.Number):
        return e.si
    if isinstance(e, ast.Bool):
        return e.value
    if isinstance(e, ast.Name) and e.id in CONSTANTS:
        return CONSTANTS[e.id]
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
            folded: float | bool = BINARY[e.op](a, b)
        except (ZeroDivisionError, KeyError, TypeError):
            return None
        return folded
    if isinstance(e, ast.Call) and e.func in FUNCTIONS and not e.kwargs:
        args = [const_value(x) for x in e.args]
        if any(v is None for v in args):
            return None
        try:
            return FUNCTIONS[e.func](*args)
        except (TypeError, ValueError, OverflowError):
            return None
    return None


BINARY: dict[str, Any] = {
    "+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b, "/": lambda a, b: a / b,
    "<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
    "==": lambda a, b: a == b, "!=": lambda a, b: a != b,
    "and": lambda a, b: bool(a) and bool(b), "or": lambda a, b: bool(a) or bool(b)}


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


def is_zero(e: ast.Expr) -> bool:
    """A bare ``0``: it stands for zero of any quantity (``sound_bearing > 0``)."""
    return isinstance(e, ast.Number) and e.unit is None and e.value == 0


def value(ck: Checker, e: ast.Expr) -> float | None:
    """The value of a constant quantity (in SI) the walk has met, else None."""
    if isinstance(e, ast.Number):
        return e.si
    if isinstance(e, ast.Name):
        return CONSTANTS.get(e.id)
    known = ck.consts.get(id(e))
    return known[1] if known is not None and known[0] is e else None


def fold(ck: Checker, e: ast.Binary) -> None:
    """Constant arithmetic: its value, or an error where it divides by zero or overflows."""
    a, b = value(ck, e.left), value(ck, e.right)
    if e.op == "/" and b == 0:
        ck.error("division by zero: the divisor is the constant 0", e.right.span,
                 "every run that evaluates this would stop with a fault")
    elif a is not None and b is not None:
        v = BINARY[e.op](a, b)
        if math.isfinite(v):
            ck.consts[id(e)] = (e, v)
        else:
            ck.error(f"the constant {fmt(a)} {e.op} {fmt(b)} overflows: numbers reach about 1.8e308",
                     e.span, "every run that evaluates this would stop with a fault")


def fold_call(ck: Checker, c: ast.Call) -> None:
    """A function of constants: its value, or an error where it overflows (``exp(800)``)."""
    got = [value(ck, a) for a in c.args]
    args = [v for v in got if v is not None]
    if len(args) < len(got):
        return
    try:
        v = FUNCTIONS[c.func](*args)
    except (OverflowError, ValueError, TypeError):
        v = math.inf
    if isinstance(v, (int, float)) and math.isfinite(v):
        ck.consts[id(c)] = (c, v)
    else:
        limit = " (exp overflows beyond about 709.78)" if c.func == "exp" else ""
        ck.error(f"the constant {c.func}({', '.join(fmt(a) for a in args)}) overflows{limit}", c.span,
                 "every run that evaluates this would stop with a fault")


def threshold(ck: Checker, e: ast.Binary) -> None:
    """Warn about a motivation compared with a constant it can never reach (or only just: ``m > 1``)."""
    flipped = {"<": ">", ">": "<", "<=": ">=", ">=": "<=", "==": "==", "!=": "!="}
    for m, c, op in ((e.left, e.right, e.op), (e.right, e.left, flipped[e.op])):
        if isinstance(m, ast.Name) and m.id in ck.a.motivations:
            v = const_value(c)
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                continue
            _, _, lo, hi = ck.a.motivations[m.id]
            if not lo <= v <= hi:
                ck.warn(f"threshold {fmt(v)} lies outside the range of '{m.id}' ({fmt(lo)} .. {fmt(hi)})",
                        c.span)
            elif (op == ">" and v == hi) or (op == "<" and v == lo):
                ck.warn(f"'{m.id} {op} {fmt(v)}' never holds: '{m.id}' is clamped to {fmt(lo)} .. {fmt(hi)}",
                        c.span)
