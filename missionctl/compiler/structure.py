"""The mission's FSA: states, transitions, exceptions, drive settings, and the warnings of its graph.

A mission has exactly one start state; transitions and exceptions go to states
it declares; the FSA stays within the language's limits (``language.limits``:
edges counted with ``any`` expanded and each exception once per state it
guards, which later steps compare in pairs). Once the mission has no error,
its graph says what a mission author wants to hear about: states nothing
reaches, non-terminal dead ends, transitions an earlier one shadows.
"""

from __future__ import annotations

from missionctl.compiler.bodies import behavior_call
from missionctl.compiler.builtins import SETTINGS
from missionctl.compiler.checker import Checker
from missionctl.compiler.folding import const_value
from missionctl.compiler.fsa import guarded
from missionctl.compiler.inference import expect
from missionctl.compiler.statements import actions, condition, duration, reaction, state_list
from missionctl.diagnostics import did_you_mean
from missionctl.events import RUN_OUTCOMES
from missionctl.language import ast
from missionctl.language.limits import LIMITS_HINT, MAX_EDGES, MAX_EXCEPTIONS


def mission(ck: Checker, m: ast.MissionDecl) -> None:
    """Check the mission; its graph's warnings only once nothing is wrong."""
    starts = [s for s in m.states if s.start]
    if not starts:
        ck.error(f"mission {m.name} has no start state: mark one `start state NAME`", m.span_of("name"))
    for extra in starts[1:]:
        ck.error(f"a second start state '{extra.name}' ('{starts[0].name}' is the start state): "
                 f"a mission has exactly one", extra.span_of("name"))
    counts(ck, m)
    for s in m.states:
        says = any(isinstance(a, ast.Outcome) for i in s.items if isinstance(i, ast.OnEnter) for a in i.actions)
        if s.terminal and s.name in RUN_OUTCOMES and not says:  # a run entering it having said none ends so named
            ck.error(f"terminal state '{s.name}': a run ending there would end as '{s.name}', the run's own "
                     f"outcome when {RUN_OUTCOMES[s.name]}", s.span_of("name"), "name the state otherwise")
        if s.assemblage is not None:
            behavior_call(ck, s.assemblage, None)
        for item in s.items:
            if isinstance(item, ast.Every):
                duration(ck, item.period, f"`every` in state {s.name}")
                actions(ck, item.actions, None)
            elif isinstance(item, ast.Reaction):
                reaction(ck, item, None)
            else:
                actions(ck, item.actions, None)
    for t in m.transitions:
        transition(ck, t)
    names: dict[str, ast.ExceptionDecl] = {}
    for x in m.exceptions:
        if x.name in names:
            ck.error(f"exception '{x.name}' is declared twice (first at {names[x.name].span})", x.span_of("name"))
        names[x.name] = x
        exception(ck, x)
    for r in m.reactions:
        reaction(ck, r, None)
    settings(ck, m.settings)
    if starts and not any(d.is_error for d in ck.a.diagnostics):
        graph_warnings(ck, m, starts[0])


def counts(ck: Checker, m: ast.MissionDecl) -> None:
    """At most MAX_EXCEPTIONS exceptions, and MAX_EDGES edges: transitions once ``any`` is expanded, and
    the states each exception guards (every non-terminal one without ``during``)."""
    if len(m.exceptions) > MAX_EXCEPTIONS:
        ck.error(f"too many exceptions: {len(m.exceptions):,}, at most {MAX_EXCEPTIONS:,}",
                 m.exceptions[MAX_EXCEPTIONS].span_of("name"), LIMITS_HINT)
        return
    others = sum(1 for s in m.states if not s.terminal)
    count = 0
    for item in m.items:
        if isinstance(item, ast.Transition) and item.sources == ("any",):
            target = ck.a.states.get(item.target)
            count += others - (target is not None and not target.terminal)
        elif isinstance(item, ast.Transition):
            count += len(item.sources)
        elif isinstance(item, ast.ExceptionDecl):
            count += len(item.during) if item.during else others
        else:
            continue
        if count > MAX_EDGES:
            ck.error(f"too many transitions and exceptions: with `any` expanded to the other non-terminal "
                     f"states ({others:,}) and each exception counted once per state it guards, more than "
                     f"{MAX_EDGES:,} by this one", item.span, LIMITS_HINT)
            return


def settings(ck: Checker, settings_: tuple[ast.Setting, ...]) -> None:
    """Drive settings: known names, once each, speeds; a constant one positive (and within the Nomad's reach)."""
    from missionctl.platform import MAX_SPEED

    seen: dict[str, ast.Setting] = {}
    for st in settings_:
        where = st.span_of("name")
        spec = SETTINGS.get(st.name)
        if spec is None:
            hint = did_you_mean(st.name, SETTINGS) or f"settings: {', '.join(SETTINGS)}"
            if st.name in ck.a.motivations:
                hint = f"a motivation is written in an action (on enter {{ {st.name} = ...; }}); {hint}"
            ck.error(f"unknown setting '{st.name}'", where, hint)
            continue
        if st.name in seen:
            ck.error(f"'{st.name}' is set twice (first at {seen[st.name].span})", where)
        seen[st.name] = st
        expect(ck, st.value, spec.type, None, f"the setting '{st.name}'")
        v = const_value(st.value)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            if v <= 0:
                ck.error(f"'{st.name}' must be faster than 0 m/s", st.value.span)
            elif st.name != "base_speed" and v > MAX_SPEED + 1e-9:
                ck.warn(f"'{st.name}' {v:g} m/s is beyond the Nomad 200's {MAX_SPEED:g} m/s: it drives at "
                        f"{MAX_SPEED:g} m/s at most", st.value.span)


def transition(ck: Checker, t: ast.Transition) -> None:
    if t.sources != ("any",):
        for i, src in enumerate(t.sources):
            if src not in ck.a.states:
                ck.error(f"unknown state '{src}'", t.span_of("sources", i), did_you_mean(src, ck.a.states))
            elif ck.a.states[src].terminal:
                ck.warn(f"never taken: '{src}' is terminal, the mission ends when it is entered",
                        t.span_of("sources", i))
    if t.target != "previous" and t.target not in ck.a.states:
        ck.error(f"unknown target state '{t.target}'", t.span_of("target"),
                 did_you_mean(t.target, [*ck.a.states, "previous"]))
    if t.target == "previous" and t.sources != ("any",) and ck.a.mission is not None:
        if ck.entered is None:
            ck.entered = {o.target for o in ck.a.mission.transitions} | {
                st.target for x in ck.a.mission.exceptions for st in x.strategies}
        for src in t.sources:
            s = ck.a.states.get(src)
            if s is not None and s.start and src not in ck.entered:
                ck.error(f"'{src}' is the start state and nothing enters it, so it has no previous state",
                         t.span_of("target"))
    condition(ck, t.condition, None, "a transition")
    actions(ck, t.actions, None)


def exception(ck: Checker, x: ast.ExceptionDecl) -> None:
    condition(ck, x.condition, None, f"exception {x.name}")
    state_list(ck, x.during, x, "during")
    for i, st in enumerate(x.strategies):
        if st.kind != "state":
            continue
        if st.target == "previous":
            ck.error("an exception cannot go to `previous`: name a state, `recover localize` or `replan`",
                     x.span_of("strategies", i))
        elif st.target not in ck.a.states:
            ck.error(f"unknown target state '{st.target}'", x.span_of("strategies", i),
                     did_you_mean(st.target or "", ck.a.states))
        elif i < len(x.strategies) - 1 and st.target not in guarded(x.during, ck.a.states.values()):
            ck.warn(f"never applied: after exception '{x.name}' sends the robot to '{st.target}', which it "
                    "does not guard, the stay is over and the chain starts again",
                    x.span_of("strategies", i + 1), "put the state last in the chain")


def graph_warnings(ck: Checker, m: ast.MissionDecl, start: ast.StateDecl) -> None:
    """Unreachable states, dead ends, and transitions an earlier one shadows."""
    import networkx as nx

    g = nx.DiGraph()
    g.add_nodes_from(ck.a.states)
    edges = expanded_transitions(m, ck.a.states)
    for src, t in edges:
        if t.target != "previous":
            g.add_edge(src, t.target)
    for x in m.exceptions:
        for st in x.strategies:
            if st.kind == "state" and st.target in ck.a.states:
                for src in guarded(x.during, ck.a.states.values()):
                    g.add_edge(src, st.target)
    for src, t in edges:  # `previous` leads back to whatever entered the source
        if t.target == "previous":
            for pred in list(g.predecessors(src)):
                g.add_edge(src, pred)
    reached = nx.descendants(g, start.name) | {start.name}
    sources = {src for src, _ in edges}
    for s in m.states:
        if s.name not in reached:
            ck.warn(f"state '{s.name}' is unreachable from the start state '{start.name}'", s.span_of("name"))
        elif not s.terminal and g.out_degree(s.name) == 0 and s.name not in sources:
            ck.warn(f"state '{s.name}' is a dead end: it is not terminal and nothing leads out of it",
                    s.span_of("name"), f"mark it `terminal state {s.name}` or add a transition from it")
    always: dict[str, ast.Transition] = {}
    earlier = _Earlier()
    for src, t in edges:
        first = always.get(src)
        same = earlier.first_with(src, t)
        if first is not None:
            ck.warn(f"never taken: the transition from '{src}' on line {first.span.line if first.span else '?'}"
                    f" is always true and is tested first", t.span)
        elif same is not None:
            ck.warn(f"never taken: the transition from '{src}' on line {same.span.line if same.span else '?'}"
                    f" has the same condition and is tested first", t.span)
        if const_value(t.condition) is True and first is None:
            always[src] = t


class _Earlier:
    """The transitions from each state so far, to find the first with a given condition: compared one by one
    while a state has few (equality stops at the first difference), by hash once it has many (one by one,
    3,000 transitions from a state took 16 s)."""

    FEW = 8

    def __init__(self) -> None:
        self.lists: dict[str, list[ast.Transition]] = {}
        self.indexes: dict[str, dict[ast.Expr, ast.Transition]] = {}

    def first_with(self, src: str, t: ast.Transition) -> ast.Transition | None:
        """The first transition from ``src`` with ``t``'s condition, before ``t``; then ``t`` is one of them."""
        before = self.lists.setdefault(src, [])
        if len(before) < self.FEW:
            same = next((o for o in before if o.condition == t.condition), None)
        else:
            index = self.indexes.get(src)
            if index is None:
                index = self.indexes[src] = {}
                for o in before:
                    index.setdefault(o.condition, o)
            same = index.setdefault(t.condition, t)
            same = same if same is not t else None
        before.append(t)
        return same


def expanded_transitions(m: ast.MissionDecl, states: dict[str, ast.StateDecl]) -> list[tuple[str, ast.Transition]]:
    """(source, transition) in file order, ``any`` expanded to every other non-terminal state."""
    out = []
    for t in m.transitions:
        if t.sources == ("any",):
            out += [(s, t) for s, d in states.items() if not d.terminal and s != t.target]
        else:
            out += [(s, t) for s in t.sources if s in states]
    return out
