"""Lints of the compiled FSA: mistakes that only show once triggers are inlined and defaults filled in.

The analysis (analysis.py) checks what the text says; these check what the
FSA will do, so they read the lowered conditions, where ``no_progress()`` has
its window and distance and a trigger is its condition.
"""

from __future__ import annotations

from missionctl.compiler.fsa import FSA, ExceptionRule
from missionctl.diagnostics import Diagnostic
from missionctl.language import ast


def lint(fsa: FSA) -> list[Diagnostic]:
    """Every FSA-level warning."""
    return [*shadowed_exceptions(fsa), *meaningless_arguments(fsa)]


#: the SI unit a quantity's value is in, as messages show it
_SI = {"length": " m", "duration": " s", "angle": " rad", "speed": " m/s"}


def meaningless_arguments(fsa: FSA) -> list[Diagnostic]:
    """A built-in's constant argument below the least that means anything (``AtGoal(x, -1 m)`` never holds):
    read where a trigger's or an assemblage's parameters have become the values given at their call."""
    from missionctl.compiler.builtins import BUILTINS
    from missionctl.compiler.folding import const_value

    calls = [(c.func, [(p.name, a) for p, a in zip(BUILTINS[c.func].params or (), c.args)])
             for c in fsa.calls() if c.func in BUILTINS]
    calls += [(sc.name, list(sc.args)) for s in fsa.states for sc in s.behavior.schemas]
    out: dict[tuple[str, Diagnostic], None] = {}  # an assemblage used by several states is said once
    for func, args in calls:
        params = {p.name: p for p in BUILTINS[func].params or ()} if func in BUILTINS else {}
        for name, arg in args:
            p, v = params.get(name), const_value(arg)
            if p is None or p.least is None or not isinstance(v, (int, float)) or isinstance(v, bool):
                continue
            if v < p.least:
                unit = _SI.get(str(p.type), "")
                d = Diagnostic(f"{func}()'s {name} is {v:g}{unit}, less than {p.least:g}{unit}: {p.below}", arg.span,
                               severity="warning")
                out[(func, d)] = None
    return sorted((d for _, d in out), key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0))


def shadowed_exceptions(fsa: FSA) -> list[Diagnostic]:
    """Exceptions that can never fire because an earlier one on the same states always fires first.

    Exceptions are tested in file order and the first that fires repairs the
    plan, which restarts the process monitor. So a later exception is shadowed
    when an earlier one guards every state it guards and its condition holds
    whenever the later one's does: the same condition, or a ``no_progress``
    with a window no longer and a distance no smaller (it is true first, and
    the repair restarts both windows).
    """
    out = []
    guards = [frozenset(fsa.guarded(x)) for x in fsa.exceptions]  # once each: every pair is compared
    for j, later in enumerate(fsa.exceptions):
        states = guards[j]
        for i, earlier in enumerate(fsa.exceptions[:j]):
            if states and states <= guards[i] and _fires_first(earlier, later):
                line = earlier.span.line if earlier.span else "?"
                out.append(Diagnostic(
                    f"never fires: exception '{earlier.name}' (line {line}) guards the same states and fires "
                    f"first whenever '{later.name}' would", later.span,
                    hint="give it a condition the earlier one does not cover, or put it first", severity="warning"))
                break
    return out


def _fires_first(earlier: ExceptionRule, later: ExceptionRule) -> bool:
    if earlier.condition == later.condition:
        return True
    a, b = _no_progress(earlier.condition), _no_progress(later.condition)
    return a is not None and b is not None and a[0] <= b[0] and a[1] >= b[1]


def _no_progress(e: ast.Expr) -> tuple[float, float] | None:
    """(window, distance) of a bare ``no_progress(...)`` with constant arguments."""
    from missionctl.compiler.folding import const_value

    if not (isinstance(e, ast.Call) and e.func == "no_progress" and len(e.args) == 2):
        return None
    window, distance = (const_value(x) for x in e.args)
    if isinstance(window, bool) or isinstance(distance, bool) or window is None or distance is None:
        return None
    return float(window), float(distance)
