"""The compiler: names, types, static analysis, and the FSA IR with its writers.

``compile_file`` is the one entry point the CLI, the simulator and the robot
runner share: text in, a checked ``FSA`` out, or a ``BadInput`` carrying every
error of the file. Warnings never stop a compile; they ride on ``FSA.warnings``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from missionctl.compiler.fsa import FSA
from missionctl.diagnostics import BadInput, Diagnostic


def compile_file(path: str | Path, libs: Sequence[str | Path] = (), floor_map: Any = None) -> FSA:
    """Compile a mission file; ``floor_map`` (a ``FloorMap``) checks place and room names."""
    from missionctl.language.imports import load_program

    p = Path(path)
    if not p.is_file():
        raise BadInput(Diagnostic(f"no such mission file: {path}" if not p.exists() else f"{path} is not a file"))
    return compile_program(load_program(p, libs), floor_map)


def compile_source(text: str, path: str = "<string>", libs: Sequence[str | Path] = (), floor_map: Any = None) -> FSA:
    """Compile mission text (tests, tools); imports resolve from the current folder and the library path."""
    import tempfile

    from missionctl.language.imports import load_program
    from missionctl.language.parser import parse

    if "import" not in text:  # the common case: no file needed
        return compile_program(_single(parse(text, path), text), floor_map)
    with tempfile.TemporaryDirectory() as tmp:
        where = Path(tmp) / "mission.cdl"
        where.write_text(text, encoding="utf-8")
        return compile_program(load_program(where, (*libs, Path.cwd())), floor_map)


def compile_program(program: Any, floor_map: Any = None) -> FSA:
    """Analyse and lower a loaded program (``language.imports.Program``)."""
    from missionctl.compiler.analysis import analyse
    from missionctl.compiler.lower import lower

    analysis = analyse(program, floor_map)
    if analysis.errors:
        raise BadInput(analysis.errors)
    return lower(analysis)


def planned_legs(fsa: FSA, floor_map: Any, start: str = "home") -> dict[str, list[tuple[float, float]]]:
    """Waypoints of each planned state whose goal is static, planned from the map place ``start``.

    At compile time the robot's pose is unknown, so every plan starts at ``home``
    (the default start of ``run`` and of scenarios).
    """
    from missionctl.compiler.analysis import const_value
    from missionctl.deliberative.planner import planner_for
    from missionctl.language import ast

    if start not in floor_map.places:
        return {}
    planner = planner_for(floor_map)
    origin = (floor_map.places[start].x, floor_map.places[start].y)
    legs: dict[str, list[tuple[float, float]]] = {}
    problems: list[Diagnostic] = []
    for state in fsa.states:
        goal = state.behavior.planned_goal
        try:
            xy: Any = None
            if isinstance(goal, ast.Name) and goal.id in floor_map.places:
                xy = (floor_map.places[goal.id].x, floor_map.places[goal.id].y)
            elif isinstance(goal, ast.Call) and goal.func in ("door", "outside") and isinstance(goal.args[0], ast.Name):
                room = goal.args[0].id
                xy = planner.door(room) if goal.func == "door" else planner.outside(room, const_value(goal.args[1]))
            elif isinstance(goal, ast.PointLit):
                x, y = const_value(goal.x), const_value(goal.y)
                xy = (x, y) if x is not None and y is not None else None
            if xy is not None:
                legs[state.name] = [tuple(w) for w in planner.plan(origin, tuple(xy)).waypoints]
        except BadInput as e:
            problems += [Diagnostic(f"cannot plan state '{state.name}' from '{start}' on map "
                                    f"'{floor_map.name}': {d.message}", state.span, hint=d.hint)
                         for d in e.diagnostics]
    if problems:
        raise BadInput(problems)
    return legs


def _single(module: Any, text: str) -> Any:
    """A one-file program, for text without imports."""
    from missionctl.language.imports import Program

    return Program(main=module, modules=(module,), sources={module.path: text})

