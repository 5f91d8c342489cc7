"""The exception manager: the deliberative subsystem's answer to a failing plan.

When the process monitor or a motivated trigger raises a mission exception,
the executive hands it here, and the manager returns the repair (the paper's
section 3.2): switch to another state planned afresh from the current believed
pose (e.g. wait in the corridor outside the fax room), localize and then
restart the interrupted plan from the corrected pose, or replan: mark the
passage where progress stopped as blocked and plan around it.

It keeps, for each exception, the robot's *stay* in the states it guards: an
exception fires on the rising edge of its condition (a lasting ``bumped`` is
one exception), successive firings during one stay apply its chain of
strategies in order (the last repeats), and the passages it blocked stay
blocked while the robot stays in the state whose plan they repaired. It also owns the planner, so GoTo states get
their waypoints from the same place.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

from missionctl.compiler.fsa import ExceptionRule
from missionctl.diagnostics import BadInput
from missionctl.events import Point
from missionctl.language.ast import Strategy

if TYPE_CHECKING:  # the planner brings numpy and shapely: imported by whoever builds one
    from missionctl.deliberative.planner import Planner


#: how far ahead of the robot (m, along the plan) an obstructed passage is looked for: MissionLab's default
#: avoidance reach (sphere 1.5 m + safety margin 0.5 m), the farthest an obstacle can hold a robot back
PASSAGE_LOOKAHEAD = 2.0
#: a passage the robot is partway through still counts (m behind its progress along the plan)
PASSAGE_BEHIND = 0.5
#: how finely (m) a plan is looked along for the passages its avoidance would hold the robot back from
#: (resolution, not calibration: behind a jamb the push back peaks over a tenth of a metre)
FIELD_STEP = 0.05
#: the most times a plan is made again to get round the passages its avoidance holds it back from (a bound on
#: the planning work, not calibration: each time adds all the new ones it meets)
FIELD_TRIES = 4
#: where it can, a plan keeps the robot's centre this share of the avoidance's sphere beyond its safety margin
#: from the corners it bends round (0: along the margin, where the repulsion is strongest; 1: out of reach);
#: the middle of that range, a choice of ours, not fitted to a scenario's output
KEEP_SPHERE = 0.5


class Avoidance(NamedTuple):
    """What a state's avoidance is, for planning: its sphere and safety margin (m, from the centre), its weight,
    and the weight of the MoveToGoal it must let through (the state's pull toward its waypoint)."""

    sphere: float
    safety_margin: float
    gain: float = 1.0
    pull: float = 1.0

    @property
    def reach(self) -> float:
        """How far from the robot's centre an obstacle is felt."""
        return self.safety_margin + self.sphere


class Field(Protocol):
    """What the reactive layer would feel along a plan (reactive.field.Field; the executive gives it)."""

    def held_back(self, waypoints: Sequence[Point], crossings: Sequence[tuple[Any, float]], avoidance: Avoidance,
                  step: float) -> list[Any]: ...


@dataclass(frozen=True)
class Passage:
    """A portal of the planner's region graph: a chord of free space, e.g. a door's mouth."""

    portal: int
    a: Point
    b: Point

    @property
    def middle(self) -> Point:
        return ((self.a[0] + self.b[0]) / 2, (self.a[1] + self.b[1]) / 2)

    @property
    def width(self) -> float:
        """Free width for the robot's centre (the opening less the planner's margin on each side)."""
        return math.dist(self.a, self.b)


class Followed(Protocol):
    """The plan the robot is following, as the manager reads it (``executive.legs.Legs``)."""

    @property
    def crossings(self) -> tuple[tuple[Passage, float], ...]: ...

    def travelled(self, x: float, y: float) -> float: ...


@dataclass(frozen=True)
class Route:
    """A plan as the executive drives it: waypoints (start excluded) and the passages along it.

    ``crossings`` pairs each passage with the path length from the start at which
    it is crossed; ``failure`` says why no plan was made (the state then holds
    the robot still: it does not drive on a guess).
    """

    waypoints: list[Point]
    length: float = 0.0
    crossings: tuple[tuple[Passage, float], ...] = ()
    failure: str | None = None


@dataclass(frozen=True)
class Repair:
    """What the manager decided for one firing of an exception."""

    rule: ExceptionRule
    step: int  # 1-based place in the chain of the strategy applied
    strategy: Strategy | None  # None: nothing to do (the last strategy is a replan and the state has no plan)
    route: Route | None = None  # a replan's new route
    blocked: tuple[Passage, ...] = ()  # the passages blocked during this stay
    failed: tuple[str, ...] = ()  # why earlier steps of this firing could not be applied

    @property
    def target(self) -> str:
        """How the repair reads in the event stream."""
        return str(self.strategy) if self.strategy is not None else "nothing"


@dataclass
class _Stay:
    """One exception's memory while the robot stays in the states it guards."""

    armed: bool = True
    step: int = 0
    blocked: list[Passage] = field(default_factory=list)


class ExceptionManager:
    """Plans legs for planned states, and repairs plans when exceptions arise."""

    def __init__(self, planner: Planner | None = None, guarded: dict[str, Sequence[str]] | None = None,
                 field: Field | None = None) -> None:
        self.planner = planner
        self.field = field
        self._guarded = {name: frozenset(states) for name, states in (guarded or {}).items()}
        self._stays: dict[str, _Stay] = {}
        self._state: str | None = None
        self._free: Any = None

    # -------------------------------------------------------------- stays
    def enter(self, state: str) -> None:
        """The robot entered ``state``: stays begin for the exceptions that guard it and end for the others.

        Blocked passages belong to the plan they repaired: entering another state (another goal)
        forgets them, though the stay and its place in the chain go on.
        """
        changed = state != self._state
        self._state = state
        for name, states in self._guarded.items():
            if state not in states:
                self._stays.pop(name, None)
            elif name not in self._stays:
                self._stays[name] = _Stay()
            elif changed:
                self._stays[name].blocked.clear()

    def due(self, rule: ExceptionRule, holds: bool) -> bool:
        """Whether ``rule`` fires now: its condition holds and it is armed (re-armed whenever it is false)."""
        stay = self._stays.setdefault(rule.name, _Stay())
        if not holds:
            stay.armed = True
            return False
        return stay.armed

    def blocked(self) -> list[Passage]:
        """The passages blocked by the stays under way."""
        return [p for stay in self._stays.values() for p in stay.blocked]

    def upcoming(self, rule: ExceptionRule) -> Strategy:
        """The strategy the next firing of ``rule`` starts with."""
        stay = self._stays.get(rule.name) or _Stay()
        return rule.strategies[min(stay.step, len(rule.strategies) - 1)]

    def fire(self, rule: ExceptionRule, pose: Point, legs: Followed | None, goal: Point | None,
             avoidance: Avoidance | None = None) -> Repair:
        """Fire ``rule``: disarm it and choose the repair, trying the chain's next steps while replans find no way.

        ``legs`` (executive.legs.Legs) is the plan being followed and ``goal`` its goal, both None
        in a state without a plan, where a replan has nothing to repair. When the chain's last
        strategy is a replan that finds no way around, the stay forgets what it blocked and the
        known way is planned again (the obstruction may have gone).
        """
        stay = self._stays.setdefault(rule.name, _Stay())
        stay.armed = False
        failed: list[str] = []
        while True:
            last = stay.step >= len(rule.strategies) - 1
            index = min(stay.step, len(rule.strategies) - 1)
            strategy = rule.strategies[index]
            stay.step += 1
            if strategy.kind != "replan":
                return Repair(rule, index + 1, strategy, blocked=tuple(stay.blocked), failed=tuple(failed))
            route, why = self._replan(stay, pose, legs, goal, avoidance)
            if route is not None:
                return Repair(rule, index + 1, strategy, route, tuple(stay.blocked), tuple(failed))
            failed.append(f"#{index + 1} replan: {why}")
            if last and goal is not None:
                # Nothing left to try: forget what this stay blocked and try the known way again.
                stay.blocked.clear()
                route = self.plan(pose, goal, avoidance=avoidance)
                return Repair(rule, index + 1, strategy, route, (), tuple(failed))
            if last:
                return Repair(rule, index + 1, None, blocked=tuple(stay.blocked), failed=tuple(failed))

    def _replan(self, stay: _Stay, pose: Point, legs: Followed | None, goal: Point | None,
                avoidance: Avoidance | None) -> tuple[Route | None, str]:
        """The deliberative repair: block the passage where progress stopped, and plan around it."""
        if goal is None or legs is None:
            return None, "this state follows no plan"
        passage = self.obstructed(legs, pose)
        if passage is not None and all(p.portal != passage.portal for p in stay.blocked):
            stay.blocked.append(passage)
        route = self.plan(pose, goal, frozenset(p.portal for p in stay.blocked), avoidance)
        if route.failure is not None:
            return None, route.failure
        return route, ""

    @staticmethod
    def obstructed(legs: Followed, pose: Point) -> Passage | None:
        """The passage where progress stopped: the narrowest crossing of the plan just ahead of the robot.

        Ahead means from ``PASSAGE_BEHIND`` behind the robot's progress along the plan to
        ``PASSAGE_LOOKAHEAD`` beyond it; with none there, the next crossing of the plan.
        """
        done = legs.travelled(*pose)
        near = [p for p, at in legs.crossings if done - PASSAGE_BEHIND <= at <= done + PASSAGE_LOOKAHEAD]
        if near:
            return min(near, key=lambda p: p.width)
        return next((p for p, at in legs.crossings if at > done), None)

    # ----------------------------------------------------------- planning
    def sees(self, a: Point, b: Point) -> bool:
        """Whether the straight line from ``a`` to ``b`` stays in free configuration space."""
        if self.planner is None:
            return True
        if self._free is None:
            import shapely

            self._free = self.planner.free_space
            shapely.prepare(self._free)
        from shapely import LineString

        return bool(self._free.covers(LineString([a, b])))

    def plan(self, start: Point, goal: Point, blocked: frozenset[int] = frozenset(),
             avoidance: Avoidance | None = None) -> Route:
        """The route from ``start`` to ``goal`` around the ``blocked`` portals, fit for the state's avoidance.

        ``avoidance`` is the state's, centre-measured: the route avoids openings
        narrower than twice the margin while another way exists, keeps
        ``KEEP_SPHERE`` of the sphere beyond the margin from corners where there
        is room, runs in the avoidance's valley (planner: ``reach``), and goes
        round the passages where the avoidance would push the robot back harder
        than its MoveToGoal pulls, while another way has fewer of them
        (``_free_of_holds``). Without a planner, or when the goal cannot be
        planned to, the route is the goal alone, and ``failure`` says why.
        """
        if not (math.isfinite(goal[0]) and math.isfinite(goal[1])):  # ``requester``, ``sound_source`` not given yet
            return Route([start], 0.0, failure="the goal is not known yet (requester before a request says where "
                                               "it comes from, sound_source before a sound is heard)")
        if self.planner is None:
            return Route([goal], math.dist(start, goal))
        kw: dict[str, Any] = {}
        if avoidance is not None:
            kw = {"min_width": max(0.0, 2 * (avoidance.safety_margin - self.planner.margin)),
                  "keep": max(0.0, avoidance.safety_margin + KEEP_SPHERE * avoidance.sphere - self.planner.margin),
                  "reach": avoidance.reach}
        try:
            plan = self.planner.plan(start, goal, blocked, **kw)
            if avoidance is not None and avoidance.gain > 0 and self.field is not None:
                plan = self._free_of_holds(plan, start, goal, blocked, avoidance, kw)
        except BadInput as e:
            return Route([goal], math.dist(start, goal), failure="; ".join(d.message for d in e.diagnostics))
        crossings = tuple((Passage(q, *self.planner.passage(q)), at) for q, at in plan.crossings)
        return Route([(x, y) for x, y in plan.waypoints[1:]] or [goal], plan.length, crossings)

    def _free_of_holds(self, plan: Any, start: Point, goal: Point, blocked: frozenset[int], avoidance: Avoidance,
                       kw: dict[str, Any]) -> Any:
        """The plan that crosses fewest passages its avoidance holds the robot back from (``field``): those
        the plan meets are made costly to cross (planner: ``avoid``) and it is made again, until it meets no new
        one.

        A pillar in a corridor with a door's jamb beside one of its gaps: the jamb and the pillar's corner push a
        1.5 m reach back harder than MoveToGoal pulls on the way into that gap, not into the other.
        """
        field, planner = self.field, self.planner
        assert field is not None and planner is not None
        avoid: set[int] = set()
        for _ in range(FIELD_TRIES):
            new = set(field.held_back(plan.waypoints, plan.crossings, avoidance, FIELD_STEP)) - avoid
            if not new:
                break
            avoid |= new
            plan = planner.plan(start, goal, blocked, avoid=frozenset(avoid), **kw)
        return plan

    def door_of(self, passage: Passage) -> str | None:
        """The room whose door ``passage`` is a mouth of, if any (for the log).

        A door's mouths are the planner's margin (plus half a wall) in front of
        the opening, across it: the passage's middle projects inside the opening.
        """
        if self.planner is None:
            return None
        fm, (mx, my) = self.planner.floor_map, passage.middle
        reach = self.planner.margin + 0.2
        for name, room in fm.rooms.items():
            (x0, y0), (x1, y1) = room.door
            dx, dy = x1 - x0, y1 - y0
            t = ((mx - x0) * dx + (my - y0) * dy) / (dx * dx + dy * dy or 1.0)
            if 0.0 <= t <= 1.0 and math.hypot(x0 + t * dx - mx, y0 + t * dy - my) <= reach:
                return name
        return None
