"""Typed AST of the mission language, with source spans.

The Lark transformer builds these once; nothing downstream sees parse trees.
Spans never take part in equality, so ``parse(format(ast)) == ast`` is the
round-trip property. Expression nodes are shared with the compiled FSA (the
compiler inlines trigger and assemblage parameters into them), so there is one
expression vocabulary and one printer.

Every expression knows its ``depth`` and ``size`` from the moment it is built
(from its parts', one step), and one beyond the language's limits cannot be
built at all (``limits.TooComplex``): the parser and the compiler's inlining
both build bottom-up, so no walker of expressions ever meets one too deep to
recurse through or too large to finish.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Literal

from missionctl.diagnostics import Span
from missionctl.language.limits import MAX_DEPTH, MAX_SIZE, TooComplex
from missionctl.units import UNITS

#: how an action writes a motivation
AssignOp = Literal["=", "+=", "-="]
#: what one step of an exception's chain does: go to a state, localize, or plan around the blocked passage
StrategyKind = Literal["state", "localize", "replan"]


@dataclass(frozen=True)
class Node:
    """Base of every AST node: where it came from (not part of equality)."""

    span: Span | None = field(default=None, compare=False, repr=False, kw_only=True)
    #: spans of the names a node holds as plain strings (``name``, ``target``, ``path``;
    #: ``sources``, ``during``, ``kwargs`` are tuples, one span per name), for precise errors
    parts: dict[str, Span | tuple[Span | None, ...]] = field(
        default_factory=dict, compare=False, repr=False, kw_only=True)

    def span_of(self, part: str, index: int | None = None) -> Span | None:
        """Where a named part was written (the ``index``-th of a list); the node's span if unknown."""
        where = self.parts.get(part)
        if isinstance(where, tuple):
            where = where[index] if index is not None and 0 <= index < len(where) else None
        return where or self.span


# ----------------------------------------------------------------- expressions
class Expr(Node):
    """Base of expressions; a leaf's depth and size are 1, a composite's are set as it is built."""

    depth = 1
    size = 1


def _measure(node: Expr, parts: Iterable[Expr]) -> None:
    """Give a composite ``node`` its depth and size from its ``parts``; TooComplex beyond the limits."""
    depth = size = 1
    for p in parts:
        if p.depth >= depth:
            depth = p.depth + 1
        size += p.size
    _measured(node, depth, size)


def _measured(node: Expr, depth: int, size: int) -> None:
    if depth > MAX_DEPTH or size > MAX_SIZE:
        raise TooComplex(node, depth, size)
    # A frozen dataclass, and these are not fields (never compared): set past its __setattr__. (Not through
    # node.__dict__, which would make each node a dict of its own: 3 % of a 5,000-line compile.)
    _set(node, "depth", depth)
    _set(node, "size", size)


_set = object.__setattr__


@dataclass(frozen=True)
class Number(Expr):
    """A number as written, with its optional unit (``10 s``, ``0.5``)."""

    value: float
    unit: str | None = None

    @property
    def si(self) -> float:
        return self.value * UNITS[self.unit][1] if self.unit else self.value


@dataclass(frozen=True)
class String(Expr):
    value: str


@dataclass(frozen=True)
class Bool(Expr):
    value: bool


@dataclass(frozen=True)
class Name(Expr):
    """A motivation, percept, place, parameter or bare symbol (``fax_loaded``)."""

    id: str


@dataclass(frozen=True)
class PointLit(Expr):
    """``(x, y)``: lengths in metres unless they carry units."""

    x: Expr
    y: Expr

    def __post_init__(self) -> None:
        _measure(self, (self.x, self.y))


@dataclass(frozen=True)
class Call(Expr):
    """A call of a function, percept, trigger, motor schema or assemblage."""

    func: str
    args: tuple[Expr, ...] = ()
    kwargs: tuple[tuple[str, Expr], ...] = ()

    def __post_init__(self) -> None:
        if self.kwargs:
            _measure(self, (*self.args, *(v for _, v in self.kwargs)))
        elif self.args:
            _measure(self, self.args)


@dataclass(frozen=True)
class Unary(Expr):
    op: str  # "-" | "not"
    operand: Expr

    def __post_init__(self) -> None:
        _measured(self, self.operand.depth + 1, self.operand.size + 1)


@dataclass(frozen=True)
class Binary(Expr):
    op: str  # + - * / < <= > >= == != and or
    left: Expr
    right: Expr

    def __post_init__(self) -> None:  # the commonest node: its measure spelt out
        left, right = self.left, self.right
        depth = left.depth if left.depth > right.depth else right.depth
        _measured(self, depth + 1, left.size + right.size + 1)


@dataclass(frozen=True)
class Waypoint(Expr):
    """The planned parameter inside a compiled assemblage: the current leg's waypoint.

    Never written by users; the compiler puts it where a ``planned`` parameter was.
    """


# --------------------------------------------------------------------- actions
class Action(Node):
    """Base of actions (motivation effects, speech, outcomes)."""


@dataclass(frozen=True)
class Assign(Action):
    """``NAME += EXPR;`` / ``-=`` / ``=`` on a motivation."""

    target: str
    op: AssignOp
    value: Expr


@dataclass(frozen=True)
class Say(Action):
    text: Expr


@dataclass(frozen=True)
class Outcome(Action):
    name: str


# ---------------------------------------------------------------- declarations
@dataclass(frozen=True)
class Import(Node):
    path: str


@dataclass(frozen=True)
class MotivationDecl(Node):
    name: str
    initial: Expr
    range: tuple[Expr, Expr] | None = None


@dataclass(frozen=True)
class ProcessDecl(Node):
    name: str
    period: Expr
    during: tuple[str, ...] = ()
    effects: tuple[Action, ...] = ()


@dataclass(frozen=True)
class Reaction(Node):
    """``on CONDITION { ACTION... }``: runs on each rising edge of CONDITION."""

    condition: Expr
    actions: tuple[Action, ...] = ()


@dataclass(frozen=True)
class Param(Node):
    name: str
    default: Expr | None = None
    planned: bool = False


@dataclass(frozen=True)
class TriggerDecl(Node):
    name: str
    params: tuple[Param, ...]
    condition: Expr
    effects: tuple[Action, ...] = ()
    has_params: bool = False  # ``T()`` vs ``T``, kept for faithful printing


@dataclass(frozen=True)
class Member(Node):
    """One member of an assemblage: a motor schema or assemblage call, times a weight."""

    call: Call
    weight: Expr | None = None


@dataclass(frozen=True)
class AssemblageDecl(Node):
    name: str
    params: tuple[Param, ...]
    members: tuple[Member, ...]
    has_params: bool = False


# ------------------------------------------------------------------ the mission
@dataclass(frozen=True)
class OnEnter(Node):
    actions: tuple[Action, ...] = ()


@dataclass(frozen=True)
class OnExit(Node):
    actions: tuple[Action, ...] = ()


@dataclass(frozen=True)
class Every(Node):
    """``every DURATION { ... }`` inside a state: at each DURATION spent in it."""

    period: Expr
    actions: tuple[Action, ...] = ()


StateItem = OnEnter | OnExit | Every | Reaction


@dataclass(frozen=True)
class StateDecl(Node):
    name: str
    start: bool = False
    terminal: bool = False
    assemblage: Call | None = None  # None means Stop()
    items: tuple[StateItem, ...] = ()
    has_body: bool = False  # ``{ }`` vs ``;``


@dataclass(frozen=True)
class Transition(Node):
    """``FROM -> TO when CONDITION``; sources ``("any",)`` for ``any``, target may be ``previous``."""

    sources: tuple[str, ...]
    target: str
    condition: Expr
    actions: tuple[Action, ...] = ()
    has_body: bool = False


@dataclass(frozen=True)
class Strategy(Node):
    """One repair of an exception's chain: ``kind`` is ``state`` (``target`` names it),
    ``localize`` (``recover localize``) or ``replan``."""

    kind: StrategyKind = "state"
    target: str | None = None

    def __str__(self) -> str:
        return {"localize": "recover localize", "replan": "replan"}.get(self.kind) or str(self.target)


@dataclass(frozen=True)
class ExceptionDecl(Node):
    """``exception NAME when CONDITION [during STATES] -> STRATEGY [, STRATEGY]...;``.

    Successive firings during one stay in the guarded states apply the
    strategies in order; the last repeats.
    """

    name: str
    condition: Expr
    during: tuple[str, ...] = ()
    strategies: tuple[Strategy, ...] = (Strategy("replan"),)


@dataclass(frozen=True)
class Setting(Node):
    """``max_speed = 0.2 m/s;`` in a mission: how its robot drives (the names: ``compiler.builtins.SETTINGS``)."""

    name: str
    value: Expr


MissionItem = StateDecl | Transition | ExceptionDecl | Reaction | Setting


@dataclass(frozen=True)
class MissionDecl(Node):
    name: str
    items: tuple[MissionItem, ...] = ()

    @property
    def states(self) -> tuple[StateDecl, ...]:
        return tuple(i for i in self.items if isinstance(i, StateDecl))

    @property
    def transitions(self) -> tuple[Transition, ...]:
        return tuple(i for i in self.items if isinstance(i, Transition))

    @property
    def exceptions(self) -> tuple[ExceptionDecl, ...]:
        return tuple(i for i in self.items if isinstance(i, ExceptionDecl))

    @property
    def reactions(self) -> tuple[Reaction, ...]:
        return tuple(i for i in self.items if isinstance(i, Reaction))

    @property
    def settings(self) -> tuple[Setting, ...]:
        return tuple(i for i in self.items if isinstance(i, Setting))


Item = Import | MotivationDecl | ProcessDecl | Reaction | TriggerDecl | AssemblageDecl | MissionDecl


@dataclass(frozen=True)
class Module:
    """One parsed file, its items in file order."""

    path: str
    items: tuple[Item, ...] = ()

    def __eq__(self, other: object) -> bool:  # the path is where it came from, not what it says
        return isinstance(other, Module) and self.items == other.items

    def __hash__(self) -> int:
        return hash(self.items)
