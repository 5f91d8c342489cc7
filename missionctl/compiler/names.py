"""Declarations: one namespace for all files, the one mission, and what each name is.

Declarations of every file of a program (the mission and the libraries it
imports) share one namespace, apart from the built-in names; a file compiles
to exactly one mission, whose states are its own namespace. A name used where
it cannot be is described by what it is ("'Go' is a state, not a value").
"""

from __future__ import annotations

from typing import Any

from missionctl.compiler.builtins import BUILTINS, SCHEMAS, Builtin
from missionctl.compiler.checker import Checker, Scope
from missionctl.diagnostics import Span
from missionctl.language import ast

#: what the language calls each kind of declaration, for messages
_KIND = {ast.MotivationDecl: "motivation", ast.ProcessDecl: "process", ast.TriggerDecl: "trigger",
         ast.AssemblageDecl: "assemblage", ast.MissionDecl: "mission"}


def declare(ck: Checker) -> None:
    """Every declaration of every file into the namespace; the mission and its states."""
    missions: list[ast.MissionDecl] = []
    for module in ck.a.program.modules:
        for item in module.items:
            if isinstance(item, ast.Import):
                continue
            if isinstance(item, ast.Reaction):
                ck.a.reactions.append(item)
                continue
            if isinstance(item, ast.MissionDecl):
                missions.append(item)
                continue
            declare_name(ck, item)
    if not missions:
        ck.error("no mission in this file: declare one with `mission NAME { ... }`", Span(ck.main_path, 1, 1))
    for extra in missions[1:]:
        ck.error(f"a second mission '{extra.name}': a file compiles to exactly one mission "
                 f"('{missions[0].name}' is declared at {missions[0].span})", extra.span_of("name"))
    if missions:
        ck.a.mission = missions[0]
        for s in missions[0].states:
            if s.name in ck.a.states:
                ck.error(f"state '{s.name}' is declared twice (first at {ck.a.states[s.name].span})",
                         s.span_of("name"))
            else:
                ck.a.states[s.name] = s


def declare_name(ck: Checker, item: Any) -> None:
    name, where = item.name, item.span_of("name")
    kind = _KIND[type(item)]
    if name in BUILTINS and not (kind == "assemblage" and name in SCHEMAS):
        ck.error(f"'{name}' is a built-in {builtin_kind(BUILTINS[name])}; choose another name for "
                 f"this {kind}", where)
        return
    if name in ck.decl_at:
        ck.error(f"'{name}' is already declared at {ck.decl_at[name]}", where)
        return
    ck.decl_at[name] = item.span
    if isinstance(item, ast.MotivationDecl):
        ck.a.motivations[name] = (item, 0.0, 0.0, 1.0)
    elif isinstance(item, ast.ProcessDecl):
        ck.a.processes.append(item)
    elif isinstance(item, ast.TriggerDecl):
        ck.a.triggers[name] = item
    elif isinstance(item, ast.AssemblageDecl):
        ck.a.assemblages[name] = item


def describe(ck: Checker, n: str, scope: Scope) -> str | None:
    """What a name is, when it is not something that can be read or written here."""
    if scope is not None and n in scope:
        return "a parameter"
    if n in ck.a.states:
        return "a state"
    if n in ck.a.assemblages:
        return "an assemblage"
    if n in BUILTINS:
        b = BUILTINS[n]
        return f"a built-in {builtin_kind(b)}" + ("" if not b.callable else " (call it with parentheses)")
    if n in ck.a.triggers:
        return "a trigger"
    if any(p.name == n for p in ck.a.processes):
        return "a process"
    return None


def builtin_kind(b: Builtin) -> str:
    """What messages call a kind of built-in."""
    return {"percept": "percept", "function": "function", "constant": "constant", "schema": "motor schema"}[b.kind]
