"""cfgedit's CDL missions as missions of ours (``missionctl import FILE.cdl``).

A cfgedit mission binds an architecture (``bindArch AuRA.urban;``), instantiates
binding points (``instBP $AN_625 from movement(...)``) and ties them into robots
(``vehicle``), which the configuration at the end groups. A robot's wheels
(``movement``, bound to a ``DRIVE`` actuator) are driven by an FSA: each state's
behavior is a ``society[STATE]`` (an agent of the library, with its ``%Param =
{value}`` settings), each transition a ``rules[STATE] = if [TRIGGER] goto
STATE``. Each robot becomes one mission of ours that imports
``behaviors/missionlab.cdl``, which holds cfgedit's agents under their own names
and parameters, so the translation is name for name: the library says which
agents exist, what their parameters are and in which units the values are
written (MissionLab's metres, seconds and degrees). The DRIVE actuator's speeds
become the mission's drive settings. cfgedit's state names (``|State1|``,
``$AN_671``) stay as comments.

Missions built from MissionLab's primitives rather than library agents (a
``COOP`` of ``NOISE`` and ``AVOID_STATIC_OBSTACLES``, as cfgedit's first
versions wrote them) become assemblages of our primitive motor schemas.

Whatever has no equivalent (another actuator, a nested FSA, a library
definition, an agent missionctl does not have) is an error at its line naming
it; what has no use here (a camera that only stops, an instance no robot uses)
is a warning. Where cfgedit drew each box (``<x,y>``) is not kept: it only
places the box on cfgedit's canvas.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from lark import Token, Tree

from missionctl import syntax
from missionctl.diagnostics import BadInput, Diagnostic, Span, did_you_mean
from missionctl.missionlab.command import Output, file_stem

_DEFINITIONS = frozenset({"BINDARCH", "DEFARCH", "DEFNAMEDVALUE", "DEFTYPE", "DEFOP", "DEFAGENT", "DEFROBOT",
                          "DEFIBP", "DEFOBP", "DEFRBP", "DEFSENSOR", "DEFACTUATOR", "INSTBP", "INSTGROUP",
                          "INSTAGENT", "INSTSENSOR", "INSTACTUATOR", "INSTROBOT", "INSTOP"})
FORMAT = syntax.Format(
    "cfgedit", "cfgedit mission",
    words={"NAME": "a name", "INLINE_NAME": "a name with ':'", "PU_PARM_NAME": "a %parameter", "NUMBER": "a number",
           "INITIALIZER": "a value in {}", "DESCRIPTION": "a |description|", "START_PU": "'{^'",
           "START_PU_ADV": "'{@^'", "START_PAIR": "'{&'", "RB": "'}'", "UP": "'^'", "$END": "the end",
           "LPAR": "'('", "RPAR": "')'", "LSQB": "'['", "RSQB": "']'", "LESSTHAN": "'<'", "MORETHAN": "'>'",
           "COMMA": "','", "SEMICOLON": "';'", "EQUAL": "'='"},
    groups=(("a statement (bindArch, instBP, instGroup, ..., or the configuration)", _DEFINITIONS),))

#: the architectures whose agents behaviors/missionlab.cdl holds
ARCHITECTURES = ("AuRA", "AuRA.urban")
#: the binding point a robot's wheels are, the actuators that drive them, and what those take
MOVEMENT, DRIVES = "movement", ("DRIVE", "DRIVE_W_SPIN")
#: the DRIVE actuator's speeds -> our drive settings (docs/language.md)
SPEEDS = {"base_vel": "base_speed", "max_vel": "max_speed", "cautious_vel": "cautious_speed"}
#: the library's agents that end a mission (HALT): their state becomes terminal
TERMINATE = ("Terminate", "TerminateMission")
#: the library file the imported missions import
LIBRARY = "missionlab.cdl"
#: a value's unit in our language, by the kind of the library parameter it sets
_UNITS = {"length": "m", "duration": "s", "angle": "deg", "speed": "m/s", "number": ""}
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")


# ------------------------------------------------------------------------- the parse, as data
@dataclass
class Ref:
    """An agent by name, maybe called with parameters and named inline: ``base:DRIVE_W_SPIN(...)``."""

    names: tuple[str, ...]  # its inline names, outermost first
    name: str
    parms: list[Item] | None
    desc: str | None
    span: Span


@dataclass
class Group:
    """``name:[ items ]``: agents and %parameters together (a state's behavior, a robot's parts)."""

    name: str | None
    items: list[Item]
    desc: str | None
    span: Span


@dataclass
class Init:
    """A value as written, ``{10.0, 11.0}`` (without its braces)."""

    text: str
    span: Span


@dataclass
class Pushed:
    """``{^}``, ``{^Map_Location %Goal_Location}``, ``^``: a parameter pushed up to a library definition."""

    span: Span


@dataclass
class Rule:
    """An FSA transition: ``if [ trigger ] goto TARGET``."""

    items: list[Item]
    desc: str | None
    target: str
    target_span: Span
    span: Span


@dataclass
class Links:
    """``( links )`` as a value."""

    items: list[Item]
    span: Span


Agent = Ref | Group
Value = Ref | Group | Init | Pushed | Rule | Links


@dataclass
class Link:
    """``name[index]<x,y>|desc| = value``; ``value`` None when nothing is bound."""

    name: str
    index: str | None
    desc: str | None
    value: Value | None
    span: Span
    index_span: Span | None = None


Item = Ref | Group | Link


@dataclass
class Instance:
    """A named top-level instance: ``instBP $AN_625 from movement(...)``, ``instGroup g from [...]``."""

    keyword: str
    name: str
    agent: Agent
    span: Span
    used: bool = False


@dataclass
class Cdl:
    """A cfgedit file, read."""

    path: Path
    end: Span  # where the file ends, for what is missing
    first: Span | None = None  # the first statement
    architecture: tuple[str, Span] | None = None
    instances: dict[str, Instance] = field(default_factory=dict)
    configuration: list[Agent] = field(default_factory=list)


class _Reader:
    """Parse tree -> the data above; definitions (a library's) are errors."""

    def __init__(self, path: Path, text: str):
        self.p = str(path)
        lines = text.rstrip().splitlines() or [""]
        self.cdl = Cdl(path, Span(self.p, len(lines), len(lines[-1]) + 1))
        self.errors: list[Diagnostic] = []

    def file(self, tree: Tree) -> Cdl:
        for node in syntax.subtrees(tree):
            kind = str(node.data)
            first = node.children[0]
            at = syntax.span(first, self.p) if isinstance(first, Token) else self.span_of(node)
            self.cdl.first = self.cdl.first or at
            if kind == "bind_arch":
                self.cdl.architecture = (str(syntax.tokens(node)[1]), at)
            elif kind == "configuration":
                self.cdl.configuration.append(self.agent(syntax.subtrees(node)[0]))
            elif kind.startswith("inst_"):
                self.instance(node, at)
            else:
                word = str(first)
                self.errors.append(Diagnostic(
                    f"{word} defines a library item, which has no equivalent in a mission", at,
                    hint="missionctl's MissionLab agents are behaviors/missionlab.cdl, in its own language; "
                         "define new ones there"))
        return self.cdl

    def instance(self, node: Tree, at: Span) -> None:
        toks = [c for c in node.children if isinstance(c, Token)]
        keyword = str(toks[0])
        names = [t for t in toks if t.type == "NAME"]
        name = str(names[0])
        if node.data == "inst_group":
            items = self.items(next((c for c in syntax.subtrees(node, "items")), None))
            agent: Agent = Group(None, items, None, syntax.span(names[0], self.p))
        else:
            inline = tuple(str(t)[:-1] for t in toks if t.type == "INLINE_NAME")
            cls = names[1]
            parms = next(iter(syntax.subtrees(node, "parms")), None)
            agent = Ref(inline, str(cls), self.items(_items_of(parms)) if parms is not None else [],
                        _desc(node), syntax.span(cls, self.p))
        if name in self.cdl.instances:
            self.errors.append(Diagnostic(f"'{name}' is instantiated twice", at))
        self.cdl.instances[name] = Instance(keyword, name, agent, at)

    def span_of(self, node: Tree) -> Span:
        tok = next(node.scan_values(lambda v: isinstance(v, Token)))
        return syntax.span(tok, self.p)

    def items(self, node: Tree | None) -> list[Item]:
        if node is None:
            return []
        return [self.item(c) for c in node.children if isinstance(c, Tree)]

    def item(self, node: Tree) -> Item:
        if node.data == "link":
            return self.link(node)
        return self.agent(node)

    def agent(self, node: Tree) -> Agent:
        toks = syntax.tokens(node)
        if node.data == "group":
            inline = next((t for t in toks if t.type == "INLINE_NAME"), None)
            items = self.items(next(iter(syntax.subtrees(node, "items")), None))
            where = inline if inline is not None else next(t for t in toks if str(t) == "[")
            return Group(str(inline)[:-1] if inline is not None else None, items, _desc(node),
                         syntax.span(where, self.p))
        name = next(t for t in toks if t.type == "NAME")
        parms = next(iter(syntax.subtrees(node, "parms")), None)
        return Ref(tuple(str(t)[:-1] for t in toks if t.type == "INLINE_NAME"), str(name),
                   self.items(_items_of(parms)) if parms is not None else None, _desc(node),
                   syntax.span(name, self.p))

    def link(self, node: Tree) -> Link:
        lhs = node.children[0]
        assert isinstance(lhs, Tree)
        toks = syntax.tokens(lhs)
        names = [t for t in toks if t.type in ("NAME", "PU_PARM_NAME")]
        index = names[1] if len(names) > 1 else None
        value = next((c for c in node.children[1:] if c is not None and not (isinstance(c, Token) and str(c) == "=")),
                     None)
        return Link(str(names[0]), str(index) if index is not None else None, _desc(lhs), self.value(value),
                    syntax.span(names[0], self.p), syntax.span(index, self.p) if index is not None else None)

    def value(self, v: Tree | Token | None) -> Value | None:
        if v is None:
            return None
        if isinstance(v, Token):  # an INITIALIZER or ^ on its own
            return Init(str(v)[1:-1], syntax.span(v, self.p)) if v.type == "INITIALIZER" \
                else Pushed(syntax.span(v, self.p))
        kind = str(v.data)
        first = next(v.scan_values(lambda t: isinstance(t, Token)))
        at = syntax.span(first, self.p)
        if kind == "initializer":
            return Init(str(first)[1:-1], at)
        if kind == "pushed_up":
            return Pushed(at)
        if kind == "links":
            return Links(self.items(next(iter(syntax.subtrees(v, "items")), None)), at)
        if kind == "rule":
            toks = syntax.tokens(v)
            target = toks[-1]
            return Rule(self.items(next(iter(syntax.subtrees(v, "items")), None)), _desc(v), str(target),
                        syntax.span(target, self.p), at)
        return self.agent(v)


def _items_of(parms: Tree | None) -> Tree | None:
    return next(iter(syntax.subtrees(parms, "items")), None) if parms is not None else None


def _desc(node: Tree) -> str | None:
    d = next((t for t in syntax.tokens(node) if t.type == "DESCRIPTION"), None)
    return str(d)[1:-1] if d is not None else None


def read_cdl(path: Path, text: str) -> Cdl:
    """A cfgedit file's statements as data; BadInput at its syntax errors and library definitions."""
    reader = _Reader(path, text)
    cdl = reader.file(syntax.parse(FORMAT, text, str(path)))
    if reader.errors:
        raise BadInput(reader.errors)
    return cdl


# ----------------------------------------------------------------- the library, as cfgedit sees it
@dataclass(frozen=True)
class LibraryAgent:
    """An agent of behaviors/missionlab.cdl: its kind, its parameters (name -> kind) and the motivations it uses."""

    name: str
    kind: str  # "trigger" | "assemblage" | "schema"
    params: dict[str, str]  # name -> "length", "duration", "angle", "speed", "number", "point", "bool", "class"
    motivations: tuple[str, ...] = ()


@cache
def library() -> dict[str, LibraryAgent]:
    """The agents of behaviors/missionlab.cdl, and the built-in Stop, read from the library itself."""
    from missionctl.compiler.builtins import BUILTINS
    from missionctl.language import ast
    from missionctl.language.parser import parse
    from missionctl.resources import data_dir
    from missionctl.units import dimension

    path = data_dir("behaviors") / LIBRARY
    module = parse(path.read_text(encoding="utf-8"), str(path))
    declared = {i.name for i in module.items if isinstance(i, (ast.TriggerDecl, ast.AssemblageDecl))}
    out = {"Stop": LibraryAgent("Stop", "schema", {})}
    for item in module.items:
        if not isinstance(item, (ast.TriggerDecl, ast.AssemblageDecl)):
            continue
        params: dict[str, str] = {}
        for p in item.params:
            d = p.default
            if d is None:
                params[p.name] = "point" if p.planned else "class"
            elif isinstance(d, ast.PointLit):
                params[p.name] = "point"
            elif isinstance(d, ast.Bool):
                params[p.name] = "bool"
            else:
                params[p.name] = dimension(d.unit) if isinstance(d, ast.Number) else "number"
        free: dict[str, None] = {}
        local = set(params) | declared | set(BUILTINS)
        for node in _walk(item):
            name = node.id if isinstance(node, ast.Name) else node.target if isinstance(node, ast.Assign) else None
            if name is not None and name not in local:
                free[name] = None
        kind = "trigger" if isinstance(item, ast.TriggerDecl) else "assemblage"
        out[item.name] = LibraryAgent(item.name, kind, params, tuple(free))
    return out


def _walk(node: object) -> Iterator[object]:
    """Every AST node under ``node`` (dataclass fields, tuples)."""
    from dataclasses import fields, is_dataclass

    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, tuple):
            stack.extend(n)
        elif is_dataclass(n):
            yield n
            stack.extend(getattr(n, f.name) for f in fields(n) if f.name not in ("span", "parts"))


# --------------------------------------------------------------------------------- to missions
@dataclass
class _Robot:
    name: str
    cls: str
    span: Span
    parts: list[Agent]


@dataclass
class _Mission:
    """What one robot's mission says, collected before it is written."""

    robot: _Robot
    settings: list[tuple[str, str, str]] = field(default_factory=list)  # (setting, value, comment)
    notes: list[str] = field(default_factory=list)  # comments at the head of the mission block
    assemblages: list[str] = field(default_factory=list)  # generated for primitive-level behaviors
    states: list[str] = field(default_factory=list)
    transitions: list[str] = field(default_factory=list)
    motivations: dict[str, None] = field(default_factory=dict)
    names: set[str] = field(default_factory=set)  # assemblage names taken


class _Importer:
    def __init__(self, cdl: Cdl):
        self.cdl = cdl
        self.p = str(cdl.path)
        self.errors: list[Diagnostic] = []
        self.warnings: list[Diagnostic] = []
        self.lib = library()
        self._resolving: list[str] = []

    def error(self, message: str, at: Span | None, hint: str | None = None) -> None:
        self.errors.append(Diagnostic(message, at, hint=hint))

    def warn(self, message: str, at: Span | None) -> None:
        self.warnings.append(Diagnostic(message, at, "warning"))

    # -------------------------------------------------------------- names and references
    def resolve(self, agent: Agent) -> Agent:
        """A reference to a named instance (``$AN_625``, ``cur_heading_group``) as that instance's agent."""
        if isinstance(agent, Ref) and agent.parms is None and not agent.names and agent.name in self.cdl.instances:
            inst = self.cdl.instances[agent.name]
            inst.used = True
            if agent.name in self._resolving:
                self.error(f"'{agent.name}' refers to itself", agent.span)
                return Group(None, [], None, agent.span)
            self._resolving.append(agent.name)
            try:
                return self.resolve(inst.agent)
            finally:
                self._resolving.pop()
        return agent

    def only(self, agent: Agent) -> Agent:
        """A group holding one agent and nothing else, as that agent (cfgedit wraps agents so)."""
        agent = self.resolve(agent)
        while isinstance(agent, Group) and len(agent.items) == 1 and not isinstance(agent.items[0], Link):
            agent = self.resolve(agent.items[0])
        return agent

    # ------------------------------------------------------------------------------ robots
    def robots(self) -> list[_Robot]:
        if self.cdl.architecture is None:
            self.error("the file binds no architecture (bindArch AuRA.urban;): it is not a cfgedit mission",
                       self.cdl.first or self.cdl.end, hint="cfgedit's missions begin with bindArch")
        elif self.cdl.architecture[0] not in ARCHITECTURES:
            arch, at = self.cdl.architecture
            self.warn(f"bindArch {arch}: missionctl's MissionLab agents (behaviors/missionlab.cdl) are those of "
                      f"{' and '.join(ARCHITECTURES)}", at)
        if not self.cdl.configuration:
            self.error("the file has no configuration (the group of robots at its end): no robot to import",
                       self.cdl.end)
        found: list[_Robot] = []
        for agent in self.cdl.configuration:
            self.collect(agent, found)
        return found

    def unused(self) -> None:
        """Instances no robot uses (once every robot's mission is made)."""
        for inst in self.cdl.instances.values():
            if not inst.used:
                self.warn(f"{inst.keyword} {inst.name} is not used by any robot", inst.span)

    def collect(self, agent: Agent, found: list[_Robot]) -> None:
        agent = self.resolve(agent)
        if isinstance(agent, Group):
            for item in agent.items:
                if isinstance(item, Link):
                    self.error(f"the configuration sets '{item.name}': it holds robots, not parameters", item.span)
                else:
                    self.collect(item, found)
        elif agent.name == "vehicle":
            robot = self.robot(agent)
            if robot is not None:
                if any(r.name == robot.name for r in found):
                    self.error(f"a second robot named '{robot.name}'", robot.span)
                found.append(robot)
        else:
            self.error(f"'{agent.name}' in the configuration is not a robot (a vehicle binding point)", agent.span)

    def robot(self, vehicle: Ref) -> _Robot | None:
        bound = [link for link in vehicle.parms or [] if isinstance(link, Link) and link.name == "bound_to"]
        for item in vehicle.parms or []:
            if not (isinstance(item, Link) and item.name == "bound_to"):
                self.error(f"the vehicle's {_what(item)} has no equivalent: a robot is its parts", _span(item))
        if not bound or not isinstance(bound[0].value, Ref) or bound[0].value.parms is None:
            self.error("a vehicle that is bound to no robot", vehicle.span)
            return None
        body = bound[0].value
        parts: list[Agent] = []
        name = body.names[-1] if body.names else None
        for item in body.parms or []:
            if isinstance(item, Link):
                self.error(f"robot {body.name}'s '{item.name}' has no equivalent: a robot is its parts", item.span)
                continue
            inner = self.resolve(item)
            if isinstance(inner, Group):
                name = name or inner.name
                parts += [x for x in inner.items if not isinstance(x, Link)]
                for x in inner.items:
                    if isinstance(x, Link):
                        self.error(f"'{x.name}' among robot {body.name}'s parts has no equivalent", x.span)
            else:
                parts.append(inner)
        self.warn(f"robot {name or body.name} ({body.name}) is simulated as a Nomad 200", body.span)
        return _Robot(name or body.name, body.name, body.span, parts)

    # ------------------------------------------------------------------------------ missions
    def mission(self, robot: _Robot) -> str:
        m = _Mission(robot, names={*self.lib})
        wheels: list[Ref] = []
        for part in robot.parts:
            part = self.resolve(part)
            if isinstance(part, Ref) and part.name == MOVEMENT:
                wheels.append(part)
            elif isinstance(part, Ref) and part.name == "pantilt":
                self.camera(part)
            else:
                name = part.name if isinstance(part, Ref) else "a group"
                self.error(f"binding point '{name}' of robot {robot.name} has no equivalent: the Nomad 200 here "
                           "has wheels (movement) only", part.span)
        if not wheels:
            self.error(f"robot {robot.name} has no wheels (a movement binding point): it has no mission", robot.span)
            return ""
        for extra in wheels[1:]:
            self.error(f"robot {robot.name} has a second movement binding point", extra.span)
        self.wheels(wheels[0], m)
        return self.write(m)

    def camera(self, pantilt: Ref) -> None:
        """A pan-tilt camera: missionctl's robot has none; harmless only if its FSA never moves it."""
        fsas = [x for x in _agents_in(pantilt) if x.name == "FSA"]
        moving = [s for fsa in fsas for s in self.societies(fsa) if self.society_agent(s) not in ("Stop", None)]
        if moving:
            self.error(f"the camera (PANTILT) is driven by '{self.society_agent(moving[0])}': missionctl's robot has "
                       "no pan-tilt camera", _span(moving[0]))
        else:
            self.warn("the camera's FSA (PANTILT) only stops: missionctl's robot has no pan-tilt camera, so it is "
                      "left out", pantilt.span)

    def wheels(self, movement: Ref, m: _Mission) -> None:
        """The movement binding point: its DRIVE actuator's speeds and the behavior driving it."""
        drive: Ref | None = None
        behavior: Value | None = None
        bp_speeds: dict[str, Link] = {}
        for item in movement.parms or []:
            if isinstance(item, Link) and item.name == "bound_to" and isinstance(item.value, Ref):
                drive = item.value
            elif isinstance(item, Link) and item.name == "v":
                behavior = item.value
            elif isinstance(item, Link) and item.name in SPEEDS:
                bp_speeds[item.name] = item
            elif isinstance(item, Link) and item.name in ("speed", "heading") and item.value is None:
                pass  # the binding point's unbound inputs
            else:
                self.error(f"the movement binding point's {_what(item)} has no equivalent", _span(item))
        if drive is None:
            self.error("the movement binding point is bound to no actuator", movement.span)
            return
        if drive.name not in DRIVES:
            self.error(f"actuator '{drive.name}' has no equivalent: the wheels are driven by "
                       f"{' or '.join(DRIVES)}", drive.span, did_you_mean(drive.name, DRIVES))
            return
        speeds: dict[str, Link] = {}
        cautious: Link | None = None
        for item in drive.parms or []:
            if isinstance(item, Link) and item.name == "v":
                if item.value is not None and behavior is not None:
                    self.error(f"both the movement binding point and {drive.name} bind 'v'", item.span)
                behavior = item.value if item.value is not None else behavior
            elif isinstance(item, Link) and item.name in SPEEDS:
                speeds[item.name] = item
            elif isinstance(item, Link) and item.name == "cautious_mode":
                cautious = item
            else:
                self.error(f"{drive.name}'s {_what(item)} has no equivalent", _span(item),
                           did_you_mean(_name(item), [*SPEEDS, "cautious_mode", "v"]))
        for name, link in bp_speeds.items():
            if name in speeds:
                self.warn(f"the movement binding point's {name} is not used: {drive.name} drives by its own "
                          f"{name} (line {speeds[name].span.line})", link.span)
            else:
                speeds[name] = link
        self.drive_settings(drive, speeds, cautious, m)
        if behavior is None:
            self.error(f"nothing drives the wheels: {drive.name}'s 'v' is bound to no behavior", drive.span)
        elif isinstance(behavior, Ref) and behavior.name == "FSA":
            self.fsa(behavior, m)
        elif isinstance(behavior, (Ref, Group)):
            call = self.behavior(behavior, m, [])
            if call:
                name = call.split("(")[0]
                m.states.append(f"start state {name}: {call};  // the wheels' behavior (line {behavior.span.line}),"
                                " without an FSA")
        else:
            self.error(f"{drive.name}'s 'v' is bound to a value, not a behavior", _value_span(behavior))

    def drive_settings(self, drive: Ref, speeds: dict[str, Link], cautious: Link | None, m: _Mission) -> None:
        mode = None
        if cautious is not None:
            mode = self.boolean(cautious, f"{drive.name}'s cautious_mode")
        for name in ("base_vel", "max_vel", "cautious_vel"):
            link = speeds.get(name)
            if link is None:
                continue
            value = self.number(link, f"{drive.name}'s {name}")
            if value is None:
                continue
            if name == "cautious_vel" and not mode:
                m.notes.append(f"{drive.name}'s cautious_vel {value} m/s is off: cautious_mode is "
                               f"{'false' if cautious is not None else 'not set'} (line {link.span.line})")
                continue
            m.settings.append((SPEEDS[name], f"{value} m/s", f"{drive.name}'s {name} (line {link.span.line})"))
        if mode and "cautious_vel" not in speeds and cautious is not None:
            self.error(f"{drive.name}'s cautious_mode is true but no cautious_vel is given", cautious.span)

    # --------------------------------------------------------------------------------- the FSA
    def societies(self, fsa: Ref) -> list[Link]:
        return [x for x in fsa.parms or [] if isinstance(x, Link) and x.name == "society"]

    def society_agent(self, society: Link) -> str | None:
        agents = [x for x in _contents(society.value) if not isinstance(x, Link)]
        agent = self.resolve(agents[0]) if agents else None
        return agent.name if isinstance(agent, Ref) else None

    def fsa(self, fsa: Ref, m: _Mission) -> None:
        societies: dict[str, Link] = {}
        rules: list[Link] = []
        for item in fsa.parms or []:
            if isinstance(item, Link) and item.name == "society" and item.index is not None:
                if item.index in societies:
                    self.error(f"state {item.index} has a second society", item.span)
                societies[item.index] = item
            elif isinstance(item, Link) and item.name == "rules" and item.index is not None:
                rules.append(item)
            else:
                self.error(f"the FSA's {_what(item)} has no equivalent (an FSA is its society[] states and "
                           "rules[] transitions)", _span(item))
        if "Start" not in societies:
            self.error("the FSA has no society[Start]: it has no start state", fsa.span)
            return
        names = _state_names(societies)
        for index, society in societies.items():
            self.state(index, names[index], society, m)
        order = {index: i for i, index in enumerate(societies)}
        for rule in sorted(rules, key=lambda r: order.get(r.index or "", len(order))):  # by state, stable
            self.transition(rule, names, m)

    def state(self, index: str, name: str, society: Link, m: _Mission) -> None:
        where = f"{index} |{society.desc}|" if society.desc else index
        agents = [x for x in _contents(society.value) if not isinstance(x, Link)]
        head = "start state" if index == "Start" else "state"
        if len(agents) == 1 and isinstance(self.only(agents[0]), Ref) and self.only(agents[0]).name in TERMINATE:
            head = "terminal state"
        call = self.behavior(society.value, m, []) if society.value is not None else None
        if society.value is None:
            self.error(f"state {where} has no behavior", society.span)
        if not call:
            return
        body = " { on enter { outcome terminated; } }" if head == "terminal state" else ";"
        m.states.append(f"{head} {name}: {call}{body}  // society[{where}] (line {society.span.line})")

    def transition(self, rule: Link, names: dict[str, str], m: _Mission) -> None:
        if not isinstance(rule.value, Rule):
            self.error(f"rules[{rule.index}] is not a transition (if [...] goto STATE)", rule.span)
            return
        r = rule.value
        source = names.get(rule.index or "")
        if source is None:
            self.error(f"rules[{rule.index}]: the FSA has no state {rule.index} (no society[{rule.index}])",
                       rule.index_span or rule.span, did_you_mean(rule.index or "", names))
        target = names.get(r.target)
        if target is None:
            self.error(f"goto {r.target}: the FSA has no state {r.target} (no society[{r.target}])", r.target_span,
                       did_you_mean(r.target, names))
        condition = self.trigger(r, m)
        if source is None or target is None or condition is None:
            return
        note = f"rules[{rule.index}]" + (f" |{r.desc}|" if r.desc else "") + f" (line {rule.span.line})"
        m.transitions.append(f"{source} -> {target} when {condition};  // {note}")

    def trigger(self, r: Rule, m: _Mission) -> str | None:
        agents = [x for x in r.items if not isinstance(x, Link)]
        params = [x for x in r.items if isinstance(x, Link)]
        if not agents:
            return "Immediate" if not params else None
        if len(agents) > 1:
            self.error("a transition with several triggers has no equivalent: cfgedit gives each rule one",
                       _span(agents[1]))
            return None
        agent = self.resolve(agents[0])
        if not isinstance(agent, Ref) or agent.parms is not None:
            self.error(f"the trigger of a transition is {_what(agent)}: only library triggers have an equivalent",
                       _span(agent))
            return None
        return self.call(agent, params, "trigger", m)

    # ---------------------------------------------------------------------------- behaviors
    def behavior(self, value: Value | None, m: _Mission, params: list[Link], label: str | None = None
                 ) -> str | None:
        """A state's behavior as a call of ours: a library agent with its parameters, or a generated assemblage
        (named ``label``, else after cfgedit's names for it)."""
        if isinstance(value, Group):
            label = label or value.name
            params = params + [x for x in value.items if isinstance(x, Link)]
            agents = [x for x in value.items if not isinstance(x, Link)]
            if len(agents) != 1:
                what = "no agent" if not agents else f"{len(agents)} agents"
                self.error(f"a behavior of {what} has no equivalent: cfgedit gives each state one", value.span)
                return None
            inner = self.resolve(agents[0])
            if isinstance(inner, Group):
                return self.behavior(inner, m, params, label)
            value = inner
        if not isinstance(value, Ref):
            self.error("a behavior that is a value has no equivalent", _value_span(value))
            return None
        ref = self.resolve(value)
        if isinstance(ref, Group):
            return self.behavior(ref, m, params, label or value.name)
        if ref.name == "FSA":
            self.error("an FSA inside a state (a sub-FSA) has no equivalent: one FSA drives a robot", ref.span)
            return None
        if ref.parms is None:
            return self.call(ref, params, "assemblage", m)
        if params:
            self.error(f"%{params[0].name.lstrip('%')} set for {ref.name}, which is called with its own parameters",
                       params[0].span)
        return self.primitive_behavior(ref, m, label)

    def call(self, ref: Ref, params: list[Link], kind: str, m: _Mission) -> str | None:
        """``GoTo(Goal_Location = (10.0 m, 11.0 m), ...)`` for a library agent and its ``%Param = {value}``s."""
        agent = self.lib.get(ref.name)
        known = [a.name for a in self.lib.values() if (a.kind == "trigger") == (kind == "trigger")]
        if agent is None:
            what = "trigger" if kind == "trigger" else "behavior"
            self.error(f"{what} '{ref.name}' has no equivalent in missionctl", ref.span,
                       did_you_mean(ref.name, known) or f"behaviors/missionlab.cdl has: {', '.join(sorted(known))}")
            return None
        if (agent.kind == "trigger") != (kind == "trigger"):
            role = "transition's trigger" if kind == "trigger" else "state's behavior"
            self.error(f"'{ref.name}' is a {'trigger' if agent.kind == 'trigger' else 'behavior'}, used as a {role}",
                       ref.span)
            return None
        m.motivations.update(dict.fromkeys(agent.motivations))
        args = []
        seen: set[str] = set()
        for link in params:
            pname = link.name.lstrip("%")
            if not link.name.startswith("%"):
                self.error(f"{ref.name}'s '{link.name}': a state's or transition's settings are %parameters",
                           link.span)
                continue
            if pname not in agent.params:
                self.error(f"{ref.name} has no parameter %{pname}", link.span,
                           did_you_mean(pname, agent.params) or (
                               f"its parameters: {', '.join('%' + p for p in agent.params)}" if agent.params
                               else f"{ref.name} takes none"))
                continue
            if pname in seen:
                self.error(f"%{pname} is set twice for {ref.name}", link.span)
            seen.add(pname)
            value = self.parameter(link, agent.params[pname], f"{ref.name}'s %{pname}")
            if value is not None:
                args.append(f"{pname} = {value}")
        if agent.kind == "schema":
            return f"{ref.name}()"
        if not args:
            return ref.name
        return f"{ref.name}({', '.join(args)})"

    def parameter(self, link: Link, kind: str, what: str) -> str | None:
        """A ``{value}`` written in our language, with the unit of the library parameter it sets."""
        if isinstance(link.value, Pushed):
            self.error(f"{what} is pushed up ({{^}}): that belongs in a library agent's definition, not a mission",
                       link.value.span)
            return None
        if not isinstance(link.value, Init):
            self.error(f"{what} takes a value in {{}}", _value_span(link.value) or link.span)
            return None
        text = link.value.text.strip()
        parts = [t.strip() for t in text.split(",")]
        if kind == "point":
            nums = [_number(t) for t in parts]
            if len(nums) != 2 or None in nums:
                self.error(f"{what} is a point, two numbers (x, y in metres), got {{{text}}}", link.value.span)
                return None
            return f"({parts[0]} m, {parts[1]} m)"
        if kind == "class":
            if len(parts) != 1:
                self.error(f"{what}: several object classes ({text}) have no equivalent: missionctl's object "
                           "percepts take one class", link.value.span)
                return None
            if not _IDENT.match(text) or _is_keyword(text):
                self.error(f"{what}: the object class {{{text}}} cannot be named in a mission of ours (letters, "
                           "digits and _)", link.value.span)
                return None
            return text
        if kind == "bool":
            b = _boolean(text)
            if b is None:
                self.error(f"{what} is true or false, got {{{text}}}", link.value.span)
                return None
            return "true" if b else "false"
        if len(parts) != 1 or _number(text) is None:
            self.error(f"{what} is a number{' in ' + _UNITS[kind] if _UNITS.get(kind) else ''}, got {{{text}}}",
                       link.value.span)
            return None
        unit = _UNITS.get(kind, "")
        return f"{text} {unit}" if unit else text

    def number(self, link: Link, what: str) -> str | None:
        if isinstance(link.value, Init) and _number(link.value.text.strip()) is not None:
            return link.value.text.strip()
        self.error(f"{what} is a number in {{}}", _value_span(link.value) or link.span)
        return None

    def boolean(self, link: Link, what: str) -> bool | None:
        b = _boolean(link.value.text) if isinstance(link.value, Init) else None
        if b is None:
            self.error(f"{what} is {{true}} or {{false}}", _value_span(link.value) or link.span)
        return b

    # -------------------------------------------------------- primitive-level behaviors (COOP...)
    def primitive_behavior(self, ref: Ref, m: _Mission, label: str | None) -> str | None:
        """A behavior cfgedit built from MissionLab's primitives: an assemblage of ours, generated."""
        members = self.members(ref, "1.0", m)
        if members is None:
            return None
        base = _identifier(label or (ref.names[0] if ref.names else ref.name.lower()))
        name, n = base, 1
        while name in m.names:
            n += 1
            name = f"{base}_{n}"
        m.names.add(name)
        lines = [f"// {name}: cfgedit's {ref.name} at line {ref.span.line}, of MissionLab's primitives",
                 f"assemblage {name} {{"] + [f"    {line}" for line in members] + ["}"]
        m.assemblages.append("\n".join(lines))
        return f"{name}()"

    def members(self, ref: Ref, weight: str, m: _Mission) -> list[str] | None:
        """Assemblage members for a primitive (``Noise(12) * 1.0;``), or a COOP's members, weighted."""
        if ref.name == "COOP":
            return self.coop(ref, weight, m)
        spec = PRIMITIVES.get(ref.name)
        if spec is None:
            self.error(f"primitive '{ref.name}' has no equivalent in missionctl", ref.span,
                       did_you_mean(ref.name, [*PRIMITIVES, "COOP"]) or
                       f"primitives with one: {', '.join(sorted([*PRIMITIVES, 'COOP']))}")
            return None
        schema, params, inputs = spec
        args: dict[str, str] = {}
        ok = True
        reach = 0.0
        for item in ref.parms or []:
            if not isinstance(item, Link):
                self.error(f"{ref.name} takes parameters, not {_what(item)}", _span(item))
                ok = False
            elif item.name in params:
                ours, unit = params[item.name]
                value = self.number(item, f"{ref.name}'s {item.name}")
                if value is None:
                    ok = False
                    continue
                args[ours] = f"{value} {unit}".strip()
                reach += float(value) if unit == "m" else 0.0
            elif item.name in inputs:
                ok = self.sensor(item, inputs[item.name], ref, reach) and ok
            else:
                self.error(f"{ref.name} has no parameter '{item.name}' with an equivalent", item.span,
                           did_you_mean(item.name, [*params, *inputs]))
                ok = False
        if not ok:
            return None
        order = [ours for ours, _ in params.values()]
        call = f"{schema}({', '.join(args[o] for o in order if o in args)})" if args or order else f"{schema}()"
        who = f"{ref.names[-1]}: " if ref.names else ""
        return [f"{call} * {weight};  // {who}{ref.name} (line {ref.span.line})"]

    def coop(self, ref: Ref, weight: str, m: _Mission) -> list[str] | None:
        members: dict[str, Link] = {}
        weights: dict[str, Link] = {}
        for item in ref.parms or []:
            if isinstance(item, Link) and item.name == "members" and item.index is not None:
                members[item.index] = item
            elif isinstance(item, Link) and item.name == "weight" and item.index is not None:
                weights[item.index] = item
            else:
                self.error(f"COOP's {_what(item)} has no equivalent (a COOP is its members[] and weight[])",
                           _span(item))
                return None
        out: list[str] = []
        for key, member in members.items():
            w = weights.get(key)
            value = self.number(w, f"COOP's weight[{key}]") if w is not None else "1.0"
            if value is None:
                return None
            inner = self.only(member.value) if isinstance(member.value, (Ref, Group)) else None
            if not isinstance(inner, Ref) or inner.parms is None:
                self.error(f"COOP's members[{key}] is no primitive with an equivalent", member.span)
                return None
            got = self.members(inner, value if weight == "1.0" else f"{weight} * {value}", m)
            if got is None:
                return None
            out += got
        for key, w in weights.items():
            if key not in members:
                self.error(f"COOP's weight[{key}] weighs no member", w.span)
        return out

    def sensor(self, link: Link, kind: str, user: Ref, reach: float) -> bool:
        """A primitive's input bound to one of the robot's own senses (heading, sonar)."""
        if link.value is None:
            return True
        agent = self.only(link.value) if isinstance(link.value, (Ref, Group)) else None
        accepted = SENSORS[kind]
        if not isinstance(agent, Ref) or agent.name not in accepted:
            self.error(f"{user.name}'s {link.name} comes from {_what(agent) if agent else 'a value'}: missionctl's "
                       f"{kind} is the robot's own ({', '.join(accepted)})", link.span)
            return False
        for item in agent.parms or []:
            if isinstance(item, Link) and item.name == "max_sensor_range":
                value = self.number(item, f"{agent.name}'s max_sensor_range")
                if value is not None and float(value) < reach:
                    self.error(f"{agent.name}'s max_sensor_range {value} m is shorter than {user.name}'s reach "
                               f"({reach:g} m): missionctl's avoidance sees what its sonar sees", item.span)
                    return False
            elif isinstance(item, Link) and isinstance(item.value, (Ref, Group)):
                if not self.sensor(item, "heading" if item.name in ("heading", "cur_pos") else kind, agent, reach):
                    return False
            elif isinstance(item, Link) and item.value is not None:
                self.error(f"{agent.name}'s {item.name} has no equivalent", item.span)
                return False
        return True

    # ----------------------------------------------------------------------------- writing
    def write(self, m: _Mission) -> str:
        robot = m.robot
        arch = self.cdl.architecture[0] if self.cdl.architecture else "?"
        lines = [f"// {robot.name}: imported by `missionctl import` from the cfgedit mission {self.cdl.path.name}",
                 f"// (bindArch {arch}; robot {robot.cls}, line {robot.span.line}). The behaviors and triggers are",
                 "// MissionLab's own, by name (behaviors/missionlab.cdl), in its units: metres, seconds, degrees.",
                 "// States are named after cfgedit's descriptions where those are unique; each state and",
                 "// transition keeps cfgedit's names and line as a comment.",
                 f'import "{LIBRARY}";', ""]
        for name in m.motivations:
            lines.append(f"motivation {name} = 0.5;  // MissionLab's motivational vector: its sliders start at 0.5")
        if m.motivations:
            lines.append("")
        for text in m.assemblages:
            lines += [text, ""]
        lines.append(f"mission {_identifier(robot.name)} {{")
        for note in m.notes:
            lines.append(f"    // {note}")
        for setting, value, note in m.settings:
            lines.append(f"    {setting} = {value};  // {note}")
        if m.settings or m.notes:
            lines.append("")
        lines += [f"    {s}" for s in m.states]
        if m.transitions:
            lines.append("")
        lines += [f"    {t}" for t in m.transitions]
        lines.append("}")
        return "\n".join(lines) + "\n"


#: MissionLab's primitives with an equivalent: -> (our schema, {their parameter: (ours, unit)}, {input: sense})
PRIMITIVES: dict[str, tuple[str, dict[str, tuple[str, str]], dict[str, str]]] = {
    "NOISE": ("Noise", {"persistence": ("persistence", "")}, {"robot_heading": "heading"}),
    "AVOID_STATIC_OBSTACLES": ("AvoidStaticObstacles", {"sphere": ("sphere", "m"),
                                                        "safety_margin": ("safety_margin", "m")},
                               {"readings": "sonar"}),
    "AVOID_OBSTACLES": ("AvoidStaticObstacles", {"sphere": ("sphere", "m"), "safety_margin": ("safety_margin", "m")},
                        {"readings": "sonar"}),
    "MOVE_TO_FREE_SPACE": ("MoveToFreeSpace", {"horizon": ("horizon", "m")}, {"readings": "sonar"}),
    "NOOP": ("Stop", {}, {}),
}
#: the robot's own senses a primitive's input may be bound to
SENSORS = {"heading": ("GET_HEADING", "SHAFTENCODERS", "GET_LOCATION"),
           "sonar": ("ULTRASONICS", "DETECT_OBSTACLES", "RAW_ULTRASONICS")}


def _contents(value: Value | None) -> list[Item]:
    if isinstance(value, Group):
        return value.items
    return [value] if isinstance(value, Ref) else []


def _agents_in(ref: Ref) -> Iterator[Ref]:
    """Every Ref called inside ``ref``'s parameters (depth first)."""
    for item in ref.parms or []:
        v = item.value if isinstance(item, Link) else item
        if isinstance(v, Ref):
            yield v
            yield from _agents_in(v)
        elif isinstance(v, Group):
            for x in v.items:
                if isinstance(x, Ref):
                    yield x
                    yield from _agents_in(x)


def _state_names(societies: dict[str, Link]) -> dict[str, str]:
    """Our state names: cfgedit's description when it is a unique name of ours, else the index (``AN_677``)."""
    descs = [s.desc for s in societies.values()]
    out: dict[str, str] = {}
    taken: set[str] = set()
    for index, s in societies.items():
        d = s.desc or ""
        ident = _identifier(d) if d else ""
        if d and descs.count(d) == 1 and ident == d and not _is_keyword(d):
            name = d
        else:
            anon = _identifier(index.lstrip("$"))
            name = f"{ident}_{anon}" if ident and ident != anon else anon
        while name in taken:
            name += "_"
        taken.add(name)
        out[index] = name
    return out


def _is_keyword(name: str) -> bool:
    from missionctl.language.parser import KEYWORDS

    return name in KEYWORDS


def _identifier(name: str) -> str:
    ident = re.sub(r"[^A-Za-z0-9_]", "_", name).strip("_") or "agent"
    ident = ident if _IDENT.match(ident) else f"cdl_{ident}"
    return f"{ident}_" if _is_keyword(ident) else ident


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _boolean(text: str) -> bool | None:
    return {"true": True, "false": False}.get(text.strip().lower())


def _name(item: Item) -> str:
    return item.name if isinstance(item, (Link, Ref)) else ""


def _what(item: object) -> str:
    if isinstance(item, Link):
        return f"'{item.name}'" + (f"[{item.index}]" if item.index else "")
    if isinstance(item, Ref):
        return f"agent '{item.name}'"
    return "a group"


def _span(item: object) -> Span | None:
    return getattr(item, "span", None)


def _value_span(value: Value | None) -> Span | None:
    return getattr(value, "span", None)


def convert(path: Path, text: str) -> tuple[list[Output], list[Diagnostic]]:
    """Each robot of a cfgedit mission as a mission of ours (``<robot>.cdl``), and the warnings."""
    cdl = read_cdl(path, text)
    imp = _Importer(cdl)
    for n, line in enumerate(text.splitlines(), 1):
        if line.startswith("#"):
            imp.warn("a C preprocessor line marker is not used (line numbers are this file's own)",
                     Span(str(path), n, 1))
    robots = imp.robots()
    outputs = [Output(f"{file_stem(r.name)}.cdl", imp.mission(r)) for r in robots]
    imp.unused()
    if imp.errors:
        raise BadInput(sorted(imp.errors, key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0)))
    return outputs, imp.warnings
