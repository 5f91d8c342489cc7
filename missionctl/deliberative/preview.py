"""What ``--map`` knows of a mission's plans before it runs: each static leg, and warnings about them.

``check``, ``compile``, ``sim`` and ``run`` all ask this with a map, so they
agree on what can be planned: a static goal (a place, a door, a constant
point) that cannot be planned is refused before anything moves, with the
state's position in the mission; a state whose avoidance cannot pass a door
on any route to its goal gets a warning. The compiler knows nothing of maps
beyond names: the planning is the deliberative subsystem's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from missionctl.compiler.folding import const_value
from missionctl.compiler.fsa import FSA
from missionctl.deliberative.planner import pinch, planner_for, widest_route
from missionctl.diagnostics import BadInput, Diagnostic
from missionctl.language import ast
from missionctl.poses import xy_text

Legs = dict[str, list[tuple[float, float]]]


def planned_legs(fsa: FSA, floor_map: Any, start: str | tuple[float, ...] = "home") -> Legs:
    """Waypoints of each planned state whose goal is static, as the robot would get them on entry."""
    return plan_preview(fsa, floor_map, start).legs


@dataclass(frozen=True)
class PlanPreview:
    """What ``--map`` knows of a mission's plans before it runs: each static leg, and warnings about them."""

    legs: Legs
    warnings: tuple[Diagnostic, ...] = ()


def plan_preview(fsa: FSA, floor_map: Any, start: str | tuple[float, ...] = "home") -> PlanPreview:
    """Plan each planned state whose goal is static, as the robot would get it on entry.

    Each plan starts where the FSA says the robot comes from: the static goal of
    the nearest planned state that leads into it (through states that do not
    move it), else ``start``: a place of the map (``home``, the default start of
    ``run`` and of scenarios) or a point. A state the robot reaches only from
    goals known at run time (the requester) gets none. ``check``, ``compile``,
    ``sim`` and ``run`` all call this with ``--map``, so they agree on what can
    be planned: a goal that cannot be is a BadInput naming the state. A state
    whose avoidance keeps a wider safety margin than every route to its goal
    leaves room for gets a warning naming the door and the margin that fits.
    """
    if isinstance(start, str):
        if start not in floor_map.places:
            return PlanPreview({})
        home, start = (floor_map.places[start].x, floor_map.places[start].y), f"'{start}'"
    else:
        home, start = (float(start[0]), float(start[1])), f"the start {xy_text(start)}"
    planner = planner_for(floor_map)
    goals: dict[str, tuple[float, float]] = {}
    problems: list[Diagnostic] = []
    for state in fsa.states:
        try:
            xy = _static_goal(state.behavior.planned_goal, floor_map, planner)
        except BadInput as e:
            problems += [Diagnostic(f"cannot plan state '{state.name}' on map '{floor_map.name}': {d.message}",
                                    state.span, hint=d.hint) for d in e.diagnostics]
            continue
        if xy is not None:
            goals[state.name] = xy
    legs: dict[str, list[tuple[float, float]]] = {}
    warnings: list[Diagnostic] = []
    into = _into(fsa)
    for name, goal in goals.items():
        before = _coming_from(fsa, name, goals, into)
        if before == "":
            continue  # the robot comes from a goal known only at run time: no legs to show
        origin, where = (goals[before], f"the goal of state '{before}'") if before else (home, start)
        try:
            legs[name] = [(x, y) for x, y in planner.plan(origin, goal).waypoints]
        except BadInput as e:
            problems += [Diagnostic(f"cannot plan state '{name}' from {where} on map '{floor_map.name}': "
                                    f"{d.message}", fsa.state(name).span, hint=d.hint) for d in e.diagnostics]
            continue
        warnings += _avoidance_fits(fsa.state(name), floor_map, planner, origin, goal)
    if problems:
        raise BadInput(problems)
    return PlanPreview(legs, tuple(warnings))


def _avoidance_fits(state: Any, floor_map: Any, planner: Any, origin: tuple[float, float],
                    goal: tuple[float, float]) -> list[Diagnostic]:
    """A warning when the state's avoidance cannot pass some door on every route to its goal.

    AvoidStaticObstacles pushes the robot away at full strength when its centre
    is within ``safety_margin`` of a sensed point, so an opening narrower than
    twice the margin holds it back: plan with the margin as the growth and see.
    """
    margins = [const_value(dict(s.args).get("safety_margin", ast.Number(0)))
               for s in state.behavior.schemas if s.name == "AvoidStaticObstacles"]
    margin = max((float(m) for m in margins if isinstance(m, (int, float)) and not isinstance(m, bool)), default=0.0)
    if margin <= planner.margin:
        return []  # every plan keeps the centre this far from everything
    fits, best = widest_route(floor_map, origin, goal, planner.margin, margin)
    if fits >= margin - 0.005:
        return []
    width, (mx, my), door = pinch(floor_map, *best, planner.robot_radius)
    what = f"the door of room '{door}'" if door else f"the opening at ({mx:.2f}, {my:.2f})"
    return [Diagnostic(f"state '{state.name}': its avoidance (safety margin {margin:g} m from the robot's centre) "
                       f"cannot pass {what} ({width:.2f} m wide) on any route to its goal; the largest margin "
                       f"that fits is {fits:.2f} m", state.span, severity="warning",
                       hint="lower safety_margin, or the robot stops in front of it")]


def _static_goal(goal: Any, floor_map: Any, planner: Any) -> tuple[float, float] | None:
    """Where a planned goal is, if the map alone says so (a place, a door, a constant point)."""
    if isinstance(goal, ast.Name) and goal.id in floor_map.places:
        return (floor_map.places[goal.id].x, floor_map.places[goal.id].y)
    if isinstance(goal, ast.Call) and goal.func in ("door", "outside") and isinstance(goal.args[0], ast.Name):
        room = goal.args[0].id
        return tuple(planner.door(room) if goal.func == "door" else planner.outside(room, const_value(goal.args[1])))
    if isinstance(goal, ast.PointLit):
        x, y = const_value(goal.x), const_value(goal.y)
        return (x, y) if x is not None and y is not None else None
    return None


def _into(fsa: FSA) -> dict[str, list[str]]:
    """The states each state is entered from, by transitions then exceptions, in file order."""
    into: dict[str, list[str]] = {}
    for t in fsa.transitions:
        into.setdefault(t.target, []).append(t.source)
    for x in fsa.exceptions:
        for s in x.strategies:
            if s.kind == "state" and s.target is not None:
                into.setdefault(s.target, []).extend(fsa.guarded(x))
    return into


def _coming_from(fsa: FSA, state: str, goals: dict[str, tuple[float, float]],
                 into: dict[str, list[str]]) -> str | None:
    """The nearest planned state with a static goal leading into ``state``, breadth first in file order.

    None when no planned state leads in (the robot is still at the start), "" when
    only planned states with goals known at run time do.

    Transitions and exceptions that switch state both lead in (``into``: made once,
    so a search walks only the edges into the states it visits). States without a
    plan (waiting, asking) are passed through; a planned state whose goal is only
    known at run time ends that branch of the search.
    """
    seen, frontier, unknown = {state}, [state], False
    while frontier:
        following = []
        for s in frontier:
            for source in into.get(s, ()):
                if source in seen:
                    continue
                seen.add(source)
                if source in goals:
                    return source
                if fsa.state(source).behavior.planned_goal is None:
                    following.append(source)
                else:
                    unknown = True
        frontier = following
    return "" if unknown else None
