"""The compiled mission: a finite state acceptor ready for the executive.

This is the contract between the compiler and the executive. Everything a
user wrote by name has been resolved: trigger calls are inlined into the
conditions that use them (their effects collected on the transitions they
guard, each still naming its trigger and where it was written), assemblages
are flattened into weighted primitive motor schemas with their arguments
substituted, ``any`` is expanded, durations are seconds.
Expressions are the language's own AST nodes (``missionctl.language.ast``);
the names left in them are motivations, built-in percepts (``sound_level``,
``t``, ...), map places, and bare symbols inside ``button()`` / ``request()``.
Calls left in them are built-in functions and percepts, with every default
argument filled in, positionally.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from functools import cached_property
from typing import Protocol

from missionctl.diagnostics import Diagnostic, Span
from missionctl.language.ast import Action, Binary, Call, Expr, Name, Number, Strategy, Unary


@dataclass(frozen=True)
class Motivation:
    """One variable of the motivational vector."""

    name: str
    initial: float
    lo: float = 0.0
    hi: float = 1.0


@dataclass(frozen=True)
class Process:
    """A motivational process: runs at t = P, 2P, ... while in ``during`` (always if empty)."""

    name: str
    period: float  # s
    during: tuple[str, ...]
    effects: tuple[Action, ...]


@dataclass(frozen=True)
class Reaction:
    """Actions on each rising edge of a condition; ``label`` names it in the event stream."""

    label: str
    condition: Expr
    actions: tuple[Action, ...]


@dataclass(frozen=True)
class Schema:
    """A primitive motor schema with its arguments (by parameter name) and weight."""

    name: str  # MoveToGoal | AvoidStaticObstacles | Noise | Stop | ...
    args: tuple[tuple[str, Expr], ...]
    weight: Expr


@dataclass(frozen=True)
class Behavior:
    """An instantiated assemblage: its primitive schemas, and its planned goal if any.

    When ``planned_goal`` is set, the planner turns it into waypoints on entry and
    the ``Waypoint()`` nodes inside the schemas' arguments stand for the current leg's
    waypoint.
    """

    name: str
    text: str  # as the user wrote it, e.g. "GoTo(fax_room)"
    schemas: tuple[Schema, ...]
    planned_goal: Expr | None = None
    leg_tolerance: float = 0.5  # m: the AtGoal of a leg


@dataclass(frozen=True)
class State:
    name: str
    behavior: Behavior
    start: bool = False
    terminal: bool = False
    on_enter: tuple[Action, ...] = ()
    on_exit: tuple[Action, ...] = ()
    every: tuple[tuple[float, tuple[Action, ...]], ...] = ()  # (period s, actions)
    reactions: tuple[Reaction, ...] = ()
    span: Span | None = field(default=None, compare=False)


#: a trigger's effects where the trigger guards a transition or exception: (trigger name, effect), file order
Effects = tuple[tuple[str, Action], ...]


@dataclass(frozen=True)
class Transition:
    """One edge, from exactly one state; per state, the FSA keeps file order.

    Taking it runs its own ``actions``, then its triggers' ``effects``.
    """

    source: str
    target: str  # a state name or "previous"
    condition: Expr
    actions: tuple[Action, ...]  # the transition's own actions
    cause: str  # the trigger name(s) or the condition text, for the event stream
    consumes: tuple[tuple[str, str], ...] = ()  # ("button"|"request", NAME) tested by the condition
    span: Span | None = field(default=None, compare=False)
    effects: Effects = ()

    @property
    def all_actions(self) -> tuple[Action, ...]:
        """What taking it runs, in order: its own actions, then its triggers' effects."""
        return (*self.actions, *(a for _, a in self.effects))


class _Named(Protocol):
    @property
    def name(self) -> str: ...
    @property
    def terminal(self) -> bool: ...


def guarded(during: tuple[str, ...], states: Iterable[_Named]) -> tuple[str, ...]:
    """The states an exception guards: its ``during`` states, or every non-terminal state."""
    return during or tuple(s.name for s in states if not s.terminal)


@dataclass(frozen=True)
class ExceptionRule:
    """Handled by the exception manager: a chain of strategies (a state, ``localize``, ``replan``).

    Successive firings during one stay in the guarded states apply them in order; the last repeats.
    """

    name: str
    condition: Expr
    during: tuple[str, ...]  # empty: every non-terminal state
    strategies: tuple[Strategy, ...]
    effects: Effects = ()  # its triggers' effects
    consumes: tuple[tuple[str, str], ...] = ()
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class FSA:
    """A compiled mission."""

    name: str
    source: str  # path of the mission file
    motivations: tuple[Motivation, ...]
    processes: tuple[Process, ...]
    reactions: tuple[Reaction, ...]  # mission-wide (top-level and mission-level), file order
    states: tuple[State, ...]
    transitions: tuple[Transition, ...]  # file order, ``any`` expanded in place
    exceptions: tuple[ExceptionRule, ...]
    places: tuple[str, ...] = ()  # map places the mission refers to
    outcomes: tuple[str, ...] = ()
    settings: tuple[tuple[str, Expr], ...] = ()  # drive settings (``max_speed``...), file order
    warnings: tuple[Diagnostic, ...] = field(default=(), compare=False)

    @property
    def start(self) -> State:
        return next(s for s in self.states if s.start)

    def state(self, name: str) -> State:
        return self._states[name]

    def transitions_from(self, name: str) -> tuple[Transition, ...]:
        return self._transitions_from.get(name, ())

    def guarded(self, rule: ExceptionRule) -> tuple[str, ...]:
        """The states ``rule`` guards."""
        return guarded(rule.during, self.states)

    def exceptions_in(self, name: str) -> tuple[ExceptionRule, ...]:
        """The exceptions that guard state ``name``, in file order."""
        return self._exceptions_in.get(name, ())

    # Indexes, made once per FSA when first asked: the executive, the timeline and the lints ask these for
    # every state, and a scan of all transitions or exceptions each time grows with the square of the mission.
    @cached_property
    def _states(self) -> dict[str, State]:
        return {s.name: s for s in self.states}

    @cached_property
    def _transitions_from(self) -> dict[str, tuple[Transition, ...]]:
        found: dict[str, list[Transition]] = {}
        for t in self.transitions:
            found.setdefault(t.source, []).append(t)
        return {name: tuple(ts) for name, ts in found.items()}

    @cached_property
    def _exceptions_in(self) -> dict[str, tuple[ExceptionRule, ...]]:
        found: dict[str, list[ExceptionRule]] = {}
        for x in self.exceptions:
            for name in self.guarded(x):
                found.setdefault(name, []).append(x)
        return {name: tuple(xs) for name, xs in found.items()}

    def conditions(self) -> Iterator[Expr]:
        """Every condition, in file order: transitions', exceptions', the reactions' (mission-wide, then each
        state's)."""
        yield from (t.condition for t in self.transitions)
        yield from (x.condition for x in self.exceptions)
        yield from (r.condition for r in self.reactions)
        yield from (r.condition for s in self.states for r in s.reactions)

    def calls(self) -> Iterator[Call]:
        """Every call in the conditions, in the order they are written (triggers inlined, defaults filled in)."""
        from missionctl.compiler.folding import children

        stack = list(self.conditions())[::-1]
        while stack:
            e = stack.pop()
            if isinstance(e, Call):
                yield e
            stack.extend(reversed(list(children(e))))  # left to right

    def operator_names(self, kind: str) -> tuple[str, ...]:
        """The names of ``kind`` (``request``, ``button``) the mission's conditions test, in file order: what an
        operator's events must name to be heard (the console's controls, a scenario's events)."""
        return tuple(dict.fromkeys(c.args[0].id for c in self.calls()
                                   if c.func == kind and c.args and isinstance(c.args[0], Name)))

    def thresholds(self) -> dict[str, set[float]]:
        """The numbers each motivation is compared with in a condition (the dashed lines of Fig. 7)."""
        found: dict[str, set[float]] = {m.name: set() for m in self.motivations}

        def walk(e: Expr) -> None:
            if isinstance(e, Binary):
                if e.op in ("<", "<=", ">", ">="):
                    for a, b in ((e.left, e.right), (e.right, e.left)):
                        if isinstance(a, Name) and a.id in found and isinstance(b, Number):
                            found[a.id].add(b.si)
                walk(e.left)
                walk(e.right)
            elif isinstance(e, Unary):
                walk(e.operand)

        for c in self.conditions():
            walk(c)
        return found
