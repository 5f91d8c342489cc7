"""What-if missions: the compiled FSA with some of its motivational writers left out.

``missionctl sim --without Pining`` asks what the robot would have done if a
process, a reaction, a trigger's effects or an exception were not there. The
answer is a run of the same mission minus that part, so the change is made
here, on the FSA, and the executive runs it as it runs any mission. A trigger
left out keeps its condition (the transitions it guards are still taken) and
loses its effects; an exception left out is never raised.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from missionctl.compiler.fsa import FSA, Effects
from missionctl.diagnostics import BadInput, Diagnostic, did_you_mean


def removable(fsa: FSA) -> dict[str, str]:
    """Every name ``without`` accepts, with what it names (process, reaction, trigger effect, exception)."""
    names: dict[str, str] = {p.name: "process" for p in fsa.processes}
    for r in (*fsa.reactions, *(r for s in fsa.states for r in s.reactions)):
        names[r.label] = "reaction"
    for trigger, _ in (*(e for t in fsa.transitions for e in t.effects),
                       *(e for x in fsa.exceptions for e in x.effects)):
        names.setdefault(trigger, "trigger effect")
    for x in fsa.exceptions:
        names.setdefault(x.name, "exception")
    return names


def without(fsa: FSA, names: Iterable[str]) -> FSA:
    """``fsa`` without the named processes, reactions, trigger effects and exceptions; BadInput for unknown names."""
    gone = set(names)
    known = removable(fsa)
    problems = [Diagnostic(f"--without {n}: the mission has no process, reaction, trigger with effects or "
                           f"exception of that name", hint=did_you_mean(n, known) or _listing(known))
                for n in sorted(gone - set(known))]
    if problems:
        raise BadInput(problems)

    def effects(e: Effects) -> Effects:
        return tuple((trigger, a) for trigger, a in e if trigger not in gone)

    return replace(
        fsa,
        processes=tuple(p for p in fsa.processes if p.name not in gone),
        reactions=tuple(r for r in fsa.reactions if r.label not in gone),
        states=tuple(replace(s, reactions=tuple(r for r in s.reactions if r.label not in gone)) for s in fsa.states),
        transitions=tuple(replace(t, effects=effects(t.effects)) for t in fsa.transitions),
        exceptions=tuple(replace(x, effects=effects(x.effects)) for x in fsa.exceptions if x.name not in gone),
    )


def _listing(known: dict[str, str]) -> str:
    return "it has: " + ", ".join((f"'{n}'" if " " in n else n) + f" ({kind})" for n, kind in known.items())
