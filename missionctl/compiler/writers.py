"""Writers of a compiled FSA: readable text, ``missionctl-fsa/1`` JSON, Graphviz dot, Mermaid.

All four show the same machine. Expressions are printed back as mission text
(``language.printer``), so what a user reads is what they could have written.
``legs`` (state -> waypoints, from ``deliberative.preview.planned_legs`` with ``--map``)
adds the planned route of each state with a static goal.
"""

from __future__ import annotations

import io
import json
from typing import Any

from missionctl.compiler.fsa import FSA, Behavior, ExceptionRule, State
from missionctl.language.ast import Strategy
from missionctl.language.printer import format_action, format_expr

FORMAT = "missionctl-fsa/1"
FORMATS = ("text", "json", "dot", "mermaid")
Legs = dict[str, list[tuple[float, float]]]


def write(fsa: FSA, fmt: str, legs: Legs | None = None) -> str:
    """The FSA in ``fmt`` (one of ``FORMATS``), ending with a newline."""
    return {"text": to_text, "json": to_json, "dot": to_dot, "mermaid": to_mermaid}[fmt](fsa, legs)


# ------------------------------------------------------------------- json
def to_dict(fsa: FSA, legs: Legs | None = None) -> dict[str, Any]:
    """The ``missionctl-fsa/1`` document (docs/formats.md), plus the details the executive needs."""
    return {
        "format": FORMAT,
        "mission": fsa.name,
        "source": fsa.source,
        "motivations": {m.name: {"initial": m.initial, "range": [m.lo, m.hi]} for m in fsa.motivations},
        "processes": [{"name": p.name, "every": p.period, "during": list(p.during), "effects": _acts(p.effects)}
                      for p in fsa.processes],
        "reactions": [{"label": r.label, "when": format_expr(r.condition), "actions": _acts(r.actions)}
                      for r in fsa.reactions],
        "states": [_state(s, legs) for s in fsa.states],
        "transitions": [{"from": t.source, "to": t.target, "when": format_expr(t.condition), "cause": t.cause,
                         "actions": _acts(t.all_actions), "consumes": [list(c) for c in t.consumes],
                         "line": t.span.line if t.span else None} for t in fsa.transitions],
        "exceptions": [{"name": x.name, "when": format_expr(x.condition), "during": list(x.during),
                        "strategies": [{"kind": st.kind, "target": st.target} for st in x.strategies],
                        "actions": [format_action(a) for _, a in x.effects],
                        "consumes": [list(c) for c in x.consumes], "line": x.span.line if x.span else None}
                       for x in fsa.exceptions],
        "places": list(fsa.places),
        "outcomes": list(fsa.outcomes),
        "settings": {name: format_expr(value) for name, value in fsa.settings},
        "warnings": [{"message": w.message, "line": w.span.line if w.span else None,
                      "col": w.span.col if w.span else None} for w in fsa.warnings],
    }


def to_json(fsa: FSA, legs: Legs | None = None) -> str:
    return json.dumps(to_dict(fsa, legs), indent=2) + "\n"


def _state(s: State, legs: Legs | None) -> dict[str, Any]:
    out: dict[str, Any] = {
        "name": s.name, "start": s.start, "terminal": s.terminal, "assemblage": s.behavior.text,
        "line": s.span.line if s.span else None,
        "schemas": [{"name": x.name, "args": {k: format_expr(v) for k, v in x.args}, "weight": format_expr(x.weight)}
                    for x in s.behavior.schemas],
        "planned_goal": format_expr(s.behavior.planned_goal) if s.behavior.planned_goal is not None else None,
        "leg_tolerance": s.behavior.leg_tolerance,
        "on_enter": _acts(s.on_enter), "on_exit": _acts(s.on_exit),
        "every": [{"period": p, "actions": _acts(a)} for p, a in s.every],
        "reactions": [{"label": r.label, "when": format_expr(r.condition), "actions": _acts(r.actions)}
                      for r in s.reactions],
    }
    if legs and s.name in legs:
        out["legs"] = [list(w) for w in legs[s.name]]
    return out


def _acts(actions: tuple[Any, ...]) -> list[str]:
    return [format_action(a) for a in actions]


# -------------------------------------------------------------------- dot
def to_dot(fsa: FSA, legs: Legs | None = None) -> str:
    """Graphviz: states as boxes (terminal ones doubled), exceptions dashed, ``previous`` a history node."""
    out = [f"digraph {_q(fsa.name)} {{",
           "    rankdir=LR;",
           '    node [shape=box, style=rounded, fontname="Helvetica", fontsize=11];',
           '    edge [fontname="Helvetica", fontsize=9];',
           '    __start [shape=point, width=0.15, label=""];']
    for s in fsa.states:
        label = f"{s.name}\n{s.behavior.text}"
        if legs and s.name in legs:
            label += f"\n{len(legs[s.name])} waypoints"
        extra = ", peripheries=2" if s.terminal else ""
        out.append(f"    {_q(s.name)} [label={_q(label)}{extra}];")
    out.append(f"    __start -> {_q(fsa.start.name)};")
    if any(t.target == "previous" for t in fsa.transitions):
        out.append('    __previous [shape=circle, label="H", tooltip="previous state"];')
    for t in fsa.transitions:
        target = "__previous" if t.target == "previous" else _q(t.target)
        out.append(f"    {_q(t.source)} -> {target} [label={_q(t.cause)}];")
    for x, step, st in strategy_steps(fsa):
        label = f"{x.name}{step}: {format_expr(x.condition)}"
        for src in fsa.guarded(x):
            if st.kind == "state":
                out.append(f"    {_q(src)} -> {_q(st.target or '')} [label={_q(label)}, style=dashed, color=red];")
            else:
                out.append(f"    {_q(src)} -> {_q(src)} [label={_q(f'{label} / {st}')}, style=dashed, "
                           f"color=red];")
    out.append("}")
    return "\n".join(out) + "\n"


def strategy_steps(fsa: FSA) -> list[tuple[ExceptionRule, str, Strategy]]:
    """Each strategy of each exception, with its place in the chain (" (2)") when there are several."""
    return [(x, f" ({i + 1})" if len(x.strategies) > 1 else "", st)
            for x in fsa.exceptions for i, st in enumerate(x.strategies)]


def _q(text: str) -> str:
    """A dot quoted string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


# ---------------------------------------------------------------- mermaid
def to_mermaid(fsa: FSA, legs: Legs | None = None) -> str:
    """A Mermaid ``stateDiagram-v2``; exceptions are marked with their name."""
    out = ["stateDiagram-v2"]
    for s in fsa.states:
        out.append(f"    {s.name} : {_m(s.behavior.text)}")
    out.append(f"    [*] --> {fsa.start.name}")
    if any(t.target == "previous" for t in fsa.transitions):
        out.append('    state "previous" as previous_state')
    for t in fsa.transitions:
        target = "previous_state" if t.target == "previous" else t.target
        out.append(f"    {t.source} --> {target} : {_m(t.cause)}")
    for x, step, st in strategy_steps(fsa):
        for src in fsa.guarded(x):
            target = st.target if st.kind == "state" and st.target is not None else src
            what = "" if st.kind == "state" else f" / {st}"
            out.append(f"    {src} --> {target} : {_m(f'exception {x.name}{step}: {format_expr(x.condition)}{what}')}")
    for s in fsa.states:
        if s.terminal:
            out.append(f"    {s.name} --> [*]")
    return "\n".join(out) + "\n"


def _m(text: str) -> str:
    """Mermaid label text: its statement separator and markup characters as entity codes."""
    return "".join(_MERMAID.get(c, c) for c in text)


_MERMAID = {";": "#59;", "#": "#35;", "<": "#lt;", ">": "#gt;", '"': "#quot;", "{": "#123;", "}": "#125;"}


# ------------------------------------------------------------------- text
def to_text(fsa: FSA, legs: Legs | None = None) -> str:
    """Tables of motivations, processes, states, transitions, exceptions and reactions (rich)."""
    from rich.console import Console
    from rich.table import Table

    buf = io.StringIO()
    console = Console(file=buf, width=120, color_system=None, highlight=False)
    console.print(f"mission {fsa.name}  ({fsa.source})", style="bold")
    if fsa.settings:
        console.print("drive: " + ", ".join(f"{name} = {format_expr(value)}" for name, value in fsa.settings))
    if fsa.motivations:
        t = Table(title="motivations", title_justify="left")
        for col in ("name", "initial", "range"):
            t.add_column(col)
        for m in fsa.motivations:
            t.add_row(m.name, f"{m.initial:g}", f"{m.lo:g} .. {m.hi:g}")
        console.print(t)
    if fsa.processes:
        t = Table(title="processes", title_justify="left")
        for col in ("name", "every", "during", "effects"):
            t.add_column(col)
        for p in fsa.processes:
            t.add_row(p.name, f"{p.period:g} s", ", ".join(p.during) or "always", "\n".join(_acts(p.effects)))
        console.print(t)
    t = Table(title="states", title_justify="left")
    for col in ("state", "behavior", "actions"):
        t.add_column(col)
    for s in fsa.states:
        flags = " ".join(f for f, on in (("start", s.start), ("terminal", s.terminal)) if on)
        t.add_row(s.name + (f" ({flags})" if flags else ""), _behavior_text(s.behavior, legs, s.name),
                  "\n".join(_state_actions(s)))
    console.print(t)
    t = Table(title="transitions (tested in this order)", title_justify="left")
    for col in ("from", "to", "when", "then"):
        t.add_column(col)
    for tr in fsa.transitions:
        t.add_row(tr.source, tr.target, tr.cause, "\n".join(_acts(tr.all_actions)))
    console.print(t)
    if fsa.exceptions:
        t = Table(title="exceptions (tested before the transitions)", title_justify="left")
        for col in ("name", "when", "during", "strategy"):
            t.add_column(col)
        for x in fsa.exceptions:
            t.add_row(x.name, format_expr(x.condition), ", ".join(x.during) or "any",
                      "-> " + ", ".join(str(st) for st in x.strategies))
        console.print(t)
    if fsa.reactions:
        t = Table(title="reactions (on each rising edge, in every state)", title_justify="left")
        for col in ("when", "then"):
            t.add_column(col)
        for r in fsa.reactions:
            t.add_row(r.label, "\n".join(_acts(r.actions)))
        console.print(t)
    return buf.getvalue()


def _behavior_text(b: Behavior, legs: Legs | None, state: str) -> str:
    lines = [b.text]
    if b.name != b.schemas[0].name or len(b.schemas) > 1:
        lines += [f"  {x.name}({', '.join(format_expr(v) for _, v in x.args)}) * {format_expr(x.weight)}"
                  for x in b.schemas]
    if b.planned_goal is not None:
        lines.append(f"  planned goal: {format_expr(b.planned_goal)}")
    if legs and state in legs:
        lines.append("  legs: " + " -> ".join(f"({x:.2f}, {y:.2f})" for x, y in legs[state]))
    return "\n".join(lines)


def _state_actions(s: State) -> list[str]:
    out = [f"on enter: {a}" for a in _acts(s.on_enter)] + [f"on exit: {a}" for a in _acts(s.on_exit)]
    out += [f"every {p:g} s: {' '.join(_acts(a))}" for p, a in s.every]
    out += [f"{r.label.split(': ', 1)[-1]}: {' '.join(_acts(r.actions))}" for r in s.reactions]
    return out
