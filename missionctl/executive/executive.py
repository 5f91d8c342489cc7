"""The executive: one tick of the architecture, where the three parts meet.

Each tick (README, "How it is put together"): sense; run the motivational processes that are
due; run the reactions whose condition rose; test the current state's
exceptions, then its transitions in file order, and take the first that holds;
drive the current assemblage's vector; emit every change on the event stream.
The executive never prints and never knows which robot it is driving.

A run-time arithmetic fault of the mission (``x / 0``, ``exp(1000)``, a write
of ``inf`` to a motivation) leaves nothing meaningful to do: the executive
stops the robot, emits a ``fault`` event with the expression's ``file:line:col``,
ends the run with outcome ``fault`` (no further actions, no ``on exit``), and
raises ``MissionFault`` so that ``sim`` and ``run`` exit 1 with the position.
"""

from __future__ import annotations

import functools
import math
import random
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from missionctl import events as ev
from missionctl.compiler import fsa as F
from missionctl.deliberative.exception_manager import ExceptionManager, Passage, Repair, Route
from missionctl.diagnostics import BadInput, Diagnostic
from missionctl.events import EventStream, Point
from missionctl.executive import drive
from missionctl.executive.drive import BASE_SPEED, MAX_SPEED
from missionctl.executive.expressions import Evaluator, Fault, compile_effect, compile_expr, compile_reads, fault_of
from missionctl.executive.legs import Legs
from missionctl.executive.monitor import ProcessMonitor
from missionctl.fixedpoint import decimal, fixed
from missionctl.language import ast
from missionctl.language.printer import format_expr
from missionctl.motivation.processes import ProcessScheduler
from missionctl.motivation.reactions import EdgeDetector
from missionctl.motivation.vector import MotivationalVector
from missionctl.reactive.assemblage import Assemblage
from missionctl.reactive.perception import echo_points, nearest, objects
from missionctl.reactive.schemas import Obstacle, SeenObject
from missionctl.robots.base import OperatorEvent, Percepts, Robot
from missionctl.shutdown import raise_if_ending

#: how often a ``sample`` event records the whole state of the run (s of mission time)
SAMPLE_PERIOD = 1.0
#: sonar echoes beyond this are no obstacle (the Nomad's sonar reaches 6.5 m)
SONAR_MAX = 6.4


class MissionError(BadInput):
    """The mission asked for something the world cannot answer (e.g. a place not on the map)."""

    def __init__(self, message: str) -> None:
        super().__init__(Diagnostic(message))


class MissionFault(BadInput):
    """A run-time arithmetic fault of the mission, at its expression; the robot was stopped and the run ended."""

    def __init__(self, fault: Fault, state: str, t: float) -> None:
        hint = {"division by zero": "a divisor that can be 0 needs a guard: `y != 0 and x / y > 1`, or "
                                    "`x / max(y, 0.001)`"}.get(fault.message)
        super().__init__(Diagnostic(f"run-time fault in state {state} at t = {t:.1f} s: {fault.message}; the "
                                    "robot was stopped and the run ended with outcome fault", fault.span,
                                    hint=hint))


class _Unmovable(Exception):
    """The assemblage's vector or the drive's speeds came out infinite or NaN (float arithmetic raises nothing)."""

    def __init__(self, state: F.State) -> None:
        super().__init__(state.name)
        self.state = state


class Context:
    """What compiled conditions and motor schemas ask: percepts, places, the plan, the monitor.

    Compiled expressions call its methods (``C.at_goal(goal, tolerance)``): the
    built-ins that ``compiler/builtins.py`` (their one owner) says are not sensed
    are implemented here; ``tests/test_builtins.py`` runs every one of them.
    """

    def __init__(self, places: dict[str, Point], planner: Any | None, monitor: ProcessMonitor) -> None:
        self._places = places
        self._planner = planner
        self._queries: dict[tuple[Any, ...], Point] = {}
        self.monitor = monitor
        self.t = 0.0
        self.clock = 0.0
        self.x = self.y = self.theta = 0.0
        self._obstacles: list[Obstacle] | None = []
        self._fired: tuple[Any, Any] | None = None  # the readings the objects below were made from
        self._echoes: list[list[tuple[float, float]]] = []  # the sonar's objects, in the world
        self._objects: list[SeenObject] | None = []
        self._moved = (0.0, 0.0)  # MissionLab's MOVED_DISTANCE: |dx| and |dy| summed since the state began
        self._last: tuple[float, float] | None = None  # the believed position the last tick, None after a jump
        self._radius = 0.0
        self._bearings: tuple[float, ...] = ()
        self.percepts: Percepts | None = None
        self.time_in_state = 0.0
        self.waypoint: Point = (0.0, 0.0)
        self.requester: Point = (math.nan, math.nan)  # not known until a request says where it comes from
        self.sound_source: Point = (math.nan, math.nan)  # not known until a sound is heard
        self.pending: dict[tuple[str, str], list[OperatorEvent]] = {}

    # --- places and deliberative queries
    def place(self, name: str) -> Point:
        try:
            return self._places[name]
        except KeyError:
            raise MissionError(f"the mission refers to place '{name}', which the map does not have") from None

    def door(self, room: str) -> Point:
        return self._query("door", room)

    def outside(self, room: str, offset: float) -> Point:
        return self._query("outside", room, offset)

    def _query(self, what: str, *args: Any) -> Point:
        if (what, *args) not in self._queries:
            if self._planner is None:
                raise MissionError(f"{what}({args[0]}) needs a map")
            self._queries[(what, *args)] = tuple(getattr(self._planner, what)(*args))
        return self._queries[(what, *args)]

    # --- percepts
    def at_goal(self, goal: Point, tolerance: float) -> bool:
        return math.hypot(goal[0] - self.x, goal[1] - self.y) <= tolerance

    def distance_to(self, goal: Point) -> float:
        return math.hypot(goal[0] - self.x, goal[1] - self.y)

    def button(self, name: str) -> bool:
        return bool(self.pending.get(("button", name)))

    def request(self, name: str) -> bool:
        return bool(self.pending.get(("request", name)))

    def person_near(self, distance: float) -> bool:
        return self.percepts is not None and self.percepts.nearest_person <= distance

    def no_progress(self, window: float, distance: float) -> bool:
        return self.monitor.no_progress(self.t, window, distance)

    def detected(self, cls: str) -> bool:
        return any(o.cls == cls for o in self.objects)

    def object_count(self, cls: str) -> int:
        return sum(1 for o in self.objects if o.cls == cls)

    def object_distance(self, cls: str) -> float:
        return min((o.distance for o in self.objects if o.cls == cls), default=math.inf)

    @property
    def moved_distance(self) -> float:
        """How far the robot moved since the state began, as MissionLab's MOVED_DISTANCE measures it:
        the hypotenuse of the summed |dx| and summed |dy| of the believed position (between the displacement
        and the path's length; a straight run gives its length)."""
        return math.hypot(*self._moved)

    def state_entered(self) -> None:
        """A state begins: time in state and moved distance start again from 0."""
        self.time_in_state = 0.0
        self._moved = (0.0, 0.0)

    def belief_jumped(self) -> None:
        """The belief was set (SetPose): the jump is no motion."""
        self._last = None

    # --- bookkeeping
    def consume(self, kind: str, name: str) -> None:
        """A taken transition that tested ``button(name)`` / ``request(name)`` consumes one press."""
        queue = self.pending.get((kind, name))
        if queue:
            event = queue.pop(0)
            if kind == "request" and event.place is not None:
                self.requester = event.place

    def update(self, p: Percepts, radius: float, bearings: tuple[float, ...]) -> None:
        """Take in this tick's percepts."""
        self.percepts = p
        self.t, self.clock = p.t, p.clock
        self.x, self.y, self.theta = p.pose
        if self._last is not None and not p.localizing:
            self._moved = (self._moved[0] + abs(self.x - self._last[0]), self._moved[1] + abs(self.y - self._last[1]))
        self._last = None if p.localizing else (self.x, self.y)  # an operator's correction is no motion either
        for e in p.events:
            if e.kind in ("request", "button"):
                self.pending.setdefault((e.kind, e.name), []).append(e)
        if p.sound_source is not None and p.sound_level > 0:
            self.sound_source = p.sound_source
        self._radius, self._bearings = radius, bearings
        self._obstacles = None
        self._objects = None

    @property
    def objects(self) -> list[SeenObject]:
        """The objects in sight, their nearest points in robot-centred coordinates along the believed axes."""
        if self._objects is None:
            th = self.theta
            self._objects = [SeenObject(o.cls, o.distance * math.cos(th + o.bearing),
                                        o.distance * math.sin(th + o.bearing), o.distance)
                             for o in self.percepts.objects] if self.percepts is not None else []
        return self._objects

    @property
    def obstacles(self) -> list[Obstacle]:
        """The sensed objects, each at its nearest point, worked out only when a schema asks (once a tick).

        Each echo is placed from the believed pose the ring fired from (``Percepts.sonar_pose``): between
        two firings the robot moves and turns. Echoes less than the robot's width apart are one object
        (reactive/perception.py).
        """
        if self._obstacles is None:
            p = self.percepts
            assert p is not None, "obstacles are asked for after the first sense"
            fired = (p.sonar, p.sonar_pose or p.pose)
            if fired != self._fired:  # the ring fired again (it holds its readings between firings)
                points = echo_points(p.sonar, _unit_vectors(self._bearings), fired[1], self._radius, SONAR_MAX)
                self._fired, self._echoes = fired, objects(points, 2 * self._radius)
            self._obstacles = nearest(self._echoes, self.x, self.y)
        return self._obstacles


def _field_of(planner: Any | None, robot: Robot) -> Any:
    """What the robot's avoidance would feel on the planner's map, for the exception manager to plan with."""
    floor_map = getattr(planner, "floor_map", None)
    if floor_map is None:
        return None
    from missionctl.reactive.field import Field  # numpy: only for runs on a map

    return Field(floor_map, robot.radius)


@functools.cache
def _unit_vectors(bearings: tuple[float, ...]) -> tuple[tuple[float, float], ...]:
    return tuple((math.cos(b), math.sin(b)) for b in bearings)


@dataclass
class _Entry:
    """How a state was entered: to go back to it with ``previous``, at the leg it was on."""

    state: str
    legs: Legs | None
    previous: _Entry | None


@dataclass
class _StateRun:
    """A state of the FSA with everything it runs compiled."""

    state: F.State
    assemblage: Assemblage
    goal: Evaluator | None
    exceptions: list[tuple[F.ExceptionRule, Evaluator, Callable[[], None], Callable[[], dict[str, Any]]]]
    transitions: list[tuple[F.Transition, Evaluator, Callable[[], None], Callable[[], dict[str, Any]],
                            Callable[[], list[ev.Goal]]]]
    reactions: list[tuple[F.Reaction, Evaluator, Callable[[], None]]]
    every: list[tuple[float, Callable[[], None]]]
    on_enter: Callable[[], None]
    on_exit: Callable[[], None]


@dataclass(frozen=True)
class RunResult:
    """How a run ended (the ``end`` event says the same to the listeners)."""

    outcome: str
    sim_time: float
    ticks: int


class Executive:
    """Runs one compiled mission on one robot, tick by tick."""

    def __init__(self, mission: F.FSA, robot: Robot, stream: EventStream, *, planner: Any | None = None,
                 places: dict[str, Point] | None = None, seed: int = 0, base_speed: float = BASE_SPEED,
                 max_speed: float = MAX_SPEED, about: dict[str, Any] | None = None) -> None:
        """``about`` is what the caller says of the run (scenario, seed, ...), for the ``start`` event."""
        self.fsa = mission
        self.about = dict(about or {})
        self.robot = robot
        self.stream = stream
        self.base_speed, self.max_speed = base_speed, max_speed  # unless the mission's drive settings say
        self.M = MotivationalVector(mission.motivations)
        self.monitor = ProcessMonitor()
        self.C = Context(dict(places or {}), planner, self.monitor)
        self.deliberative = ExceptionManager(planner, {x.name: mission.guarded(x) for x in mission.exceptions},
                                             field=_field_of(planner, robot))
        self._names = frozenset(self.M)
        self._settings = {name: self._expr(value) for name, value in mission.settings}
        self._edges = EdgeDetector()
        self._rng = random.Random(seed)
        self._processes = ProcessScheduler(mission.processes, lambda p: self._actions(p.effects, f"process {p.name}"))
        self._reactions = [(r, self._expr(r.condition), self._actions(r.actions, f"reaction {r.label}"))
                           for r in mission.reactions]
        self._rules = {x.name: (x, self._expr(x.condition), self._effects(x.effects, f" in exception {x.name}"),
                                self._reads(x.condition)) for x in mission.exceptions}  # compiled once, shared
        self._runs = {s.name: self._compile_state(s) for s in mission.states}
        self.current: _StateRun = self._runs[mission.start.name]
        self.legs: Legs | None = None
        self.outcome: str | None = None
        self.done = False
        self.ticks = 0
        self._previous: _Entry | None = None
        self._entered_at = 0.0
        self._every_due: list[float] = []
        self._localizing = False
        self._stranded = False  # this state's plan failed: it holds still (it never drives on a guess)
        self._next_sample = 0.0
        self._touching = False

    # ------------------------------------------------------------ compilation
    def _expr(self, e: ast.Expr) -> Evaluator:
        return compile_expr(e, self._names)

    def _actions(self, actions: tuple[ast.Action, ...], by: str) -> Callable[[], None]:
        """One closure running ``actions`` in order; ``by`` names their writer in ``write`` events."""
        return self._steps([(a, by) for a in actions])

    def _effects(self, effects: F.Effects, by: str = "") -> Callable[[], None]:
        """The triggers' effects of a transition (``by`` empty) or of an exception (``by`` names it)."""
        return self._steps([(a, f"trigger {trigger}{by}") for trigger, a in effects])

    def _write(self, a: ast.Assign, by: str) -> Callable[[], None]:
        """A motivation effect that reports itself: a ``write`` event with before, after, writer and statement."""
        f = compile_effect(a.value, self._names)
        C, M, name, op = self.C, self.M, a.target, a.op
        source = a.span.short if a.span else None
        return lambda: self._record(name, op, f(C, M, C.percepts), by, source)

    def _record(self, name: str, op: str, value: int, by: str, source: str | None) -> None:
        """Write ``name op value`` (fixed point) to the motivational vector, and say so on the stream."""
        before = self.M[name]
        after = self.M.write(name, op, value)
        self.stream.emit(ev.Write(self.C.t, name=name, op=op, before=decimal(before), after=decimal(after), by=by,
                                  source=source))

    def _steps(self, actions: list[tuple[ast.Action, str]]) -> Callable[[], None]:
        steps: list[Callable[[], None]] = []
        for a, by in actions:
            if isinstance(a, ast.Assign):
                steps.append(self._write(a, by))
            elif isinstance(a, ast.Say):
                f = self._expr(a.text)
                steps.append(functools.partial(self._say_of, f))
            elif isinstance(a, ast.Outcome):
                steps.append(functools.partial(self._outcome, a.name))

        def run() -> None:
            for step in steps:
                step()

        return run

    def _compile_state(self, s: F.State) -> _StateRun:
        name = s.name
        return _StateRun(
            state=s,
            assemblage=Assemblage(s.behavior, self._expr, self._rng),
            goal=self._expr(s.behavior.planned_goal) if s.behavior.planned_goal is not None else None,
            exceptions=[self._rules[x.name] for x in self.fsa.exceptions_in(name)],
            transitions=[(t, self._expr(t.condition), self._transition_actions(t), self._reads(t.condition),
                          self._goals(t.condition)) for t in self.fsa.transitions_from(name)],
            reactions=[(r, self._expr(r.condition), self._actions(r.actions, f"reaction {r.label}"))
                       for r in s.reactions],
            every=[(period, self._actions(acts, f"every {period:g} s in {name}")) for period, acts in s.every],
            on_enter=self._actions(s.on_enter, f"enter {name}"),
            on_exit=self._actions(s.on_exit, f"exit {name}"),
        )

    def _transition_actions(self, t: F.Transition) -> Callable[[], None]:
        own, effects = self._actions(t.actions, f"transition {t.source} -> {t.target}"), self._effects(t.effects)

        def run() -> None:
            own()
            effects()

        return run

    def _reads(self, condition: ast.Expr) -> Callable[[], dict[str, Any]]:
        """What a condition reads now (for the ``trigger`` and ``exception`` events), compiled when first asked."""
        compiled: list[Callable[[Any, Any, Any], dict[str, Any]]] = []

        def reads() -> dict[str, Any]:
            if not compiled:
                compiled.append(compile_reads(condition, self._names))
            return compiled[0](self.C, self.M, self.C.percepts)

        return reads

    def _goals(self, condition: ast.Expr) -> Callable[[], list[ev.Goal]]:
        """The AtGoals a condition reads, evaluated now: each goal and its tolerance.

        Logged where a goal is believed reached (``trigger``) or still pursued (``end``), beside the belief and
        the truth, so a run's own log says whether the robot was truly where it believed it arrived.
        """
        calls = [(self._expr(c.args[0]), self._expr(c.args[1])) for c in _at_goal_calls(condition)]

        def goals() -> list[ev.Goal]:
            C, M, P = self.C, self.M, self.C.percepts
            found = [(goal(C, M, P), float(tol(C, M, P))) for goal, tol in calls]
            return [ev.Goal((float(x), float(y)), tol) for (x, y), tol in found]

        return goals

    def _where(self, p: Percepts, goals: list[ev.Goal]) -> dict[str, Any]:
        """An event's say of goals: the goals, the belief, and (as in ``sample``) the true pose where it is known."""
        if not goals:
            return {}
        return {"goals": tuple(goals), "belief": p.pose, "pose": p.true_pose}

    # ------------------------------------------------------------------ run
    def run(self, duration: float | None = None) -> RunResult:
        """Tick until a terminal state is entered or ``duration`` of mission time has passed."""
        p = self.robot.sense()
        self._update(p)
        floor_map = getattr(self.deliberative.planner, "floor_map", None)
        self.stream.emit(ev.Start(p.t, mission=self.fsa.name, state=self.current.state.name, about=self.about,
                                  source=Path(self.fsa.source).name, map=getattr(floor_map, "name", None),
                                  motivations=self.M.decimals(),
                                  ranges={m.name: (m.lo, m.hi) for m in self.fsa.motivations},
                                  thresholds={k: sorted(v) for k, v in self.fsa.thresholds().items()}))
        fault = None
        try:
            self._enter(self.current, p)
            while True:
                self.tick(p)
                if self.done or (duration is not None and p.t + 1e-9 >= duration):
                    break
                raise_if_ending()  # a Ctrl-C or SIGTERM whose exception Python dropped ends the run here
                self.robot.advance()
                p = self.robot.sense()
                self._update(p)
        except _Unmovable as error:
            fault = self._fault(Fault("the motor command is not a number: a weight, an argument or a speed of "
                                      f"{error.state.behavior.text} is infinite or NaN", error.state.span), p)
        except (ArithmeticError, ValueError) as error:
            found = fault_of(error)
            if found is None:
                raise  # not the mission's arithmetic: ours
            fault = self._fault(found, p)
        self.robot.stop()
        self._sample(p, force=True)
        outcome = self.outcome or (ev.TIMEOUT if not self.done else self.current.state.name)
        pose_error = math.dist(p.pose[:2], p.true_pose[:2]) if p.true_pose else None
        pursued = [] if self.done else [g for *_, goals in self.current.transitions for g in goals()]
        self.stream.emit(ev.End(p.t, outcome=outcome, sim_time=p.t, ticks=self.ticks, state=self.current.state.name,
                                motivations=self.M.decimals(), pose_error=pose_error, **self._where(p, pursued)))
        if fault is not None:
            raise fault
        return RunResult(outcome, p.t, self.ticks)

    def _fault(self, fault: Fault, p: Percepts) -> MissionFault:
        """The mission cannot go on: stop the robot at once, say where and why, end with outcome ``fault``."""
        self.robot.stop()
        state = self.current.state.name
        self.stream.emit(ev.Fault(p.t, fault="arithmetic", detail=fault.message, state=state,
                                  source=fault.span.short if fault.span else None))
        self.outcome, self.done = ev.FAULT, True
        return MissionFault(fault, state, p.t)

    def _update(self, p: Percepts) -> None:
        self.C.update(p, self.robot.radius, self.robot.sonar_bearings)
        self.C.time_in_state = p.t - self._entered_at

    def tick(self, p: Percepts) -> None:
        """One tick of the architecture on this tick's percepts."""
        C, M = self.C, self.M
        self.ticks += 1
        run = self.current
        self._operator_events(p)
        self._processes.run_due(p.t, run.state.name)
        for i, (period, actions) in enumerate(run.every):
            if C.time_in_state + 1e-9 >= self._every_due[i]:
                self._every_due[i] += period
                actions()
        for i, (r, cond, actions) in enumerate(self._reactions):
            if self._edges.rose(i, bool(cond(C, M, p))):
                self.stream.emit(ev.Reaction(p.t, label=r.label, state=run.state.name))
                actions()
        for i, (r, cond, actions) in enumerate(run.reactions):
            if self._edges.rose((run.state.name, i), bool(cond(C, M, p))):
                self.stream.emit(ev.Reaction(p.t, label=r.label, state=run.state.name))
                actions()
        if self._localizing:
            self._localize_step(p)
        elif not self._handle_exception(p):
            self._take_transition(p)
        if not self.done:
            self._drive(p)
        self._sample(p)

    def _operator_events(self, p: Percepts) -> None:
        """Log what the operator told the robot; a ``set`` writes the motivational vector here, in the tick."""
        for e in p.events:
            self.stream.emit(ev.Operator(p.t, request=e.kind, name=e.name, place=e.place, value=e.value))
            if e.kind == "set" and e.name in self.M and e.value is not None:
                self._record(e.name, "=", fixed(e.value), "operator", None)

    # --------------------------------------------------------- the FSA
    def _handle_exception(self, p: Percepts) -> bool:
        """Test the current state's exceptions; fire the first that rose (the others stay armed)."""
        C, M = self.C, self.M
        name = self.current.state.name
        fired = None
        for rule, cond, effects, reads in self.current.exceptions:
            if not self.deliberative.due(rule, bool(cond(C, M, p))) or fired is not None:
                continue
            upcoming = self.deliberative.upcoming(rule)
            if upcoming.kind == "state" and upcoming.target == name:
                continue  # an exception does not send the robot to the state it is in
            fired = rule, effects, reads()
        if fired is None:
            return False
        rule, effects, values = fired
        run = self.current
        goal = tuple(run.goal(C, M, p)) if run.goal is not None else None
        repair = self.deliberative.fire(rule, (C.x, C.y), self.legs, goal, run.assemblage.avoidance(C, M, p))
        self.stream.emit(ev.ExceptionFired(p.t, name=rule.name, state=name, target=repair.target, step=repair.step,
                                           blocked=tuple(self._passage(b) for b in repair.blocked),
                                           failed=tuple(repair.failed), condition=format_expr(rule.condition),
                                           values=values, source=rule.span.short if rule.span else None))
        for kind, sym in rule.consumes:
            C.consume(kind, sym)
        effects()
        self._apply(repair, p, cause=rule.name)
        return True

    def _passage(self, b: Passage) -> ev.BlockedPassage:
        return ev.BlockedPassage(b.middle, b.width, self.deliberative.door_of(b))

    def _apply(self, repair: Repair, p: Percepts, cause: str) -> None:
        strategy = repair.strategy
        if strategy is None:
            return
        if strategy.kind == "state":
            assert strategy.target is not None
            self._switch(self._runs[strategy.target], p, cause)
        elif strategy.kind == "localize":
            self._localizing = True
            self.robot.stop()
            self.robot.localize()
        elif repair.route is not None:
            self._follow(repair.route, p, goal=repair.route.waypoints[-1])

    def _localize_step(self, p: Percepts) -> None:
        """Hold still while the robot localizes; then restart the plan from the corrected pose."""
        if p.localizing:
            return
        self._localizing = False
        self.stream.emit(ev.Localized(p.t, state=self.current.state.name, belief=p.pose))
        if self.current.goal is not None:
            self._plan(p)

    def _take_transition(self, p: Percepts) -> None:
        C, M = self.C, self.M
        for tr, cond, actions, reads, goals in self.current.transitions:
            if not cond(C, M, p):
                continue
            if tr.target == "previous" and self._previous is None:
                continue
            values = reads()
            for kind, sym in tr.consumes:
                C.consume(kind, sym)
            self.stream.emit(ev.Trigger(p.t, name=tr.cause, state=tr.source, condition=format_expr(tr.condition),
                                        values=values, source=tr.span.short if tr.span else None,
                                        **self._where(p, goals())))
            if tr.target == "previous":
                back = self._previous
                assert back is not None  # a transition to previous without one was skipped above
                self._leave(p, back.state, tr.cause)
                actions()
                self._previous = back.previous
                self._enter(self._runs[back.state], p, resume=back.legs)
            else:
                self._leave(p, tr.target, tr.cause)
                actions()
                if tr.target != tr.source:  # re-entering a state keeps what it will go back to
                    self._previous = _Entry(self.current.state.name, self._resumable(), self._previous)
                self._enter(self._runs[tr.target], p)
            return

    def _switch(self, target: _StateRun, p: Percepts, cause: str) -> None:
        self._leave(p, target.state.name, cause)
        self._previous = _Entry(self.current.state.name, self._resumable(), self._previous)
        self._enter(target, p)

    def _leave(self, p: Percepts, to: str, cause: str) -> None:
        frm = self.current.state.name
        self.current.on_exit()
        self._edges.forget(lambda k: isinstance(k, tuple) and k[0] == frm)
        self.stream.emit(ev.Transition(p.t, from_=frm, to=to, cause=cause))

    def _enter(self, run: _StateRun, p: Percepts, resume: Legs | None = None) -> None:
        self.current = run
        self.deliberative.enter(run.state.name)
        self._entered_at = p.t
        self.C.state_entered()
        self._every_due = [period for period, _ in run.every]
        self._localizing = self._stranded = False
        self.legs = None
        if run.goal is not None:
            if resume is not None:
                self.legs = resume
                self.C.waypoint = resume.waypoint
                self.monitor.reset(p.t)
            else:
                self._plan(p)
        if run.assemblage.sets_pose is not None:
            location, heading = (f(self.C, self.M, p) for f in run.assemblage.sets_pose)
            pose = (float(location[0]), float(location[1]), float(heading))
            self.robot.set_pose(pose)
            self.C.belief_jumped()
            self.stream.emit(ev.Localized(p.t, state=run.state.name, belief=pose, by="SetPose"))
        if run.assemblage.localizes:
            self.robot.stop()
            self.robot.localize()
        run.on_enter()
        if run.state.terminal:
            self.done = True
            self.robot.stop()

    def _plan(self, p: Percepts) -> None:
        """Ask the deliberative subsystem for this state's waypoints from the believed pose."""
        run = self.current
        assert run.goal is not None, "only planned states plan"
        x, y = run.goal(self.C, self.M, p)
        goal = (float(x), float(y))
        route = self.deliberative.plan((self.C.x, self.C.y), goal, self._blocked(),
                                       run.assemblage.avoidance(self.C, self.M, p))
        self._follow(route, p, goal)

    def _resumable(self) -> Legs | None:
        """The legs to go back to in this state: none if its plan failed (it plans again when it is back)."""
        return None if self._stranded else self.legs

    def _blocked(self) -> frozenset[int]:
        """Portals the current stays' replans closed: a fresh plan in the same stay keeps out of them too."""
        return frozenset(b.portal for b in self.deliberative.blocked())

    def _follow(self, route: Route, p: Percepts, goal: tuple[float, float]) -> None:
        run = self.current
        self.legs = Legs(route.waypoints, run.state.behavior.leg_tolerance, route.length, route.crossings)
        self.C.waypoint = self.legs.waypoint
        self.monitor.reset(p.t)
        self._stranded = route.failure is not None
        if route.failure:
            self.stream.emit(ev.Fault(p.t, fault="plan", detail=route.failure, state=run.state.name))
        self.stream.emit(ev.Plan(p.t, state=run.state.name, goal=goal, waypoints=tuple(route.waypoints),
                                 start=(self.C.x, self.C.y)))

    # ------------------------------------------------------------ acting
    def _drive(self, p: Percepts) -> None:
        C = self.C
        if p.bumped != self._touching:
            self._touching = p.bumped
            if p.bumped:  # a contact is one event, however long it lasts
                self.stream.emit(ev.Contact(p.t, state=self.current.state.name, pose=p.true_pose or p.pose))
        if self.legs is not None:
            if self.legs.follow(C.x, C.y, self.deliberative.sees):
                C.waypoint = self.legs.waypoint
            self.monitor.observe(p.t, self.legs.remaining(C.x, C.y))
        if self._localizing or self._stranded:
            self.robot.drive(0.0, 0.0)
            return
        assemblage = self.current.assemblage
        speeds = self._speeds(p)
        inside = speeds.cautious is not None and assemblage.within_margin(C, self.M, p)
        # a full-strength command: a unit vector, or, while cautious, the cautious speed (slower, not weaker)
        full = speeds.cautious if inside and speeds.cautious is not None else min(speeds.base, speeds.top)
        vx, vy = drive.velocity(assemblage.velocity(C, self.M, p), speeds, inside)
        if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(full)):  # inf * 0 raises nothing
            raise _Unmovable(self.current.state)
        self.robot.drive(vx, vy, full_speed=full)

    def _speeds(self, p: Percepts) -> drive.Speeds:
        """This tick's drive: the mission's settings (re-evaluated, as weights are), else the defaults."""
        got = {name: float(f(self.C, self.M, p)) for name, f in self._settings.items()}
        return drive.speeds(got.get("base_speed", self.base_speed), got.get("max_speed", self.max_speed),
                            got.get("cautious_speed"), self.robot.max_speed)

    def _say_of(self, text: Evaluator) -> None:
        self._say(str(text(self.C, self.M, self.C.percepts)))

    def _say(self, text: str) -> None:
        self.robot.say(text)
        self.stream.emit(ev.Say(self.C.t, text=text, state=self.current.state.name))

    def _outcome(self, name: str) -> None:
        self.outcome = name
        self.stream.emit(ev.Outcome(self.C.t, name=name, state=self.current.state.name))

    def _sample(self, p: Percepts, force: bool = False) -> None:
        if p.t + 1e-9 < self._next_sample and not force:
            return
        self._next_sample = (math.floor(p.t / SAMPLE_PERIOD + 1e-9) + 1) * SAMPLE_PERIOD
        truth = p.true_pose or p.pose
        self.stream.emit(ev.Sample(p.t, state=self.current.state.name, pose=truth, belief=p.pose,
                                   motivations=self.M.decimals()))


def _at_goal_calls(e: ast.Expr) -> list[ast.Call]:
    """The ``at_goal(goal, tolerance)`` calls in an expression (the compiler has filled in the tolerance)."""
    match e:
        case ast.Call(func="at_goal"):
            return [e]
        case ast.Call(args=args):
            return [c for a in args for c in _at_goal_calls(a)]
        case ast.Unary(operand=o):
            return _at_goal_calls(o)
        case ast.Binary(left=l, right=r):
            return _at_goal_calls(l) + _at_goal_calls(r)
    return []


