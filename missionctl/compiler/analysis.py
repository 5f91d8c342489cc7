"""Semantic analysis: the order of the checks over a loaded program, and their diagnostics in file order.

It walks a program once and collects every error it finds (a user fixes a
file in one pass, not one error per run), then the warnings a mission author
wants to hear about. The checks live by job: declarations (``names``), types
and units of expressions (``inference``), constant arithmetic (``folding``),
trigger and assemblage bodies (``bodies``), motivations, processes and actions
(``statements``), and the mission's FSA (``structure``); what they share as
they walk is a ``checker.Checker``.
"""

from __future__ import annotations

from typing import Any

from missionctl.compiler import bodies, names, statements, structure
from missionctl.compiler.checker import Analysis, Checker, ParamInfo
from missionctl.language import ast

__all__ = ["Analysis", "ParamInfo", "analyse"]


def analyse(program: Any, floor_map: Any = None) -> Analysis:
    """Check a loaded program (``language.imports.Program``); diagnostics in file order."""
    a = Analysis(program, floor_map)
    _check(Checker(a, bodies.ensure_checked))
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


def _check(ck: Checker) -> None:
    """Declarations first (one namespace), then motivations (their ranges are read by thresholds), the main
    file's triggers and assemblages, processes, reactions, and the mission."""
    names.declare(ck)
    for m, *_ in list(ck.a.motivations.values()):
        statements.motivation(ck, m)
    decls: list[ast.TriggerDecl | ast.AssemblageDecl] = [*ck.a.triggers.values(), *ck.a.assemblages.values()]
    for decl in decls:
        if decl.span is None or decl.span.path == ck.main_path:
            bodies.ensure_checked(ck, decl.name, None)
    for p in ck.a.processes:
        statements.process(ck, p)
    for r in ck.a.reactions:
        statements.reaction(ck, r, None)
    if ck.a.mission is not None:
        structure.mission(ck, ck.a.mission)
