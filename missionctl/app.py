"""Putting a run together: scenario -> map, mission, world, planner -> executive -> listeners.

``simulate`` is what ``missionctl sim`` and ``missionctl batch`` call; the
listeners (log, live view, recorder for plots, summary) are passed in, so a
run can be watched or plotted without the executive knowing.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from missionctl.diagnostics import BadInput, Diagnostic, did_you_mean
from missionctl.events import EventStream, Fault, LinkFaultKind, Listener
from missionctl.report.summary import RunSummary, Summary


@dataclass
class Prepared:
    """Everything a simulated run needs, loaded and checked once."""

    scenario: Any
    floor_map: Any
    mission: Any
    planner: Any


def prepare(scenario_name: str, libs: Iterable[Path] = (), overrides: str = "") -> Prepared:
    """Load a scenario, its map and mission; build the planner's decomposition.

    ``overrides`` (``"localization=map,duration=10 min"``, docs/formats.md) are set
    into the scenario file's document before it is checked, so variants can be
    compared without copying files and obey the file's rules.
    """
    from missionctl.compiler import compile_file
    from missionctl.deliberative.loaders import load_map
    from missionctl.deliberative.planner import planner_for
    from missionctl.deliberative.preview import planned_legs
    from missionctl.robots.sim.scenario import load_scenario

    scenario = load_scenario(scenario_name, overrides)
    floor_map = load_map(scenario.map_path)
    mission = compile_file(scenario.mission_path, libs=tuple(libs), floor_map=floor_map)
    planned_legs(mission, floor_map, scenario.start)  # refuse static goals that cannot be planned
    unheard = _unheard(scenario, mission)
    if unheard:
        mission = replace(mission, warnings=(*mission.warnings, *unheard))
    return Prepared(scenario, floor_map, mission, planner_for(floor_map))


def _unheard(scenario: Any, mission: Any) -> list[Diagnostic]:
    """The scenario's requests and buttons that the mission never tests: an error where the name is near one
    it does (a typo: the run would wait for it in vain), else a warning (nothing hears them)."""
    errors, warnings = [], []
    for kind, name, span in scenario.operator_names:
        known = mission.operator_names(kind)
        if name in known:
            continue
        near = did_you_mean(name, known)
        if near:
            errors.append(Diagnostic(f"mission {mission.name} tests no {kind} '{name}'", span, hint=near))
        else:
            tested = f"it tests {', '.join(known)}" if known else f"it tests no {kind}"
            warnings.append(Diagnostic(f"mission {mission.name} tests no {kind} '{name}', so nothing hears it "
                                       f"({tested})", span, severity="warning"))
    if errors:
        raise BadInput(errors)
    return warnings


def places_of(floor_map: Any) -> dict[str, tuple[float, float]]:
    """Map places by name, as points."""
    return {name: (p.x, p.y) for name, p in floor_map.places.items()}


def simulate(prepared: Prepared, seed: int | None = None, listeners: Iterable[Listener] = (), *,
             operator: Any = None, on_tick: Any = None, without: Sequence[str] = ()) -> RunSummary:
    """Run the scenario's mission in the simulator; return the ``sim --json`` summary.

    ``operator`` (an OperatorInput: the console) adds operator events to the
    scenario's; ``on_tick(world)`` runs after every tick (a pace, the console).
    ``without`` names processes, reactions, trigger effects or exceptions to leave
    out of the mission (``compiler.without``): a what-if run, said so in the log's ``start``.
    """
    from missionctl.compiler.without import without as leave_out
    from missionctl.executive.executive import Executive
    from missionctl.robots.sim.scenario import build_robot

    sc = prepared.scenario
    seed = sc.seed if seed is None else seed
    mission = leave_out(prepared.mission, without) if without else prepared.mission
    summary = Summary(sc.name, seed)
    stream = EventStream([*listeners, summary])
    robot = build_robot(sc, seed=seed, floor_map=prepared.floor_map, operator=operator, on_tick=on_tick)
    about: dict[str, Any] = {"scenario": sc.name, "seed": seed}
    if without:
        about["without"] = list(without)
    about.update(_world_of(robot))
    try:
        executive = Executive(mission, robot, stream, planner=prepared.planner,
                              places=places_of(prepared.floor_map), seed=seed, about=about)
        executive.run(sc.duration)
    finally:
        robot.close()
    return summary.result


def _world_of(robot: Any) -> dict[str, Any]:
    """The simulated people who turned up and the scenario's sound sources, for the log's ``start`` (plots)."""
    world = robot.world
    people = [{"name": w.spec.name, "route": [list(p) for p in w.spec.route]} for w in world.people]
    sounds = [{"source": s.source} if s.source is not None else {"at": list(s.at)}
              for s in world.sounds if s.source is not None or s.at is not None]
    return {"people": people, "sounds": sounds}


def start_pose(floor_map: Any, text: str) -> tuple[float, float, float]:
    """``--start``: a place of the map (its heading, else 0) or ``x,y,heading_deg``, where the robot can stand.

    BadInput for anything else (``poses.parse_pose``: not numbers, numbers that are
    not finite, a heading beyond ten turns), and for a pose outside the map, inside
    a wall or an obstacle, or with no room for the robot (no plan could start from
    it, and the robot must not move on a guess).
    """
    from missionctl.deliberative.planner import PlanningError, planner_for
    from missionctl.diagnostics import BadInput
    from missionctl.poses import PoseError, parse_pose

    try:
        pose = parse_pose(text, floor_map.places, floor_map.name)
    except PoseError as e:
        raise BadInput.at(f"--start: {e.message}", hint=e.hint) from None
    try:
        planner_for(floor_map).settle(pose[:2])
    except PlanningError as e:
        raise BadInput.at(f"--start: {e.diagnostics[0].message}", hint=e.diagnostics[0].hint) from None
    return pose


@dataclass
class PreparedRun:
    """Everything a run on a real robot needs before it connects: mission, map, start pose, planner."""

    mission: Any
    floor_map: Any
    start: tuple[float, float, float]
    planner: Any


def prepare_run(mission_path: Path, map_path: Path, start: str, libs: Iterable[Path] = ()) -> PreparedRun:
    """Load the map and the mission and find the start, so every mistake is reported before the robot moves."""
    from missionctl.compiler import compile_file
    from missionctl.deliberative.loaders import load_map
    from missionctl.deliberative.planner import planner_for
    from missionctl.deliberative.preview import planned_legs

    floor_map = load_map(map_path)
    mission = compile_file(mission_path, libs=tuple(libs), floor_map=floor_map)
    pose = start_pose(floor_map, start)
    planned_legs(mission, floor_map, pose)  # refuse static goals that cannot be planned, before moving
    return PreparedRun(mission, floor_map, pose, planner_for(floor_map))


def run_on_robot(prepared: PreparedRun, port: str, baud: int, *,
                 events_path: Path | None = None, operator_stream: Any = None, clock: Any = None,
                 listeners: Iterable[Listener] = (), on_operator_error: Any = None,
                 operator: Any = None) -> RunSummary:
    """Run a mission on a Nomad 200 until a terminal state; the robot is stopped on every way out.

    Link faults become ``fault`` events on the stream; a dead link raises
    RobotFailure after the robot was told to stop, with the log intact.
    ``operator`` (an OperatorInput: the console) is polled beside the terminal
    or the events file. ``clock`` keeps mission time (robots.clock: the wall
    clock unless a rehearsal says otherwise).
    """
    from missionctl.diagnostics import RobotFailure
    from missionctl.executive.executive import Executive
    from missionctl.robots.nomad.driver import connect
    from missionctl.robots.nomad.operator import Merged, ScriptedEvents, TerminalInput
    from missionctl.shutdown import signals_unwind

    mission, floor_map = prepared.mission, prepared.floor_map
    if events_path is not None:
        typed: Any = ScriptedEvents.from_file(events_path, resolve=floor_map.free_point)
    else:
        typed = TerminalInput(operator_stream, resolve=floor_map.free_point, on_error=on_operator_error)
    if operator is not None:
        typed = Merged(typed, operator)
    summary = Summary(mission.name, None)
    stream = EventStream([*listeners, summary])
    connected: list[Any] = []  # the robot, once connect() has returned: its mission time stamps the faults

    def on_fault(kind: LinkFaultKind, detail: str) -> None:
        stream.emit(Fault(connected[0].now() if connected else 0.0, fault=kind, detail=detail))

    with signals_unwind(), connect(port, baud, prepared.start, on_fault=on_fault, operator=typed,
                                  clock=clock) as robot:
        connected.append(robot)
        try:
            Executive(mission, robot, stream, planner=prepared.planner, places=places_of(floor_map)).run(None)
        except RobotFailure as e:
            stream.emit(Fault(robot.now(), fault="robot", detail=str(e)))
            raise
    return summary.result
