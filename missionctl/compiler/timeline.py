"""The motivational timeline: when each motivated condition can become true, from the compiled FSA alone.

A mission's motivations are piecewise constant: they change only when a
process fires (on the mission-time grid t = P, 2P, ...), when a state's
``every`` action fires (at k x its period after entering), and in jumps when
a transition, a trigger or an exception is taken or a state is entered or
left. So the values in a state follow from the values on entering it and the
writers that run there, and a condition ``m > c`` (or ``<=``, a conjunction,
...) becomes true at one of the writers' firings. This module follows that
from the start state along every simple path of the FSA (no state twice:
loops, ``previous`` and a state's transition to itself are not unrolled) and
says, for each transition and exception whose condition reads a motivation,
the earliest and the latest time after entering its state at which the
condition becomes true, or that it already holds on entry, or that it never
can.

What it assumes, in the order it matters (docs/timeline.md says it for users):

- Time spent in earlier states is an interval, and so is the mission time at
  which a state is entered; a process's first firing after entering is then
  anywhere in (0, P] unless the entry time is known exactly (the start state
  at 0, and states entered by a motivated condition from such a state).
- Motivations are intervals of exact fixed-point values (``motivation.vector``),
  one interval each (no relation between two is kept). Where firings of
  opposite sign may come in either order, the bounds take the worst order,
  so an interval is never narrower than the truth.
- Writes by transitions, triggers, exceptions and state entry and exit are
  jumps at the moment they are taken. A reaction may fire at any time (its
  condition reads percepts), so a motivation it raises may be at its top from
  the moment a state is entered, and one it lowers at its bottom. An effect
  that is not a constant (a circadian rhythm) may be any value in the range
  once it may have run.
- Conditions are read atom by atom: ``m OP constant`` (exact, in fixed point),
  ``time_in_state OP duration``, with a map ``AtGoal`` of the state's own
  planned goal, which holds after the state's travel time (``TravelModel``),
  and with a scenario's events ``request(NAME)`` (from the scenario's next
  request on) and ``button(NAME)`` (surely by its next press). Any other atom
  (percepts, operator events of no scenario, a motivation against another)
  may hold at any time and is never sure to.
- ``expected`` is the same analysis again with every trip at its nominal time.
"""

from __future__ import annotations

import heapq
import math
import operator
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, NamedTuple

from missionctl.compiler.folding import const_value
from missionctl.compiler.fsa import FSA, ExceptionRule, State, Transition
from missionctl.diagnostics import Diagnostic, Span
from missionctl.fixedpoint import decimal, fixed
from missionctl.language import ast
from missionctl.language.printer import format_expr

INF = math.inf
_EPS = 1e-6
#: simple paths explored before the analysis stops (a warning says so)
MAX_PATHS = 5000
#: the farthest the analysis looks into one state (s of time in it)
HORIZON = 24 * 3600.0
#: firings of all writers of one state followed before the analysis stops looking further
MAX_EVENTS = 4000

Box = dict[str, tuple[int, int]]
#: the values a motivation can take: r (mod g) for r in the set; g = 0: just those values
Lattice = tuple[int, frozenset[int]]


# ---------------------------------------------------------------- conditions
@dataclass(frozen=True)
class _Conj:
    """One disjunct of a condition: per-motivation bounds (fixed point, inclusive), time bounds, other atoms."""

    bounds: tuple[tuple[str, int, int], ...] = ()
    in_state: tuple[float, float] = (0.0, INF)  # time_in_state between these
    travel: bool = False  # holds once the state's travel is over
    may: float = -INF  # mission time from which it may hold (an operator event not yet come cannot)
    sure: float = -INF  # mission time from which it surely holds; INF: never sure (a percept the text cannot decide)


#: when each operator event's percept (``request(NAME)``, ``button(NAME)``) may and surely holds, in mission time
Pending = dict[tuple[str, str], tuple[float, float]]


def _dnf(e: ast.Expr, motivations: frozenset[str], goal: ast.Expr | None, pending: Pending,
         negate: bool = False) -> list[_Conj]:
    """``e`` (negated when ``negate``) as a list of conjunctions, of which any one makes it true."""
    if isinstance(e, ast.Unary) and e.op == "not":
        return _dnf(e.operand, motivations, goal, pending, not negate)
    if isinstance(e, ast.Binary) and e.op in ("and", "or"):
        left, right = (_dnf(e.left, motivations, goal, pending, negate),
                       _dnf(e.right, motivations, goal, pending, negate))
        if (e.op == "or") != negate:
            return left + right
        return [_meet(a, b) for a in left for b in right][:256]
    if isinstance(e, ast.Bool):
        return [_Conj()] if e.value != negate else []
    if isinstance(e, ast.Binary) and e.op in _FLIP:
        for side, other, op in ((e.left, e.right, e.op), (e.right, e.left, _FLIP[e.op])):
            if negate:
                op = _NEGATE[op]
            c = const_value(other)
            if not isinstance(c, (int, float)) or isinstance(c, bool):
                continue
            if isinstance(side, ast.Name) and side.id in motivations:
                return [_Conj(bounds=((side.id, lo, hi),)) for lo, hi in _int_ranges(op, fixed(c))]
            if isinstance(side, ast.Name) and side.id == "time_in_state":
                return [_Conj(in_state=r) for r in _time_ranges(op, float(c))]
    if (goal is not None and isinstance(e, ast.Call) and e.func == "at_goal" and e.args and e.args[0] == goal
            and not negate):
        return [_Conj(travel=True)]
    if (isinstance(e, ast.Call) and e.func in ("request", "button") and e.args and isinstance(e.args[0], ast.Name)
            and (e.func, e.args[0].id) in pending and not negate):
        may, sure = pending[(e.func, e.args[0].id)]
        return [_Conj(may=may, sure=sure)]
    return [_Conj(sure=INF)]


_FLIP = {"<": ">", ">": "<", "<=": ">=", ">=": "<=", "==": "==", "!=": "!="}
_NEGATE = {"<": ">=", ">=": "<", ">": "<=", "<=": ">", "==": "!=", "!=": "=="}


def _int_ranges(op: str, c: int) -> list[tuple[int, int]]:
    big = 1 << 80
    return {">": [(c + 1, big)], ">=": [(c, big)], "<": [(-big, c - 1)], "<=": [(-big, c)], "==": [(c, c)],
            "!=": [(-big, c - 1), (c + 1, big)]}[op]


def _time_ranges(op: str, c: float) -> list[tuple[float, float]]:
    """Time in state for ``time_in_state OP c``: from the first tick past ``c`` (within a tick)."""
    return {">": [(c, INF)], ">=": [(c, INF)], "<": [(0.0, c)], "<=": [(0.0, c)], "==": [(c, c)],
            "!=": [(0.0, INF)]}[op]


def _meet(a: _Conj, b: _Conj) -> _Conj:
    bounds: dict[str, tuple[int, int]] = {}
    for name, lo, hi in (*a.bounds, *b.bounds):
        was = bounds.get(name, (lo, hi))
        bounds[name] = (max(was[0], lo), min(was[1], hi))
    return _Conj(tuple((n, lo, hi) for n, (lo, hi) in bounds.items()),
                 (max(a.in_state[0], b.in_state[0]), min(a.in_state[1], b.in_state[1])),
                 a.travel or b.travel, max(a.may, b.may), max(a.sure, b.sure))


def _can(dnf: list[_Conj], box: Box, tau: float, travel: tuple[float, float], t: tuple[float, float]) -> bool:
    """Whether some run with values in ``box`` at ``tau`` in a state entered at mission time in ``t`` makes the
    condition true."""
    return any(all(box[n][0] <= hi and lo <= box[n][1] for n, lo, hi in c.bounds)
               and c.in_state[0] - _EPS <= tau <= c.in_state[1] + _EPS
               and (not c.travel or tau >= travel[0] - _EPS) and t[1] + tau >= c.may - _EPS for c in dnf)


def _operator_times(c: _Conj, t: tuple[float, float]) -> tuple[float, ...]:
    """When, in a state entered at mission time in ``t``, an operator event of ``c`` may and surely has come
    (those that are finite)."""
    return tuple(x for x in (c.may - t[1] if math.isfinite(c.may) else INF, c.sure - t[0]) if math.isfinite(x))


def _must(dnf: list[_Conj], box: Box, tau: float, travel: tuple[float, float], t: tuple[float, float]) -> bool:
    """Whether every run with values in ``box`` at ``tau`` makes the condition true."""
    return any(all(lo <= box[n][0] and box[n][1] <= hi for n, lo, hi in c.bounds)
               and c.in_state[0] - _EPS <= tau <= c.in_state[1] + _EPS
               and (not c.travel or tau >= travel[1] - _EPS) and t[0] + tau >= c.sure - _EPS for c in dnf)


# ---------------------------------------------------------------- writers
@dataclass(frozen=True)
class _Writer:
    """A motivation effect that runs while in a state: a process (on the mission-time grid) or an ``every``."""

    target: str
    op: str
    value: int | None  # the constant operand in fixed point; None when it is not a constant
    period: float
    grid: bool  # True: fires at t = P, 2P, ... of mission time; False: at k x P after entering
    rank: int  # the executive's order within one tick


class _Event(NamedTuple):
    """One firing of a writer, somewhere in [start, end] of time in the state, with the writer's effect.

    A tuple: ``_bound`` unpacks some half a million of them for the fax mission's timeline.
    """

    start: float
    end: float
    exact: bool  # known to the tick
    op: str
    value: int | None
    rank: int  # the writer's order within one tick
    rises: bool  # the effect moves the value up


def _event(start: float, end: float, exact: bool, w: _Writer) -> _Event:
    return _Event(start, end, exact, w.op, w.value, w.rank, w.value is not None and _rises(w.op, w.value))


def _writers(fsa: FSA, state: State) -> list[_Writer]:
    out: list[_Writer] = []
    for p in fsa.processes:
        if not p.during or state.name in p.during:
            out += [_Writer(a.target, a.op, _constant(a.value), p.period, True, len(out) + i)
                    for i, a in enumerate(_assigns(p.effects))]
    for period, actions in state.every:
        out += [_Writer(a.target, a.op, _constant(a.value), period, False, len(out) + i)
                for i, a in enumerate(_assigns(actions))]
    return out


def _reaction_writes(fsa: FSA, state: State) -> list[ast.Assign]:
    """Effects of reactions that may run in ``state``: at times the text does not say."""
    return [a for r in (*fsa.reactions, *state.reactions) for a in _assigns(r.actions)]


def _written(writers: list[_Writer], reacting: list[ast.Assign]) -> set[str]:
    """The motivations that can change while in a state: its processes' and ``every``s' targets, its reactions'."""
    return {w.target for w in writers} | {a.target for a in reacting}


def _assigns(actions: Iterable[ast.Action]) -> list[ast.Assign]:
    return [a for a in actions if isinstance(a, ast.Assign)]


def _constant(e: ast.Expr) -> int | None:
    v = const_value(e)
    return None if v is None or isinstance(v, bool) else fixed(v)


def _first_firing(t: tuple[float, float], period: float) -> tuple[float, float]:
    """When, in the state, a process of ``period`` first fires after an entry at mission time in ``t``."""
    a, b = t
    if math.isinf(b) or b - a >= period - _EPS:
        return (0.0, period)
    ja, jb = math.floor((a + _EPS) / period), math.floor((b + _EPS) / period)
    if ja != jb:
        return (0.0, period)
    return ((jb + 1) * period - b, (ja + 1) * period - a)


def _events(writers: list[_Writer], t: tuple[float, float], until: float) -> tuple[dict[str, list[_Event]], float]:
    """The writers' firings up to ``until`` in the state, by the motivation they write, in order of their start;
    and where they were cut: the first MAX_EVENTS in time order (all writers' alike: a process every 1 ms no
    longer uses them all before a slow one fires), INF when none was left out."""
    def firings(i: int, w: _Writer) -> Iterator[tuple[float, int, float]]:
        lo, hi = _first_firing(t, w.period) if w.grid else (w.period, w.period)
        k = 0
        while lo + k * w.period <= until + _EPS:
            yield lo + k * w.period, i, hi + k * w.period
            k += 1

    out: dict[str, list[_Event]] = {}
    cut = INF
    for n, (start, i, end) in enumerate(heapq.merge(*(firings(i, w) for i, w in enumerate(writers)))):
        if n == MAX_EVENTS:
            cut = start
            break
        w = writers[i]
        out.setdefault(w.target, []).append(_event(start, end, end - start < _EPS, w))
    return out, cut


def _step(x: int, op: str, value: int, lo: int, hi: int) -> int:
    v = x + value if op == "+=" else x - value if op == "-=" else value
    return lo if v < lo else hi if v > hi else v


def _rises(op: str, value: int) -> bool:
    return (op == "+=" and value > 0) or (op == "-=" and value < 0)


def _drift(writers: list[_Writer], m: str) -> float:
    """How fast the constant ``+=`` / ``-=`` writers move ``m`` on average, fixed-point units a second."""
    return sum((w.value if w.op == "+=" else -w.value) / w.period for w in writers
               if w.target == m and w.value is not None and w.op != "=")


def _bound(x: int, events: list[_Event], tau: float, lo: int, hi: int, upper: bool) -> int:
    """The highest (``upper``) or lowest value from ``x`` after the firings that can have run by ``tau``.

    For the highest, a firing that raises runs as late as it can (never clamped
    at the top before a lowering one) if it can have run at all, and one that
    lowers runs as early as it can, only if it must have run; the other way
    round for the lowest. Firings known to the tick keep the executive's order.
    An assignment or a non-constant effect whose time is not known makes any
    value in the range possible from its earliest time on.
    """
    by = tau + _EPS
    scheduled: list[tuple[float, float, str, int]] = []  # (when, order within the tick, op, value)
    for start, end, exact, op, value, rank, rises in events:  # in order of their start
        if start > by:
            break
        if value is None or (op == "=" and not exact):
            return hi if upper else lo  # anything is possible from here on
        if exact:
            if end <= by:
                scheduled.append((end, rank, op, value))
        elif rises == upper:  # moves the value the way this bound goes
            scheduled.append((min(end, tau), math.inf, op, value))
        elif end <= by:
            scheduled.append((start, -math.inf, op, value))
    scheduled.sort(key=_WHEN)  # stable: firings at one time and order keep their order of start
    for _, _, op, value in scheduled:
        x = _step(x, op, value, lo, hi)
    return x


_WHEN = operator.itemgetter(0, 1)


# ---------------------------------------------------------------- entries
@dataclass(frozen=True)
class Entry:
    """How a state can be entered along one path: mission time and each motivation, as intervals."""

    t: tuple[float, float]
    box: Box
    lattice: dict[str, Lattice]

    def hull(self, other: Entry) -> Entry:
        box = {m: (min(self.box[m][0], other.box[m][0]), max(self.box[m][1], other.box[m][1])) for m in self.box}
        return Entry((min(self.t[0], other.t[0]), max(self.t[1], other.t[1])), box,
                     {m: _join(self.lattice[m], other.lattice[m]) for m in self.lattice})


def _join(a: Lattice, b: Lattice) -> Lattice:
    g = math.gcd(a[0], b[0])
    residues = frozenset(r % g if g else r for r in (*a[1], *b[1]))
    return (g, residues) if len(residues) <= 64 else (1, frozenset({0}))


def _shift(lat: Lattice, steps: Iterable[int], extra: Iterable[int] = ()) -> Lattice:
    g = lat[0]
    for d in steps:
        g = math.gcd(g, abs(d))
    return _join((g, lat[1]), (g, frozenset(extra)))


# ---------------------------------------------------------------- results
@dataclass(frozen=True)
class _Seen:
    """A condition in its state, on one path."""

    earliest: float | None
    latest: float | None
    entry: Box
    exact: list[tuple[str, str, int]]

    @property
    def on_entry(self) -> bool:
        return self.latest is not None and self.latest <= _EPS

    @property
    def never(self) -> bool:
        return self.earliest is None


@dataclass
class Prediction:
    """When one condition can become true in its state, over every path that reaches the state."""

    at: str
    text: str
    state: str
    earliest: float | None  # s after entering; None: never
    latest: float | None  # s after entering by which it surely holds; None: not sure to
    on_entry: bool
    never: bool
    entry: Box
    exact: list[str] = field(default_factory=list)  # thresholds the motivation can meet exactly
    span: Span | None = None
    #: (earliest, latest) when every trip takes its nominal time; None: the state is not reached then, or never
    expected: tuple[float, float | None] | None = None

    def json(self) -> dict[str, Any]:
        return {"at": self.at, "text": self.text, "state": self.state, "earliest": _r(self.earliest),
                "latest": _r(self.latest),
                "expected": None if self.expected is None else [_r(x) for x in self.expected],
                "on_entry": self.on_entry, "never": self.never,
                "entry": {m: [decimal(lo), decimal(hi)] for m, (lo, hi) in self.entry.items()},
                "met_exactly": self.exact}


@dataclass
class Timeline:
    """The analysis of one mission: the entry of each reachable state, the predictions, the warnings."""

    entries: dict[str, Entry]
    conditions: list[Prediction]
    warnings: list[Diagnostic]
    #: the mission time each state is entered at when every trip takes its nominal time (states reached then)
    expected: dict[str, tuple[float, float]] = field(default_factory=dict)

    def json(self) -> dict[str, Any]:
        return {
            "states": {s: {"t": [_r(e.t[0]), _r(e.t[1])],
                           "expected": [_r(x) for x in self.expected[s]] if s in self.expected else None,
                           "motivations": {m: [decimal(lo), decimal(hi)] for m, (lo, hi) in e.box.items()}}
                       for s, e in self.entries.items()},
            "conditions": [c.json() for c in self.conditions],
            "warnings": [{"at": w.span.short if w.span else None, "message": w.message} for w in self.warnings],
        }


def _r(x: float | None) -> float | None:
    return None if x is None or math.isinf(x) else round(x, 3)


# ---------------------------------------------------------------- the analysis
@dataclass(frozen=True)
class Leg:
    """A planned path as the travel model sees it: how long it is and how much the robot turns on it."""

    length: float  # m
    spin: float  # degrees turned on the spot before setting off, from the way the robot faced
    corners: float  # degrees turned at the path's corners, while driving
    heading: float  # rad: the way the robot faces on arriving


@dataclass(frozen=True)
class TravelModel:
    """How long a planned state takes to reach its goal, from its planned path.

    Nominally the path's length at the speed the executive drives MoveToGoal
    (``speed``, the executive's BASE_SPEED), plus ``spin_cost`` seconds for each
    degree the robot turns on the spot before it sets off and ``corner_cost``
    for each degree it turns at a corner (the synchro drive turns its wheels in
    place at first; at a corner it also slows, translating with cos^2 of the
    heading error, and carries on). The interval is from ``nominal x low``
    (never below ``length / fastest``, the executive's speed limit: a bound) to
    ``nominal x high``. ``spin_cost``, ``corner_cost``, ``low`` and ``high`` are
    calibration: bench/travel_model.py fits them on standard GoTo runs between
    random places of generated offices without pillars, with a scenario's
    default odometry noise (not on the fax mission); it checks them on held-out
    offices and on the fax mission's trips in the shipped office.
    """

    fastest: float = 0.5  # m/s: the executive's MAX_SPEED
    speed: float = 0.45  # m/s: the executive's BASE_SPEED
    spin_cost: float = 0.019  # s per degree turned on the spot: calibration (bench/travel_model.py)
    corner_cost: float = 0.05  # s per degree turned at corners: calibration (bench/travel_model.py)
    low: float = 0.83  # measured / nominal, its 2.5 %: calibration (bench/travel_model.py)
    high: float = 1.4  # measured / nominal, its 97.5 %: calibration (bench/travel_model.py)

    def time(self, leg: Leg) -> tuple[float, float, float]:
        """(shortest, nominal, longest) time in s for the robot to drive ``leg``."""
        nominal = leg.length / self.speed + self.spin_cost * leg.spin + self.corner_cost * leg.corners
        return (max(leg.length / self.fastest, nominal * self.low), nominal, nominal * self.high)

    @staticmethod
    def geometry(points: list[tuple[float, float]], heading: float | None) -> Leg:
        """The leg through ``points`` of a robot facing ``heading`` (None: facing its first leg already)."""
        length = spin = corners = 0.0
        for a, b in zip(points, points[1:]):
            if math.dist(a, b) < 1e-9:
                continue
            d = math.atan2(b[1] - a[1], b[0] - a[0])
            turn = abs(math.degrees(math.remainder(d - heading, 2 * math.pi))) if heading is not None else 0.0
            if length == 0.0:
                spin = turn
            else:
                corners += turn
            length += math.dist(a, b)
            heading = d
        return Leg(length, spin, corners, heading if heading is not None else 0.0)


#: a scenario's operator events: (``"request"`` | ``"button"``, NAME) -> the mission times they come at
Schedule = dict[tuple[str, str], tuple[float, ...]]
#: how many of each operator event a path has consumed so far, sorted
Consumed = tuple[tuple[tuple[str, str], int], ...]


def timeline(fsa: FSA, legs: dict[str, list[tuple[float, float]]] | None = None, heading: float | None = None,
             travel: TravelModel = TravelModel(), start: tuple[str, Entry] | None = None,
             events: Schedule | None = None) -> Timeline:
    """The motivational timeline of a compiled mission.

    ``legs`` (``planned_legs``) time its planned states, the first from a robot
    facing ``heading`` (the start place's); ``start`` begins the analysis in a
    given state entered as given (what a run has shown), not at the start state.
    ``events`` are a scenario's operator events: a request comes only when the
    scenario sends it, a button is pressed by then at the latest (people may
    press buttons at other times too). Each prediction's ``expected`` is the
    same analysis with every trip taking its nominal time.
    """
    result = _Analysis(fsa, legs or {}, heading, travel, events).run(start)
    nominal = _Analysis(fsa, legs, heading, travel, events, nominal=True).run(start) if legs else result
    expected = {(c.state, c.at): c for c in nominal.conditions}
    for c in result.conditions:
        e = expected.get((c.state, c.at))
        c.expected = None if e is None or e.earliest is None else (e.earliest, e.latest)
    result.expected = {s: e.t for s, e in nominal.entries.items()}
    return result


def travel_times(legs: dict[str, list[tuple[float, float]]], heading: float | None,
                 travel: TravelModel) -> dict[str, tuple[float, float, float]]:
    """Each planned state's (shortest, nominal, longest) time to its goal; a path that starts where another ends
    starts facing the way that one arrived."""
    arriving: dict[tuple[float, float], float] = {}
    for points in legs.values():
        arriving[points[-1]] = TravelModel.geometry(points, None).heading
    return {state: travel.time(TravelModel.geometry(points, arriving.get(points[0], heading)))
            for state, points in legs.items()}


class _Analysis:
    def __init__(self, fsa: FSA, legs: dict[str, list[tuple[float, float]]], heading: float | None,
                 travel: TravelModel, events: Schedule | None, nominal: bool = False):
        self.fsa = fsa
        self.names = frozenset(m.name for m in fsa.motivations)
        self.ranges = {m.name: (fixed(m.lo), fixed(m.hi)) for m in fsa.motivations}
        self.travel = {s: (nom, nom) if nominal else (lo, hi)
                       for s, (lo, nom, hi) in travel_times(legs, heading, travel).items()}
        self.events = events
        self.entries: dict[str, Entry] = {}
        self.found: dict[tuple[str, int], list[_Seen]] = {}
        self.paths = 0
        self.stopped = False
        self._exit_cache: dict[tuple[str, Consumed], list[tuple[Transition | ExceptionRule, list[_Conj],
                                                                 str | None]]] = {}

    def _pending(self, consumed: Consumed) -> Pending:
        """When each operator event's percept may and surely hold, after the path has consumed ``consumed``.

        A request is pending from the scenario's next one on (none left: never);
        a button press may come from a person at any time, and surely has by the
        scenario's next press. Without a scenario, every operator event may come
        at any time and none surely does.
        """
        if self.events is None:
            return {}
        used = dict(consumed)
        out: Pending = {}
        for (kind, name), times in self.events.items():
            n = used.get((kind, name), 0)
            nxt = times[n] if n < len(times) else INF
            out[(kind, name)] = (nxt, nxt) if kind == "request" else (-INF, nxt)
        rules: list[Transition | ExceptionRule] = [*self.fsa.transitions, *self.fsa.exceptions]
        for kind, name in (c for r in rules for c in r.consumes):
            out.setdefault((kind, name), (INF, INF) if kind == "request" else (-INF, INF))
        return out

    # the exits of a state, in the executive's order: exceptions first, then transitions in file order
    def exits(self, s: State, consumed: Consumed) -> list[tuple[Transition | ExceptionRule, list[_Conj], str | None]]:
        key = (s.name, consumed if self.events is not None else ())  # without a scenario, nothing is consumed
        if key in self._exit_cache:
            return self._exit_cache[key]
        out: list[tuple[Transition | ExceptionRule, list[_Conj], str | None]] = []
        goal = s.behavior.planned_goal if s.name in self.travel else None
        pending = self._pending(key[1])
        if not s.terminal:
            for x in self.fsa.exceptions_in(s.name):
                for target in dict.fromkeys(st.target for st in x.strategies if st.kind == "state"):
                    if target != s.name:  # each state its chain may send the robot to
                        out.append((x, _dnf(x.condition, self.names, goal, pending), target))
            for t in self.fsa.transitions_from(s.name):
                out.append((t, _dnf(t.condition, self.names, goal, pending), t.target))
        self._exit_cache[key] = out
        return out

    def run(self, given: tuple[str, Entry] | None) -> Timeline:
        if given is not None:
            self.visit(self.fsa.state(given[0]), given[1], [given[0]], ())
        else:
            start = self.fsa.start
            entry = Entry((0.0, 0.0), {m.name: (fixed(m.initial),) * 2 for m in self.fsa.motivations},
                          {m.name: (0, frozenset({fixed(m.initial)})) for m in self.fsa.motivations})
            self.visit(start, self._jump(entry, start.on_enter), [start.name], ())
        return Timeline(self.entries, *self._predictions())

    def visit(self, state: State, entry: Entry, path: list[str], consumed: Consumed) -> None:
        self.paths += 1
        if self.paths > MAX_PATHS:
            self.stopped = True
            return
        self.entries[state.name] = entry.hull(self.entries[state.name]) if state.name in self.entries else entry
        exits = self.exits(state, consumed)
        travel = self.travel.get(state.name, (INF, INF))
        writers = _writers(self.fsa, state)
        reacting = _reaction_writes(self.fsa, state)
        lat = self._lattice(entry, writers, reacting)
        times = [self._first(dnf, entry, writers, reacting, travel) for _, dnf, _ in exits]
        leave = min((latest for _, latest, _ in times if latest is not None), default=INF)
        for i, ((rule, dnf, target), (earliest, latest, trace)) in enumerate(zip(exits, times)):
            if _reads(rule.condition, self.names):
                exact = self._met_exactly(rule.condition, trace, lat)
                self.found.setdefault((state.name, i), []).append(
                    _Seen(earliest, latest, {m: entry.box[m] for m in _names_in(rule.condition, self.names)}, exact))
            if earliest is None or earliest > leave + _EPS or target is None or target in path:
                continue
            nxt = self.fsa.state(target) if target != "previous" else None
            if nxt is None:
                continue
            box = self._hull(entry, writers, reacting, earliest, leave)
            if len(dnf) == 1:
                box = _refine(box, dnf[0])
            t = (entry.t[0] + earliest, entry.t[1] + leave)
            jumps = self._jumps(state, rule, nxt)
            used = dict(consumed)
            for c in rule.consumes:
                used[c] = used.get(c, 0) + 1
            self.visit(nxt, self._jump(Entry(t, box, lat), jumps), [*path, target], tuple(sorted(used.items())))

    def _jumps(self, state: State, rule: Transition | ExceptionRule, nxt: State) -> list[ast.Action]:
        if isinstance(rule, ExceptionRule):
            return [*(a for _, a in rule.effects), *state.on_exit, *nxt.on_enter]
        return [*state.on_exit, *rule.all_actions, *nxt.on_enter]

    def _jump(self, entry: Entry, actions: Iterable[ast.Action]) -> Entry:
        box, lat = dict(entry.box), dict(entry.lattice)
        for a in _assigns(actions):
            lo_r, hi_r = self.ranges[a.target]
            v = _constant(a.value)
            lo, hi = box[a.target]
            if v is None:
                box[a.target], lat[a.target] = (lo_r, hi_r), (1, frozenset({0}))
                continue
            box[a.target] = (_step(lo, a.op, v, lo_r, hi_r), _step(hi, a.op, v, lo_r, hi_r))
            if a.op == "=":
                lat[a.target] = (0, frozenset({v}))
            else:
                g, rs = lat[a.target]
                d = v if a.op == "+=" else -v
                clamped = [x for x in (lo_r, hi_r) if box[a.target][0] <= x <= box[a.target][1]]
                lat[a.target] = _join((g, frozenset(r + d for r in rs)), (g, frozenset(clamped)))
        return Entry(entry.t, box, lat)

    # ---- the values in a state over time
    def _box(self, entry: Entry, events: dict[str, list[_Event]], reacting: list[ast.Assign], tau: float) -> Box:
        box: Box = {}
        for m, (lo, hi) in entry.box.items():
            lo_r, hi_r = self.ranges[m]
            mine = events.get(m, [])
            box[m] = (_bound(lo, mine, tau, lo_r, hi_r, False), _bound(hi, mine, tau, lo_r, hi_r, True))
        if tau > _EPS:
            for a in reacting:  # a reaction may have run any number of times by now
                lo, hi = box[a.target]
                lo_r, hi_r = self.ranges[a.target]
                v = _constant(a.value)
                if v is None or a.op == "=":
                    box[a.target] = (min(lo, v if v is not None else lo_r), max(hi, v if v is not None else hi_r))
                elif (a.op == "+=") == (v > 0):
                    box[a.target] = (lo, hi_r)
                elif v != 0:
                    box[a.target] = (lo_r, hi)
        return box

    def _times(self, entry: Entry, writers: list[_Writer], dnf: list[_Conj] | None, travel: tuple[float, float],
               until: float) -> tuple[list[float], dict[str, list[_Event]], float]:
        """The times in the state at which something can change, up to ``until``, and the firings by then (up
        to where they were cut, ``MAX_EVENTS``)."""
        events, cut = _events(writers, entry.t, until)
        until = min(until, cut)  # nothing later is known
        times = {0.0}
        for e in (e for mine in events.values() for e in mine):
            times.update((e.start, e.end))
        for c in dnf or ():
            times.update(x for x in (*c.in_state, *_operator_times(c, entry.t)) if not math.isinf(x))
            if c.travel:
                times.update(x for x in travel if not math.isinf(x))
        return sorted(x for x in times if 0.0 <= x <= until + _EPS), events, cut

    def _settled(self, writers: list[_Writer]) -> float:
        """A time in the state after which nothing new happens: every motivation has reached its end or its cycle."""
        if not writers:
            return 0.0
        cycle = _lcm([w.period for w in writers])
        slowest = 0.0
        for m, (lo_r, hi_r) in self.ranges.items():
            rate = _drift(writers, m)
            if rate:  # a range too wide to cross within the horizon (1e300 wide: the quotient overflows a float)
                span, r = hi_r - lo_r, abs(rate)
                slowest = max(slowest, HORIZON if span > HORIZON * r else span / r)
        return min(HORIZON, slowest + 2 * cycle + max(w.period for w in writers))

    def _first(self, dnf: list[_Conj], entry: Entry, writers: list[_Writer], reacting: list[ast.Assign],
               travel: tuple[float, float]) -> tuple[float | None, float | None, list[Box]]:
        """(earliest, latest, the boxes looked at) of a condition in a state entered as ``entry``."""
        until = self._settled(writers) + max((x for c in dnf for x in (*c.in_state, *(travel if c.travel else ()),
                                                                        *_operator_times(c, entry.t))
                                              if not math.isinf(x)), default=0.0)
        times, events, cut = self._times(entry, writers, dnf, travel, until)
        earliest = latest = None
        trace: list[Box] = []
        for tau in times:
            box = self._box(entry, events, reacting, tau)
            trace.append(box)
            if earliest is None and _can(dnf, box, tau, travel, entry.t):
                earliest = tau
            if _must(dnf, box, tau, travel, entry.t):
                latest = tau
                break
        written = _written(writers, reacting)
        if earliest is None and cut < until and any(n in written for c in dnf for n, _, _ in c.bounds):
            earliest = cut  # not before the cut; after it, what the condition reads is not known: it may hold
        return earliest, latest, trace

    def _hull(self, entry: Entry, writers: list[_Writer], reacting: list[ast.Assign], frm: float, to: float) -> Box:
        """Each motivation's interval over ``frm`` .. ``to`` s in the state (to may be unbounded)."""
        until = min(to, frm + self._settled(writers)) if not math.isinf(to) else frm + self._settled(writers)
        times, events, cut = self._times(entry, writers, None, (INF, INF), until)
        if cut < until:  # firings past the cut were not followed: what they write may be anything in range then
            written = _written(writers, reacting)
            return {m: self.ranges[m] if m in written else entry.box[m] for m in entry.box}
        boxes = [self._box(entry, events, reacting, tau) for tau in [frm, *(x for x in times if x > frm), until]]
        hull = {m: (min(b[m][0] for b in boxes), max(b[m][1] for b in boxes)) for m in entry.box}
        if math.isinf(to):  # drifting on for ever: the end of the range it drifts to
            for m, (lo, hi) in hull.items():
                lo_r, hi_r = self.ranges[m]
                rate = _drift(writers, m)
                hull[m] = (lo_r if rate < 0 else lo, hi_r if rate > 0 else hi)
        return hull

    def _lattice(self, entry: Entry, writers: list[_Writer], reacting: list[ast.Assign]) -> dict[str, Lattice]:
        """The values each motivation can take in the state, as residues: entry's, moved by the writers' steps."""
        lat = dict(entry.lattice)
        for m in lat:
            lo_r, hi_r = self.ranges[m]
            effects = [(w.op, w.value) for w in writers if w.target == m]
            effects += [(a.op, _constant(a.value)) for a in reacting if a.target == m]
            known = [(op, v) for op, v in effects if v is not None]
            if len(known) < len(effects):  # an operand that is not a constant: any value in the range
                lat[m] = (1, frozenset({0}))
                continue
            steps = [v for op, v in known if op != "=" and v]
            values = [v for op, v in known if op == "="]
            lat[m] = _shift(lat[m], steps, [*values, *((lo_r, hi_r) if steps else ())])
        return lat

    def _met_exactly(self, cond: ast.Expr, trace: list[Box],
                     lat: dict[str, Lattice]) -> list[tuple[str, str, int]]:
        """The comparisons of ``cond`` whose threshold the motivation can equal, where ``>`` and ``>=`` differ."""
        out = []
        for m, op, c in _comparisons(cond, self.names):
            if op in ("==", "!="):
                continue
            g, residues = lat[m]
            on_lattice = (c % g in {r % g for r in residues}) if g else c in residues
            if on_lattice and any(b[m][0] <= c <= b[m][1] for b in trace):
                out.append((m, op, c))
        return out

    # ---- merging the paths
    def _predictions(self) -> tuple[list[Prediction], list[Diagnostic]]:
        conditions: list[Prediction] = []
        warnings: list[Diagnostic] = []
        for (state, i), runs in self.found.items():
            rule = self.exits(self.fsa.state(state), ())[i][0]
            earliest = min((r.earliest for r in runs if r.earliest is not None), default=None)
            latests = [r.latest for r in runs if r.latest is not None]
            latest = max(latests) if len(latests) == len(runs) else None
            entry = {m: (min(r.entry[m][0] for r in runs), max(r.entry[m][1] for r in runs)) for m in runs[0].entry}
            exact = sorted({x for r in runs for x in r.exact})
            text = format_expr(rule.condition)
            p = Prediction(rule.span.short if rule.span else "", text, state, earliest, latest,
                           all(r.on_entry for r in runs), all(r.never for r in runs), entry,
                           [f"{m} {op} {_num(decimal(c))}" for m, op, c in exact], rule.span)
            conditions.append(p)
            values = ", ".join(f"{m} {_num(decimal(lo))}" + (f" .. {_num(decimal(hi))}" if hi != lo else "")
                               for m, (lo, hi) in entry.items())
            if p.on_entry:
                warnings.append(Diagnostic(f"'{text}' already holds on entering {state} ({values}): it is taken "
                                           f"at once", rule.span, "warning"))
            elif p.never:
                warnings.append(Diagnostic(f"'{text}' can never hold in {state} ({values} on entry)", rule.span,
                                           "warning"))
            for m, op, c in exact:
                other = {">": ">=", ">=": ">", "<": "<=", "<=": "<"}[op]
                warnings.append(Diagnostic(f"'{text}' in {state} is decided by a threshold met exactly: {m} can "
                                           f"equal {_num(decimal(c))}, where `{op}` and `{other}` fire at different "
                                           f"times", rule.span, "warning"))
        if self.stopped:
            warnings.append(Diagnostic(f"the timeline stopped after {MAX_PATHS} paths: later states may be missing",
                                       self.fsa.start.span, "warning"))
        conditions.sort(key=lambda p: (p.span.path, p.span.line, p.span.col) if p.span else ("", 0, 0))
        return conditions, warnings


def _refine(box: Box, conj: _Conj) -> Box:
    """``box`` as the condition leaves it when it is taken: within its bounds (where they overlap)."""
    out = dict(box)
    for n, lo, hi in conj.bounds:
        a, b = max(box[n][0], lo), min(box[n][1], hi)
        if a <= b:
            out[n] = (a, b)
    return out


def _comparisons(e: ast.Expr, names: frozenset[str]) -> list[tuple[str, str, int]]:
    out = []
    if isinstance(e, ast.Binary) and e.op in _FLIP:
        for side, other, op in ((e.left, e.right, e.op), (e.right, e.left, _FLIP[e.op])):
            c = const_value(other)
            if isinstance(side, ast.Name) and side.id in names and isinstance(c, (int, float)) \
                    and not isinstance(c, bool):
                out.append((side.id, op, fixed(c)))
    for child in (e.left, e.right) if isinstance(e, ast.Binary) else (e.operand,) if isinstance(e, ast.Unary) else ():
        out += _comparisons(child, names)
    return out


def _reads(e: ast.Expr, names: frozenset[str]) -> bool:
    return bool(_names_in(e, names))


def _names_in(e: ast.Expr, names: frozenset[str]) -> list[str]:
    from missionctl.compiler.folding import children

    found: dict[str, None] = {}
    stack = [e]
    while stack:
        x = stack.pop()
        if isinstance(x, ast.Name) and x.id in names:
            found[x.id] = None
        stack.extend(reversed(list(children(x))))
    return list(found)


def _lcm(periods: list[float]) -> float:
    """The least common multiple of the periods (as fractions of a millisecond), at most ``HORIZON``."""
    out: Fraction | None = None
    for p in periods:
        f = Fraction(p).limit_denominator(1000)
        out = f if out is None else Fraction(math.lcm(out.numerator, f.numerator),
                                              math.gcd(out.denominator, f.denominator))
    return min(float(out), HORIZON) if out else 0.0


def _num(v: float) -> str:
    return format(v, ".9g")


def _span(lo: float, hi: float | None) -> str:
    """``lo`` to ``hi`` seconds as a person reads them: one time, an interval, or open-ended (to a tenth)."""
    if hi is None:
        return f"from {round(lo, 1):g} s"
    return f"{round(lo, 1):g} s" if hi - lo < _EPS else f"{round(lo, 1):g} s to {round(hi, 1):g} s"


def render(tl: Timeline) -> str:
    """The timeline as text: each reachable state's entry, then its conditions."""
    lines = []
    by_state: dict[str, list[Prediction]] = {}
    for c in tl.conditions:
        by_state.setdefault(c.state, []).append(c)
    for state, entry in tl.entries.items():
        t0, t1 = entry.t
        when = f"at {t0:g} s" if t1 - t0 < _EPS else f"at {t0:g}-{t1:g} s" if not math.isinf(t1) else f"from {t0:g} s"
        nominal = tl.expected.get(state)
        if nominal is not None and nominal != entry.t:
            when += f" (expected {_span(nominal[0], nominal[1] if not math.isinf(nominal[1]) else None)})"
        values = ", ".join(f"{m} {_num(decimal(lo))}" + (f"..{_num(decimal(hi))}" if hi != lo else "")
                           for m, (lo, hi) in entry.box.items())
        lines.append(f"{state}: entered {when}; {values}")
        for c in by_state.get(state, []):
            if c.earliest is None:  # never
                says = "never holds"
            elif c.on_entry:
                says = "already holds on entry"
            else:
                says = (f"{'becomes' if c.latest is not None else 'can become'} true {_span(c.earliest, c.latest)} "
                        "after entering")
                if c.expected is not None and c.expected != (c.earliest, c.latest):
                    says += f", expected {_span(*c.expected)}"
            lines.append(f"  {c.at}  {c.text}: {says}")
    return "\n".join(lines)
