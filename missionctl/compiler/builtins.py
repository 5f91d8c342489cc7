"""The one table of built-in names: percepts, functions, constants, primitive motor schemas.

The compiler checks calls against it and fills in defaults; the executive
implements exactly these and nothing else (MissionLab's split: primitives in
code, everything combined from them in the language, ``behaviors/standard.cdl``),
and reads from here where each comes from: a percept of this tick's sensing
(``sensed``), one the executive keeps or works out (its ``Context``), a function
(``function``, folded by the compiler where its arguments are constants), a
constant (``value``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from missionctl.compiler.types import ANGLE, BOOL, DURATION, LENGTH, NUMBER, POINT, SPEED, Type
from missionctl.language.ast import Expr, Number

#: type of a parameter that takes a bare name (``button(fax_loaded)``), not looked up
SYMBOL = "symbol"
#: type of a parameter that takes a bare room name (``door(fax_room)``), checked against --map
ROOM = "room"
#: type of a parameter that takes a bare object class (``detected(Purple)``), checked against --map's objects
CLASS = "object class"
#: parameter type of ``abs min max clamp``: any quantity, the same for every argument and the result
SAME = "same quantity"
#: parameter type of ``sin cos``: a number or an angle
TRIG = "number or angle"

ParamType = Type | str
_BARE: tuple[ParamType, ...] = (SYMBOL, ROOM, CLASS)


@dataclass(frozen=True)
class BuiltinParam:
    name: str
    type: ParamType
    default: Expr | None = None
    #: the least value that means anything (lints.py warns of a constant below it), and what it does below
    least: float | None = None
    below: str = ""


@dataclass(frozen=True)
class Builtin:
    """A built-in name. ``params`` is None for a value (``sound_level``), a tuple for a call."""

    name: str
    kind: str  # "percept" | "function" | "constant" | "schema"
    result: Type | None  # None for motor schemas (they give a vector)
    params: tuple[BuiltinParam, ...] | None = None
    doc: str = ""
    variadic: bool = False  # min / max: the last parameter repeats
    sensed: bool = False  # a percept read straight from this tick's sensing (the robot's Percepts record)
    function: Callable[..., float] | None = None  # a function's arithmetic: the compiler's and the executive's
    value: float | None = None  # a constant's value

    @property
    def callable(self) -> bool:
        return self.params is not None

    @property
    def symbolic(self) -> bool:
        """Its first argument is a bare name (``button(fax_loaded)``, ``door(fax_room)``), not a value."""
        return self.params is not None and len(self.params) > 0 and self.params[0].type in _BARE


def _p(name: str, type_: ParamType, default: Expr | None = None, least: float | None = None,
       below: str = "") -> BuiltinParam:
    return BuiltinParam(name, type_, default, least, below)


_NEVER = "it can never hold"
_REACHES_NOTHING = "it pushes from nothing"


def clamp(x: float, lo: float, hi: float) -> float:
    """``x`` within ``lo .. hi``: ``lo`` when below it, else ``hi`` when above it."""
    return lo if x < lo else hi if x > hi else x


_TABLE = (
    # percepts read as values
    Builtin("sound_level", "percept", NUMBER, doc="loudest sound this tick, 0..5, 0 when silent", sensed=True),
    Builtin("sound_bearing", "percept", ANGLE, doc="bearing of that sound, robot frame", sensed=True),
    Builtin("sound_source", "percept", POINT, doc="estimated world position of the last sound heard"),
    Builtin("requester", "percept", POINT, doc="the place given with the last consumed request"),
    Builtin("bumped", "percept", BOOL, doc="a bumper is in contact", sensed=True),
    Builtin("time_in_state", "percept", DURATION, doc="time since the current state was entered"),
    Builtin("moved_distance", "percept", LENGTH,
            doc="how far the robot moved since the current state was entered (MissionLab's MOVED_DISTANCE)"),
    Builtin("t", "percept", DURATION, doc="mission time"),
    Builtin("clock", "percept", DURATION, doc="time of day"),
    Builtin("pi", "constant", NUMBER, doc="3.14159...", value=math.pi),
    # percepts and deliberative queries that take arguments
    Builtin("at_goal", "percept", BOOL, (_p("goal", POINT), _p("tolerance", LENGTH, Number(0.5, "m"), 0.0, _NEVER)),
            doc="believed pose within tolerance of goal"),
    Builtin("distance_to", "percept", LENGTH, (_p("goal", POINT),), doc="believed distance to goal"),
    Builtin("button", "percept", BOOL, (_p("name", SYMBOL),), doc="an operator pressed NAME (consumed when taken)"),
    Builtin("request", "percept", BOOL, (_p("name", SYMBOL),), doc="an operator request NAME is pending"),
    Builtin("person_near", "percept", BOOL, (_p("distance", LENGTH, Number(2, "m"), 0.0, _NEVER),),
            doc="a person is detected within distance"),
    Builtin("no_progress", "percept", BOOL,
            (_p("window", DURATION, Number(30, "s")), _p("distance", LENGTH, Number(0.2, "m"))),
            doc="the planned goal got less than distance closer during the last window"),
    Builtin("detected", "percept", BOOL, (_p("cls", CLASS),),
            doc="an object of class cls is in sight (within the camera's range, not behind a wall)"),
    Builtin("object_count", "percept", NUMBER, (_p("cls", CLASS),),
            doc="how many objects of class cls are in sight (MissionLab's COUNT_OBJECTS)"),
    Builtin("object_distance", "percept", LENGTH, (_p("cls", CLASS),),
            doc="from the robot's centre to the nearest point of the nearest object of class cls in sight; "
                "infinite when none is"),
    Builtin("door", "percept", POINT, (_p("room", ROOM),), doc="the middle of a room's door"),
    Builtin("outside", "percept", POINT, (_p("room", ROOM), _p("offset", LENGTH, Number(1, "m"))),
            doc="the free point offset beyond a room's door, in the adjacent corridor"),
    # functions
    Builtin("sin", "function", NUMBER, (_p("x", TRIG),), function=math.sin),
    Builtin("cos", "function", NUMBER, (_p("x", TRIG),), function=math.cos),
    Builtin("exp", "function", NUMBER, (_p("x", NUMBER),), function=math.exp),
    Builtin("abs", "function", None, (_p("x", SAME),), function=abs),
    Builtin("min", "function", None, (_p("a", SAME), _p("b", SAME)), variadic=True, function=min),
    Builtin("max", "function", None, (_p("a", SAME), _p("b", SAME)), variadic=True, function=max),
    Builtin("clamp", "function", None, (_p("x", SAME), _p("lo", SAME), _p("hi", SAME)), function=clamp),
    # primitive motor schemas (their mathematics: reactive/schemas.py)
    Builtin("MoveToGoal", "schema", None, (_p("goal", POINT),), doc="unit vector toward the goal"),
    Builtin("AvoidStaticObstacles", "schema", None,
            (_p("sphere", LENGTH, Number(1.5, "m"), 0.0, _REACHES_NOTHING),
             _p("safety_margin", LENGTH, Number(0.5, "m"), 0.0, _REACHES_NOTHING)),
            doc="away from sensed obstacles, falling off linearly over sphere; distances from the robot's centre"),
    Builtin("Noise", "schema", None,
            (_p("persistence", NUMBER, Number(10), 1.0, "each direction is held one tick, as with 1"),),
            doc="a random unit direction held for persistence ticks"),
    Builtin("MoveToObject", "schema", None, (_p("cls", CLASS),),
            doc="unit vector toward the nearest point of the nearest object of class cls in sight; zero if none"),
    Builtin("AvoidObjects", "schema", None,
            (_p("cls", CLASS), _p("sphere", LENGTH, Number(1.0, "m"), 0.0, _REACHES_NOTHING),
             _p("safety_margin", LENGTH, Number(0.5, "m"), 0.0, _REACHES_NOTHING)),
            doc="AvoidStaticObstacles' repulsion from the objects of class cls in sight (their nearest points)"),
    Builtin("MoveToFreeSpace", "schema", None, (_p("horizon", LENGTH, Number(2.0, "m"), 0.0, "every sector is open"),),
            doc="toward the open 30 deg sector nearest the heading (no obstacle within horizon); weaker the "
                "further it turns, zero if all are closed"),
    Builtin("Stop", "schema", None, (), doc="no motion"),
    Builtin("Localize", "schema", None, (),
            doc="no motion; entering a state whose behavior contains it asks the robot to localize"),
    Builtin("SetPose", "schema", None, (_p("location", POINT), _p("heading", ANGLE, Number(0, "deg"))),
            doc="no motion; entering a state whose behavior contains it makes the believed pose this one "
                "(MissionLab's SETXYTHETA)"),
)

BUILTINS: dict[str, Builtin] = {b.name: b for b in _TABLE}


def hides_a_place(name: str) -> bool:
    """Whether a bare ``name`` in a mission is a built-in value (``pi``, ``t``, ``requester``) rather than the
    map's place of that name: a built-in that takes arguments (``door``) is only ever called, so it hides none."""
    b = BUILTINS.get(name)
    return b is not None and not b.callable
SCHEMAS: dict[str, Builtin] = {b.name: b for b in _TABLE if b.kind == "schema"}
#: the functions' arithmetic, by name
FUNCTIONS: dict[str, Callable[..., float]] = {b.name: b.function for b in _TABLE if b.function is not None}
#: the constants' values, by name
CONSTANTS: dict[str, float] = {b.name: b.value for b in _TABLE if b.value is not None}


@dataclass(frozen=True)
class Setting:
    """A drive setting a mission may give (``max_speed = 0.2 m/s;``); the executive's drive applies it."""

    name: str
    type: Type
    doc: str


#: the drive settings of a mission, MissionLab's DRIVE actuator's (base_vel, max_vel, cautious_vel)
SETTINGS: dict[str, Setting] = {s.name: s for s in (
    Setting("base_speed", SPEED, "the speed a unit motor vector is driven at (MissionLab's base_vel)"),
    Setting("max_speed", SPEED, "the top speed: faster vectors are clipped to it (max_vel)"),
    Setting("cautious_speed", SPEED, "the top speed while inside an avoidance's safety margin (cautious_vel with "
                                     "cautious_mode); absent: max_speed there too"),
)}
