"""MissionLab command files (mlab's "command description language") as scenarios.

A command file is what MissionLab's console runs: the mission's name, its
overlay, the robots (``NEW-ROBOT`` with their parameters) grouped in units,
settings, and a numbered COMMAND LIST (``0. UNIT all START StartPlace``). A
scenario of ours holds the same: a map (the overlay itself, which ``--map``
reads), a robot's start place, a mission, a seed. So each robot becomes one
scenario; its mission is

- ``--mission FILE`` when given;
- else its COMMAND LIST, when that drives it (MOVETO, OCCUPY), written as a
  mission of ours (one state a step);
- else the cfgedit CDL the robot was built from (``<MISSION NAME>.cdl`` beside
  the command file), through the CDL importer (``cdl.py``).

What has no equivalent here (formations, teleoperation, random obstacles) is
an error at its line; display settings are warnings.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lark import Token, Tree

from missionctl import syntax
from missionctl.diagnostics import BadInput, Diagnostic, Span, did_you_mean

_INFO = frozenset({"MISSION_NAME", "SCENARIO", "OVERLAY", "MISSION_AREA", "HEIGHTMAP", "LOAD_MAP", "SP",
                   "NEW_ROBOT", "UNIT", "SET", "CREATE_OBSTACLES", "OBSTACLE", "PRINT"})
FORMAT = syntax.Format(
    "mlab_command", "command file",
    words={"NUMBER": "a number", "ID": "a name", "QSTRING": "a name in quotes", "FILENAME": "a file name",
           "STEP_NUMBER": "a step number ('1.')", "COMMAND_LIST": "'COMMAND LIST:'", "MISSION_NAME": "'MISSION NAME'",
           "IMMEDIATE_COMMAND": "'IMMEDIATE COMMAND:'", "BOOLEAN": "ON or OFF", "TIME": "a time",
           "DATE": "a date", "FORMATION_TYPE": "a formation", "TECHNIQUE_TYPE": "a technique",
           "$END": "the end", "LPAR": "'('", "RPAR": "')'", "COMMA": "','", "EQUAL": "'='", "LESSTHAN": "'<'",
           "MORETHAN": "'>'"},
    groups=(("a statement (MISSION NAME, OVERLAY, NEW-ROBOT, UNIT, SET, ...)", _INFO),))

#: robot parameters that set the generated GoTo's arguments (MissionLab's name -> ours, unit)
GOTO_PARAMETERS = {
    "avoid_obstacle_sphere": ("sphere", "m"),
    "avoid_obstacle_safety_margin": ("safety_margin", "m"),
    "navigation_avoid_obstacle_gain": ("avoid_gain", ""),
    "navigation_move_to_goal_gain": ("move_gain", ""),
    "navigation_noise_gain": ("noise_gain", ""),
    "navigation_noise_persistence": ("persistence", ""),
}
#: robot parameters that set the generated AtGoal's tolerance (the first given is used)
TOLERANCE_PARAMETERS = ("move_to_goal_success_radius", "navigation_success_radius")
#: robot parameters that set the generated mission's drive (m/s): MissionLab's base and top speeds
SPEED_PARAMETERS = {"base_velocity": "base_speed", "max_velocity": "max_speed"}
#: robot parameters whose only right value here is 0: there are no other robots and no formations
ZERO_PARAMETERS = ("navigation_avoid_robot_gain", "navigation_formation_gain")
#: display settings (SET ...) of MissionLab's console
_DISPLAY = {"USE_MILITARY_STYLE", "SHOW_TRAILS", "SHOW_REPELLING_OBSTACLES", "SHOW_MOVEMENT_VECTORS",
            "SHOW_COLORMAP", "DEBUG_ROBOTS", "DEBUG_SIMULATOR", "DEBUG_SCHEDULER", "SCALE_ROBOTS", "ROBOT_LENGTH",
            "ZOOM_FACTOR"}
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class Robot:
    """A NEW-ROBOT: its name, executable and parameters (value and where it was written)."""

    name: str
    executable: str
    span: Span
    parameters: dict[str, tuple[str, Span]]


@dataclass(frozen=True)
class Command:
    """One command of a step: ``UNIT unit-stimpy MOVETO NearDoor`` is ("moveto", "unit-stimpy", "NearDoor")."""

    kind: str
    unit: str | None
    target: str | None
    step: str
    span: Span
    text: str  # the command as written, for comments


@dataclass
class CommandFile:
    """What a command file says, once read; ``warnings`` are what has no use here."""

    path: Path
    mission_name: str | None = None
    overlay: tuple[str, Span] | None = None
    robots: dict[str, Robot] = field(default_factory=dict)
    units: dict[str, list[str]] = field(default_factory=dict)
    unit_spans: dict[str, Span] = field(default_factory=dict)  # where each unit was defined
    seed: int | None = None
    tick: float | None = None
    commands: list[Command] = field(default_factory=list)
    warnings: list[Diagnostic] = field(default_factory=list)

    def members(self, unit: str) -> list[str]:
        """The robots a unit (or robot) name stands for."""
        if unit in self.robots:
            return [unit]
        return [r for sub in self.units.get(unit, []) for r in self.members(sub)]


@dataclass(frozen=True)
class Output:
    """A file an import writes: its name (in the output directory) and text."""

    name: str
    text: str


#: the CDL importer (cfgedit mission, robot name, output directory) -> our mission's outputs; None until it exists
CdlImporter = Callable[[Path, str, Path], list[Output]]


def read_command_file(path: Path, text: str) -> CommandFile:
    """A command file's statements and steps; BadInput for what has no equivalent, with every such line."""
    p = str(path)
    tree = syntax.parse(FORMAT, text, p)
    cf = CommandFile(path)
    errors: list[Diagnostic] = []
    display: list[Span] = []
    head = tree.children[0]
    if isinstance(head, Token) and head.type == "IMMEDIATE_COMMAND":
        raise BadInput.at("an IMMEDIATE COMMAND is a console command, not a mission: it has no scenario",
                          syntax.span(head, p))
    for node in syntax.subtrees(tree):
        if node.data == "step":
            number = str(syntax.tokens(node)[0])
            for cmd in syntax.subtrees(node):
                _command(cf, cmd, number, p, errors, display)
        else:
            _statement(cf, node, p, errors, display)
    if display:
        lines = ", ".join(str(s.line) for s in display)
        cf.warnings.append(Diagnostic(f"display and debugging settings are not used (line{'s' * (len(display) > 1)} "
                                      f"{lines}): they are MissionLab console's", display[0], "warning"))
    _check_units(cf, errors)
    if errors:
        raise BadInput(sorted(errors, key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0)))
    return cf


def _names(node: Tree) -> list[str]:
    return [syntax.unquote(syntax.tokens(n)[0]) for n in syntax.subtrees(node, "name")]


def _first(node: Tree) -> Token:
    tok = node.children[0]
    return tok if isinstance(tok, Token) else syntax.tokens(tok)[0]


def _statement(cf: CommandFile, node: Tree, p: str, errors: list[Diagnostic], display: list[Span]) -> None:
    kw = _first(node)
    at = syntax.span(kw, p)
    kind = str(node.data)
    if kind == "mission_name":
        cf.mission_name = _names(node)[0]
    elif kind == "overlay":
        cf.overlay = (syntax.unquote(syntax.tokens(node)[1]), at)
    elif kind == "new_robot":
        name, executable, *_ = _names(node)
        params = {}
        for par in syntax.subtrees(node, "parameter"):
            key_node = par.children[0]
            key = syntax.unquote(syntax.tokens(key_node)[0]) if isinstance(key_node, Tree) else str(key_node).lower()
            value = par.children[-1]
            text = syntax.unquote(syntax.tokens(value)[0]) if isinstance(value, Tree) else str(value)
            params[key] = (text, syntax.span(_first(par), p))
        if name in cf.robots:
            errors.append(Diagnostic(f"NEW-ROBOT '{name}' is defined twice", at))
        cf.robots[name] = Robot(name, executable, at, params)
    elif kind == "unit":
        _unit(cf, node, at)
    elif kind == "set":
        _setting(cf, node, p, errors, display)
    elif kind in ("scenario", "print"):
        display.append(at)
    elif kind in ("load_map", "heightmap"):
        cf.warnings.append(Diagnostic(f"{kw.upper()} is not used: a console background (put the floor in the "
                                      "overlay)", at, "warning"))
    elif kind == "mission_area":
        errors.append(Diagnostic("MISSION-AREA in a command file has no equivalent: a scenario's world is its map's",
                                 at, hint="give the MISSION-AREA in the overlay"))
    elif kind == "starting_point":
        errors.append(Diagnostic("SP is no longer read by MissionLab itself", at,
                                 hint="give the start as a PP of the overlay and START the unit there"))
    elif kind in ("create_obstacles", "obstacle"):
        errors.append(Diagnostic(f"{kw.upper()} has no equivalent in a scenario: its world is its map", at,
                                 hint="put the obstacles in the overlay (OBSTACLE x y r)"))
    else:  # pragma: no cover - the grammar has no other statement
        errors.append(Diagnostic(f"{kw} has no equivalent in a scenario", at))


def _unit(cf: CommandFile, node: Tree, at: Span) -> None:
    """``UNIT <name> members``: members are robots or ``(...)`` subunits, themselves maybe named."""
    name = _names(node)[0]
    members = _names(node)[1:]
    for i, sub in enumerate(syntax.subtrees(node, "subunit")):
        inner = _names(sub)
        if syntax.tokens(sub)[1:2] and str(syntax.tokens(sub)[1]) == "<":
            _unit(cf, Tree("unit", [Token("UNIT", "UNIT"), *sub.children[1:-1]]), at)
            members.append(inner[0])
        else:
            anon = f"{name}({i + 1})"
            cf.units[anon], cf.unit_spans[anon] = inner, at
            members.append(anon)
    cf.units[name], cf.unit_spans[name] = members, at


def _setting(cf: CommandFile, node: Tree, p: str, errors: list[Diagnostic], display: list[Span]) -> None:
    setting = syntax.subtrees(node, "setting")[0]
    which = setting.children[0]
    assert isinstance(which, Token)
    at = syntax.span(which, p)
    numbers = [float(t) for t in syntax.tokens(setting) if t.type == "NUMBER"]
    if which.type == "SEED":
        cf.seed = abs(int(numbers[0]))
    elif which.type == "CYCLE_DURATION":
        if numbers[0] <= 0:
            errors.append(Diagnostic(f"CYCLE-DURATION must be positive, got {numbers[0]:g}", at))
        cf.tick = numbers[0]
    elif which.type in _DISPLAY:
        display.append(at)
    else:  # OBSTACLE-COVERAGE, MIN/MAX-OBSTACLE-RADIUS: for CREATE-OBSTACLES, which has no equivalent
        cf.warnings.append(Diagnostic(f"{which.upper()} is not used: it shapes CREATE-OBSTACLES' random obstacles",
                                      at, "warning"))


def _command(cf: CommandFile, node: Tree, step: str, p: str, errors: list[Diagnostic], display: list[Span]) -> None:
    kind = str(node.data)
    kw = _first(node)
    at = syntax.span(kw, p)
    text = " ".join(str(t) for t in node.scan_values(lambda v: isinstance(v, Token)))
    if kind in ("set", "print"):
        return _statement(cf, node, p, errors, display)
    if kind in ("create_obstacles", "obstacle", "unit"):
        return _statement(cf, node, p, errors, display)
    names = _names(node)
    for clause in syntax.subtrees(node):
        if clause.data != "name":
            word = str(_first(clause)).upper()
            errors.append(Diagnostic(f"the {word} clause of {kind.upper()} has no equivalent in missionctl",
                                     syntax.span(_first(clause), p), hint="a missionctl robot drives alone, "
                                     "at its own speed, until its goal"))
    if kind in ("teleoperate", "sweepto", "follow", "inject_track"):
        verb = {"teleoperate": "TELEOPERATE", "sweepto": "SWEEPTO", "follow": "FOLLOW"}.get(kind, "INJECTTRACK")
        tok = next((t for t in syntax.tokens(node) if t.type == verb), kw)
        errors.append(Diagnostic(f"{verb} has no equivalent in missionctl", syntax.span(tok, p)))
        return
    if kind == "start_command" and len([t for t in syntax.tokens(node) if t.type == "NUMBER"]) == 2:
        cf.warnings.append(Diagnostic("START's two numbers (MissionLab's offsets from the place) are not used: the "
                                      "robot starts on the place", at, "warning"))
    unit = names[0] if names and kind != "quit" else None
    target = names[1] if len(names) > 1 else None
    cf.commands.append(Command(kind, unit, target, step, at, text))


def _check_units(cf: CommandFile, errors: list[Diagnostic]) -> None:
    known = set(cf.robots) | set(cf.units)
    for c in cf.commands:
        if c.unit is not None and c.unit not in known:
            errors.append(Diagnostic(f"no unit or robot called '{c.unit}'", c.span, hint=did_you_mean(c.unit, known)))
    for unit, members in cf.units.items():
        for m in members:
            if m not in known:
                errors.append(Diagnostic(f"unit '{unit}': no robot called '{m}'", cf.unit_spans.get(unit),
                                         hint=did_you_mean(m, known)))


# -------------------------------------------------------------------------------- to scenarios
def scenarios(cf: CommandFile, out_dir: Path, mission: Path | None = None,
              import_cdl: CdlImporter | None = None) -> tuple[list[Output], list[Diagnostic]]:
    """One scenario per robot (and the missions they need), as files to write in ``out_dir``."""
    from missionctl.deliberative.loaders import load_map

    if cf.overlay is None:
        raise BadInput.at("the command file names no OVERLAY: a scenario needs its map", Span(str(cf.path), 1, 1))
    if not cf.robots:
        raise BadInput.at("the command file defines no robot (NEW-ROBOT)", Span(str(cf.path), 1, 1))
    overlay, at = cf.overlay
    overlay_path = (cf.path.parent / overlay).resolve()
    if not overlay_path.is_file():
        raise BadInput.at(f"the OVERLAY {overlay} does not exist (looked for {overlay_path})", at)
    floor_map = load_map(overlay_path)
    outputs: list[Output] = []
    warnings = list(cf.warnings)
    errors: list[Diagnostic] = []
    for robot in cf.robots.values():
        mine = [c for c in cf.commands if c.kind == "quit" or robot.name in cf.members(c.unit or "")]
        starts = [c for c in mine if c.kind == "start_command"]
        if not starts:
            errors.append(Diagnostic(f"robot '{robot.name}' is never started: no step STARTs a unit it is in",
                                     robot.span))
            continue
        start = starts[0]
        for again in starts[1:]:
            errors.append(Diagnostic(f"a second START of '{robot.name}' has no equivalent: a scenario starts its "
                                     "robot once", again.span))
        if start.target not in floor_map.places:
            errors.append(Diagnostic(f"START: '{start.target}' is not a PP of the overlay {overlay}", start.span,
                                     hint=did_you_mean(start.target or "", floor_map.places)))
            continue
        steps = [c for c in mine if c.kind != "start_command"]
        drives = [c for c in steps if c.kind in ("moveto", "occupy")]
        stem = file_stem(robot.name)
        if mission is not None:
            mission_file = os.path.relpath(mission.resolve(), out_dir.resolve())
            source = "given with --mission"
            if drives:
                warnings.append(Diagnostic(f"the COMMAND LIST's steps for '{robot.name}' are not used: --mission "
                                           "gives its mission", drives[0].span, "warning"))
        elif drives:
            text = _steps_mission(cf, robot, start, steps, floor_map, errors, warnings)
            mission_file = f"{stem}.cdl"
            outputs.append(Output(mission_file, text))
            source = f"its COMMAND LIST, steps {steps[0].step} to {steps[-1].step}"
        else:
            cdl = _robot_cdl(cf, robot)
            if cdl is None or import_cdl is None:
                looked = sorted({f"{n}.cdl" for n in _cdl_names(cf, robot)})
                errors.append(Diagnostic(
                    f"robot '{robot.name}' runs the cfgedit mission it was built from, and it is not beside the "
                    f"command file (looked for {' and '.join(looked)})", robot.span,
                    hint="put the cfgedit mission there, or give a mission of ours with --mission FILE"))
                continue
            made = import_cdl(cdl, robot.name, out_dir)
            outputs += [o for o in made if all(o.name != done.name for done in outputs)]
            mission_file, source = made[0].name, f"its cfgedit mission {cdl.name}"
        _robot_parameters(robot, bool(drives) and mission is None, errors, warnings)
        outputs.append(Output(f"{stem}.yaml", _scenario_yaml(cf, robot, start, overlay_path, out_dir,
                                                           mission_file, source)))
    if errors:
        raise BadInput(sorted(errors, key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0)))
    return outputs, warnings


def _robot_cdl(cf: CommandFile, robot: Robot) -> Path | None:
    """The cfgedit CDL a robot executable was built from: ``<MISSION NAME>.cdl`` or ``<executable>`` less RobotN."""
    for n in _cdl_names(cf, robot):
        p = cf.path.parent / f"{n}.cdl"
        if p.is_file():
            return p
    return None


def _cdl_names(cf: CommandFile, robot: Robot) -> list[str]:
    return [n for n in (cf.mission_name or "", re.sub(r"Robot\d*$", "", robot.executable)) if n]


def _robot_parameters(robot: Robot, generated: bool, errors: list[Diagnostic], warnings: list[Diagnostic]) -> None:
    """Every NEW-ROBOT parameter is used, warned about, or an error (no equivalent)."""
    for key, (value, at) in robot.parameters.items():
        if key in GOTO_PARAMETERS or key in TOLERANCE_PARAMETERS:
            if not generated:
                warnings.append(Diagnostic(f"robot parameter '{key}' is not used: it is for the COMMAND LIST's "
                                           "MOVETO and OCCUPY, and the robot's mission comes from elsewhere", at,
                                           "warning"))
        elif key in ZERO_PARAMETERS:
            if _number(value) != 0:
                errors.append(Diagnostic(f"robot parameter '{key}' = {value} has no equivalent: missionctl runs one "
                                         "robot, without formations", at))
        elif key == "robot_type":
            warnings.append(Diagnostic(f"robot_type {value} is simulated as a Nomad 200", at, "warning"))
        elif key == "run_type":
            if value.upper() != "SIMULATION":
                warnings.append(Diagnostic(f"run_type {value}: the scenario is a simulation; run the mission on "
                                           "the robot with `missionctl run`", at, "warning"))
        elif key in SPEED_PARAMETERS:
            speed = _number(value)
            if speed is None or speed <= 0:
                errors.append(Diagnostic(f"robot parameter '{key}' must be a speed in m/s above 0, got {value}", at))
            elif not generated:
                warnings.append(Diagnostic(f"robot parameter '{key}' is not used: the robot's mission comes from "
                                           "elsewhere and sets its own drive (base_speed, max_speed)", at, "warning"))
        else:
            errors.append(Diagnostic(f"robot parameter '{key}' has no equivalent in missionctl", at,
                                     hint=did_you_mean(key, [*GOTO_PARAMETERS, *TOLERANCE_PARAMETERS,
                                                             *SPEED_PARAMETERS])))


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _steps_mission(cf: CommandFile, robot: Robot, start: Command, steps: list[Command], floor_map: Any,
                   errors: list[Diagnostic], warnings: list[Diagnostic]) -> str:
    """A robot's COMMAND LIST as a mission of ours: one state a step, each done when its goal is reached."""
    args = []
    for key, (ours, unit) in GOTO_PARAMETERS.items():
        if key in robot.parameters:
            value, at = robot.parameters[key]
            if _number(value) is None:
                errors.append(Diagnostic(f"robot parameter '{key}' must be a number, got {value}", at))
                continue
            args.append(f"{ours} = {value}{' ' + unit if unit else ''}")
    tolerance = next((robot.parameters[k][0] for k in TOLERANCE_PARAMETERS if k in robot.parameters), None)
    at_goal = (lambda place: f"AtGoal({place}, {tolerance} m)") if tolerance else (lambda place: f"AtGoal({place})")
    lines = [f"// {robot.name}: the COMMAND LIST of the MissionLab command file {cf.path.name}, as a mission.",
             "// Imported by `missionctl import`: one state a step, each done when its goal is reached;",
             "// the robot's NEW-ROBOT parameters are the GoTo's and AtGoal's arguments and its drive.",
             'import "standard.cdl";', "", f"mission {_identifier(robot.name)} {{"]
    for key, setting in SPEED_PARAMETERS.items():
        if key in robot.parameters and (_number(robot.parameters[key][0]) or 0) > 0:
            value, at = robot.parameters[key]
            lines.append(f"    {setting} = {value} m/s;  // NEW-ROBOT {key} (line {at.line})")
    names: set[str] = set()

    def state_name(c: Command) -> str:
        base = "Step" + re.sub(r"[^A-Za-z0-9]", "", c.step)
        name, n = base, 1
        while name in names:
            n += 1
            name = f"{base}_{n}"
        names.add(name)
        return name

    first = state_name(start)
    lines.append(f"    start state {first}: Stop();  // {start.step} {start.text}")
    states: list[tuple[str, str]] = [(first, "true")]  # each state and when it is done
    for c in steps:
        state = state_name(c)
        note = f"  // {c.step} {c.text}"
        if c.kind == "quit":
            lines.append(f"    terminal state {state}: Stop() {{ on enter {{ outcome quit; }} }}{note}")
            states.append((state, ""))
            break
        if c.kind == "stop":
            lines.append(f"    state {state}: Stop();{note}")
            states.append((state, "true"))
            continue
        place = c.target or ""
        if place not in floor_map.places:
            errors.append(Diagnostic(f"{c.kind.upper()}: '{place}' is not a PP of the overlay", c.span,
                                     hint=did_you_mean(place, floor_map.places)))
        elif not _NAME.match(place):
            errors.append(Diagnostic(f"{c.kind.upper()}: '{place}' cannot be named in a mission of ours "
                                     "(letters, digits and _ only)", c.span,
                                     hint="rename the PP in the overlay, or give an alias in a map of ours"))
        lines.append(f"    state {state}: GoTo({', '.join([place, *args])});{note}")
        states.append((state, at_goal(place)))
    if states[-1][1]:
        lines.append("    terminal state Done: Stop() { on enter { outcome done; } }  // the COMMAND LIST's end")
        states.append(("Done", ""))
    lines.append("")
    lines += [f"    {a} -> {b} when {done};" for (a, done), (b, _) in zip(states, states[1:])]
    lines.append("}")
    return "\n".join(lines) + "\n"


def _identifier(name: str) -> str:
    """A robot's name as a mission name of ours."""
    ident = re.sub(r"[^A-Za-z0-9_]", "_", name)
    return ident if _NAME.match(ident) else f"Robot_{ident}"


def file_stem(name: str) -> str:
    """The file name (without suffix) of a robot's scenario and mission: its name, safe for a file system."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name) or "robot"


def _scenario_yaml(cf: CommandFile, robot: Robot, start: Command, overlay: Path, out_dir: Path, mission: str,
                   source: str) -> str:
    """A scenario file of ours for one robot; paths relative to where it is written."""
    q = json.dumps
    map_file = os.path.relpath(overlay, out_dir.resolve())
    title = f' (MISSION NAME "{cf.mission_name}")' if cf.mission_name else ""
    lines = [f"# {robot.name}: imported by `missionctl import` from the MissionLab command file {cf.path.name}{title},",
             f"# robot {robot.name} (NEW-ROBOT at line {robot.span.line}).",
             f"name: {q(robot.name)}",
             f"map: {q(map_file)}  # the OVERLAY, read as a map",
             f"mission: {q(mission)}  # {source}",
             f"seed: {cf.seed if cf.seed is not None else 0}" + ("  # SET SEED" if cf.seed is not None else ""),
             f"tick: {cf.tick:g} s  # SET CYCLE-DURATION" if cf.tick else "tick: 0.1 s",
             "duration: 900 s",
             "robot:",
             f"  start: {q(start.target)}  # step {start.step} {start.text}"]
    return "\n".join(lines) + "\n"
