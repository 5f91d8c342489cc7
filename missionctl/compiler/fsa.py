"""The compiled mission: a finite state acceptor ready for the executive.

This is the contract between the compiler and the executive. Everything a
user wrote by name has been resolved: trigger calls are inlined into the
conditions that use them (their effects collected on the transitions they
guard), assemblages are flattened into weighted primitive motor schemas with
their arguments substituted, ``any`` is expanded, durations are seconds.
Expressions are the language's own AST nodes (``missionctl.language.ast``);
the names left in them are motivations, built-in percepts (``sound_level``,
``t``, ...), map places, and bare symbols inside ``button()`` / ``request()``.
Calls left in them are built-in functions and percepts, with every default
argument filled in, positionally.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Protocol

from missionctl.diagnostics import Diagnostic, Span
from missionctl.language.ast import Action, Expr, Strategy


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


@dataclass(frozen=True)
class Transition:
    """One edge, from exactly one state; per state, the FSA keeps file order."""

    source: str
    target: str  # a state name or "previous"
    condition: Expr
    actions: tuple[Action, ...]  # the transition's own actions, then its triggers' effects
    cause: str  # the trigger name(s) or the condition text, for the event stream
    consumes: tuple[tuple[str, str], ...] = ()  # ("button"|"request", NAME) tested by the condition
    span: Span | None = field(default=None, compare=False)


class _Named(Protocol):
    name: str
    terminal: bool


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
    actions: tuple[Action, ...] = ()  # its triggers' effects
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
    warnings: tuple[Diagnostic, ...] = field(default=(), compare=False)

    @property
    def start(self) -> State:
        return next(s for s in self.states if s.start)

    def state(self, name: str) -> State:
        return next(s for s in self.states if s.name == name)

    def transitions_from(self, name: str) -> tuple[Transition, ...]:
        return tuple(t for t in self.transitions if t.source == name)

    def guarded(self, rule: ExceptionRule) -> tuple[str, ...]:
        """The states ``rule`` guards."""
        return guarded(rule.during, self.states)
