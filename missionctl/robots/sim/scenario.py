"""Scenario files (docs/formats.md) -> a ready simulated world.

A scenario says which map and mission, who is in the office and what they
do, which sounds and operator events happen when, and how the robot's
odometry errs. It is read by the one document reader (``missionctl.yamldoc``)
and checked against ``ScenarioDocument``: quantities as written (``10 min``,
``1.0 m/s``) in SI, within the limits of docs/formats.md, places resolved
against the scenario's map, and every start, person and route in the map's
free space. Every mistake is a ``BadInput`` at the key or value at fault
(file:line:col), with "did you mean" for misspelt keys, names and places.
Overrides (``batch --compare duration=10 min``) are set into the document
before it is checked, so they obey the same rules.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, PlainValidator, ValidationInfo, model_validator

from missionctl.diagnostics import BadInput, Span, did_you_mean
from missionctl.fields import Choice, Flag, Number, Quantity, Text, Whole, is_number
from missionctl.platform import RADIUS
from missionctl.poses import Pose, PoseError, checked_pose, parse_pose, xy_text
from missionctl.resources import map_names, map_path, scenario_names, scenario_path
from missionctl.robots.sim.odometry import OdometryModel
from missionctl.robots.sim.people import EARSHOT, PERSON_RADIUS, RESPONSE, WALK_SPEED, Person
from missionctl.robots.sim.sounds import CLAP_LENGTH, MAX_LEVEL, Sound
from missionctl.robots.sim.world import LOCALIZATION_DELAY, LOCALIZATION_MODES, SONAR_PERIOD, ScheduledEvent, World
from missionctl.units import parse_clock
from missionctl.yamldoc import Invalid, Nouns, describe, read_file, validate

if TYPE_CHECKING:
    from missionctl.deliberative.floormap import FloorMap
    from missionctl.robots.base import OperatorInput
    from missionctl.robots.sim.robot import SimRobot


# The limits (docs/formats.md, "Limits"): a run must end, and soon enough to be worth waiting for.
#: the longest run: a simulated day
MAX_DURATION = 24 * 3600.0
#: the shortest and longest tick: below 1 ms nothing the robot does changes, above 1 s the controllers are blind
MIN_TICK, MAX_TICK = 0.001, 1.0
#: the most ticks in a run (duration / tick): about 90 s of computing at 11,000 ticks/s (bench/sim_speed.py); a day
#: at the default 0.1 s tick is 864,000
MAX_TICKS = 1_000_000
#: a sonar period is 0 (every tick) or at least this: at most 1000 firings in a 1 s tick
MIN_SONAR_PERIOD = 0.001
#: the fastest a person walks (m/s), and the farthest one hears (m)
MAX_WALK_SPEED, MAX_EARSHOT = 10.0, 100.0
#: the most occurrences of a sound
MAX_COUNT = 1_000_000


@dataclass(frozen=True)
class Scenario:
    """A parsed, validated scenario; places resolved against its map, everything in SI units."""

    name: str
    path: Path
    map_path: Path
    mission_path: Path
    seed: int
    tick: float
    duration: float
    clock: float  # seconds since midnight at t = 0
    start: tuple[float, float, float]  # x, y, heading (rad)
    odometry: OdometryModel
    people: tuple[Person, ...]
    sounds: tuple[Sound, ...]
    events: tuple[ScheduledEvent, ...]
    localization: str  # none | operator | map (the sonar particle filter: robots/localization.py)
    localization_delay: float = LOCALIZATION_DELAY
    sonar_period: float = SONAR_PERIOD
    #: the outcomes that count as success in a batch, each with where it is written (None: the outcomes the
    #: mission names; checked against the mission by ``batch.success_of``, docs/trials.md)
    success: tuple[tuple[str, Span | None], ...] | None = None
    #: the requests and buttons its events and people make, (kind, name, where it is written): checked against
    #: the mission's by ``app.prepare``, as ``success`` is by batch
    operator_names: tuple[tuple[str, str, Span | None], ...] = ()


#: how a scenario's messages name its parts
NOUNS = Nouns({
    (): "the scenario",
    ("robot",): "robot",
    ("robot", "start"): "robot start",
    ("robot", "odometry"): "robot odometry",
    ("robot", "odometry", str): "{key}",
    ("robot", "sonar_period"): "sonar_period",
    ("people", int): ("person '{name}'", "person {n}"),
    ("people", int, "route"): ("the route of person '{name}'", "the route of person {n}"),
    ("people", int, "route", int): ("the route of person '{name}'", "the route of person {n}"),
    ("people", int, "name"): "person {n}'s name",
    ("sounds", int): "sound {n}",
    ("events", int): "event {n}",
})


def load_scenario(name_or_path: str, overrides: str = "") -> Scenario:
    """A shipped scenario by name (``no_helpers``) or a scenario file, ``overrides`` set into it
    (``"localization=map,duration=10 min"``, docs/formats.md); BadInput with file:line:col if bad."""
    from missionctl.deliberative.loaders import load_map

    path = scenario_path(name_or_path)
    if not os.path.isfile(path):
        if Path(name_or_path).suffix in (".yaml", ".yml") or "/" in name_or_path or len(name_or_path) > 200:
            raise BadInput.at(f"no scenario file {_cut(str(path))}")
        names = scenario_names()
        hint = did_you_mean(name_or_path, names) or (f"shipped scenarios: {', '.join(names)}" if names else None)
        raise BadInput.at(f"no scenario named '{name_or_path}'", hint=hint)
    doc = read_file(path, "scenario")
    if overrides:
        doc.override(overrides)
    if doc.data is None:
        raise BadInput.at("the scenario file is empty", Span(str(path), 1, 1))
    floor_map = None
    try:  # the map first: places and free space are the map's
        map_file = _map_file(doc.get(("map",)), path.parent)
    except Invalid:
        map_file = None  # the validation says why
    if map_file is not None:
        floor_map = load_map(map_file)
    people = doc.get(("people",)) if isinstance(doc.get(("people",)), list) else []
    names = [p["name"] for p in people if isinstance(p, dict) and isinstance(p.get("name"), str)]
    model = validate(ScenarioDocument, doc, NOUNS, context={"base": path.parent, "map": floor_map, "people": names})
    assert floor_map is not None
    r = model.robot
    start = r.start if r.start is not None else floor_map.places["home"].pose
    return Scenario(
        name=model.name or path.stem, path=path, map_path=model.map, mission_path=model.mission, seed=model.seed,
        tick=model.tick, duration=model.duration, clock=model.clock, start=start,
        odometry=OdometryModel(distance_sigma=r.odometry.distance_sigma,
                               heading_sigma=math.radians(r.odometry.heading_sigma_deg),
                               drift=math.radians(r.odometry.drift_deg_per_m)),
        people=tuple(Person(name=p.name, route=p.route or (p.at,), speed=p.speed, helps=p.helps,  # type: ignore
                            picks_up=p.picks_up, button=p.button, response=p.response, earshot=p.earshot,
                            present=p.present, listens_for=p.listens_for) for p in model.people),
        sounds=tuple(Sound(start=s.start, level=s.level, every=s.every, count=s.count, source=s.source, at=s.at,
                           length=s.length) for s in model.sounds),
        events=tuple(ScheduledEvent(at=e.at, kind="request" if e.request else "button",
                                    name=e.request or e.button or "", place=e.from_) for e in model.events),
        localization=model.localization, localization_delay=model.localization_delay, sonar_period=r.sonar_period,
        success=None if model.success is None else tuple(
            (name, doc.span(("success", i))) for i, name in enumerate(model.success)),
        operator_names=(*((("request", e.request, doc.span(("events", i, "request"))) if e.request else
                            ("button", e.button or "", doc.span(("events", i, "button"))))
                          for i, e in enumerate(model.events)),
                        *(("button", p.button, doc.span(("people", i, "button")))
                          for i, p in enumerate(model.people) if p.button)))


def _cut(text: str, most: int = 120) -> str:
    return text if len(text) <= most else text[:most] + "..."


def build_robot(scenario: Scenario, seed: int | None = None, floor_map: FloorMap | None = None, *,
                operator: OperatorInput | None = None,
                on_tick: Callable[[World], None] | None = None) -> SimRobot:
    """A simulated Nomad 200 standing at the scenario's start, its world seeded by ``seed`` (default: the file's).

    Pass ``floor_map`` to reuse a map already loaded (batch runs); ``operator`` and
    ``on_tick`` are the SimRobot's (the console's input, a pace).
    """
    from missionctl.deliberative.loaders import load_map
    from missionctl.robots.sim.robot import SimRobot

    fm = floor_map if floor_map is not None else load_map(scenario.map_path)
    try:
        world = World(fm, scenario.start, seed=scenario.seed if seed is None else seed, odometry=scenario.odometry,
                      people=scenario.people, sounds=scenario.sounds, events=scenario.events,
                      localization=scenario.localization, localization_delay=scenario.localization_delay,
                      sonar_period=scenario.sonar_period)
    except ValueError as e:  # a start on a person, a mode set by hand: still the scenario's fault
        raise BadInput.at(f"scenario '{scenario.name}' cannot be simulated: {e}", Span(str(scenario.path), 1, 1)) \
            from None
    return SimRobot(world, tick=scenario.tick, clock=scenario.clock, operator=operator, on_tick=on_tick)



# -- the model of a scenario file -------------------------------------------------------------------------------


def _map(info: ValidationInfo) -> FloorMap | None:
    return (info.context or {}).get("map")


def _map_file(value: Any, base: Path) -> Path:
    """``map:``: a map file (relative to the scenario) or a shipped map's name (``office``), as ``--map`` takes."""
    if not isinstance(value, str) or not value.strip():
        raise Invalid(f"{{what}} must be a map file or a shipped map's name, got {describe(value)}")
    p = map_path(value.strip(), base)
    if os.path.isdir(p):
        raise Invalid(f"the map file {_cut(value)} is a folder, not a file")
    if not os.path.isfile(p):
        raise Invalid(f"the map file {_cut(value)} does not exist (looked for {_cut(str(p.resolve()))})",
                      did_you_mean(value, map_names()) or f"shipped maps: {', '.join(map_names())}")
    return p.resolve()


def _mission_file(value: Any, info: ValidationInfo) -> Path:
    if not isinstance(value, str) or not value.strip():
        raise Invalid(f"{{what}} must be a mission file, got {describe(value)}")
    base: Path = (info.context or {}).get("base", Path("."))
    p = base / value.strip()
    if os.path.isdir(p):
        raise Invalid(f"the mission file {_cut(value)} is a folder, not a file")
    if not os.path.isfile(p):
        raise Invalid(f"the mission file {_cut(value)} does not exist (looked for {_cut(str(p.resolve()))})")
    return p.resolve()


def _numbers(value: Any, sizes: tuple[int, ...]) -> list[float]:
    ok = isinstance(value, (list, tuple)) and len(value) in sizes and all(
        is_number(v) and math.isfinite(v) for v in value)
    if not ok:
        shape = " or ".join({2: "[x, y]", 3: "[x, y, heading_deg]"}[n] for n in sizes)
        raise Invalid(f"{{what}} must be a place name or {shape}, got {describe(value)}")
    return [float(v) for v in value]


def _pose(value: Any, info: ValidationInfo, sizes: tuple[int, ...]) -> Pose | None:
    """A place of the map or ``x,y[,heading_deg]`` as text (``poses.parse_pose``), or a list of ``sizes`` numbers;
    None when the map could not be read (its errors say why)."""
    if isinstance(value, str):
        fm = _map(info)
        if fm is None:
            return None
        try:
            return parse_pose(value, fm.places, fm.name)
        except PoseError as e:
            raise Invalid(f"{{what}}: {e.message}", e.hint) from None
    nums = _numbers(value, sizes)
    try:
        return checked_pose(nums[0], nums[1], nums[2] if len(nums) == 3 else 0.0, describe(value))
    except PoseError as e:
        raise Invalid(f"{{what}}: {e.message}") from None


def _point(value: Any, info: ValidationInfo) -> tuple[float, float]:
    """A place of the map, "x,y" or [x, y] (m)."""
    pose = _pose(value, info, (2,))
    return (0.0, 0.0) if pose is None else (pose[0], pose[1])


def _start(value: Any, info: ValidationInfo) -> tuple[float, float, float]:
    """A place of the map (its heading, else facing +x), "x,y[,heading_deg]", [x, y] or [x, y, heading_deg]."""
    pose = _pose(value, info, (2, 3))
    return (0.0, 0.0, 0.0) if pose is None else pose


def _route(value: Any, info: ValidationInfo) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, (list, tuple)) or len(value) < 2:
        raise Invalid("{what} must be a list of at least two places")
    out = []
    for i, v in enumerate(value):
        try:
            out.append(_point(v, info))
        except Invalid as e:
            raise Invalid(e.message, e.hint, at=(i,)) from None
    return tuple(out)


def _outcomes(value: Any) -> tuple[str, ...]:
    """``success:``: a list of distinct outcome names (which the mission has is for ``batch`` to say)."""
    if not isinstance(value, (list, tuple)) or not value:
        raise Invalid(f"{{what}} must be a list of outcome names, such as [delivered, returned_home], got "
                      f"{describe(value)}")
    seen: list[str] = []
    for i, v in enumerate(value):
        if not isinstance(v, str) or not v.strip():
            raise Invalid(f"{{what}} must list outcome names, got {describe(v)}", at=(i,))
        if v.strip() in seen:
            raise Invalid(f"{{what}}: '{v.strip()}' is listed twice", at=(i,))
        seen.append(v.strip())
    return tuple(seen)


def _clock(value: Any) -> float:
    try:
        return parse_clock(value if isinstance(value, str) else describe(value))
    except ValueError as e:
        raise Invalid(f"{{what}}: {e}") from None


def _inside(p: tuple[float, float] | None, info: ValidationInfo, key: str, to: str, free: bool = False) -> None:
    """Invalid at ``key`` when the point is outside the map (or, ``free``, inside a wall or obstacle)."""
    fm = _map(info)
    if p is None or fm is None:
        return
    why = fm.obstruction(p[0], p[1], 0.0) if free else fm.outside(p[0], p[1])
    if why is not None:
        raise Invalid(f"{{what}}: {xy_text(p)} cannot {to}: {why}", at=(key,))


Point = Annotated[tuple[float, float], PlainValidator(_point)]
Duration = Quantity("duration", "s", ge=0, le=MAX_DURATION)


class _Part(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class OdometryPart(_Part):
    """Encoder error per metre travelled (docs/simulator.md, "Odometry")."""

    distance_sigma: Annotated[float, Quantity("length", "m", ge=0, le=1)] = OdometryModel.distance_sigma
    heading_sigma_deg: Annotated[float, Number(ge=0, le=90)] = 0.5
    drift_deg_per_m: Annotated[float, Number(ge=-90, le=90)] = 0.0


class RobotPart(_Part):
    """Where the robot starts (default: the map's ``home``), its odometry and its sonar's period."""

    start: Annotated[tuple[float, float, float], PlainValidator(_start)] | None = None
    odometry: OdometryPart = OdometryPart()
    sonar_period: Annotated[float, Quantity("duration", "s", ge=0, le=60)] = SONAR_PERIOD

    @model_validator(mode="after")
    def _stands_free(self, info: ValidationInfo) -> RobotPart:
        if 0 < self.sonar_period < MIN_SONAR_PERIOD:
            raise Invalid(f"sonar_period must be 0 (every tick) or at least {MIN_SONAR_PERIOD * 1000:g} ms, got "
                          f"{self.sonar_period:g} s", at=("sonar_period",))
        fm = _map(info)
        if fm is None:
            return self
        start = self.start
        if start is None:
            if "home" not in fm.places:
                return self  # the scenario says so, at its map (ScenarioDocument)
            start = fm.places["home"].pose
        why = fm.obstruction(start[0], start[1], RADIUS)
        if why is not None:
            raise Invalid(f"the robot cannot start at {xy_text(start)}: {why}", at=("start",))
        return self


class PersonPart(_Part):
    """One person (docs/simulator.md, "People"): where they stand or walk, and how they answer."""

    name: Text
    at: Point | None = None
    route: Annotated[tuple[tuple[float, float], ...], PlainValidator(_route)] | None = None
    speed: Annotated[float, Quantity("speed", "m/s", gt=0, le=MAX_WALK_SPEED)] = WALK_SPEED
    helps: Flag = False
    picks_up: Flag = False
    button: Text | None = None
    response: Annotated[float, Duration] = RESPONSE
    earshot: Annotated[float, Quantity("length", "m", ge=0, le=MAX_EARSHOT)] = EARSHOT
    present: Annotated[float, Number(ge=0, le=1, why=" (a probability)")] = 1.0
    listens_for: Text | None = None

    @model_validator(mode="after")
    def _stands_free(self, info: ValidationInfo) -> PersonPart:
        from shapely.geometry import LineString

        if (self.at is None) == (self.route is None):
            raise Invalid("{what} needs exactly one of 'at' (a place) or 'route' (places to walk)")
        fm = _map(info)
        if fm is None:
            return self
        key = "at" if self.at is not None else "route"
        points = (self.at,) if self.at is not None else self.route
        for i, p in enumerate(points):  # type: ignore[arg-type]
            why = fm.obstruction(p[0], p[1], PERSON_RADIUS)
            if why is not None:
                raise Invalid(f"{{what}} cannot stand at {xy_text(p)}: {why}",
                              at=(key,) if key == "at" else (key, i))
        if self.route is not None:
            for a, b in zip(self.route, self.route[1:] + self.route[:1]):
                if a != b and LineString([a, b]).intersects(fm.solid):
                    raise Invalid(f"{{what}} would walk through a wall from {xy_text(a)} to "
                                  f"{xy_text(b)}: give waypoints (a route is walked in a loop, in "
                                  "straight lines)", at=("route",))
        return self


class SoundPart(_Part):
    """A sound (docs/simulator.md, "Sounds"): ``count`` occurrences ``every`` so often from ``start``."""

    source: Text | None = None
    at: Point | None = None
    start: Annotated[float, Duration] = 0.0
    every: Annotated[float, Duration] = 0.0
    count: Annotated[int, Whole(ge=1, le=MAX_COUNT)] = 1
    level: Annotated[float, Number(ge=0, le=MAX_LEVEL, why=" (0..5)")]
    length: Annotated[float, Quantity("duration", "s", gt=0, le=3600)] = CLAP_LENGTH

    @model_validator(mode="after")
    def _one_source(self, info: ValidationInfo) -> SoundPart:
        if (self.source is None) == (self.at is None):
            raise Invalid("{what} needs exactly one of 'source' (a person) or 'at' (a place)")
        people = (info.context or {}).get("people", ())
        if self.source is not None and self.source not in people:
            raise Invalid(f"{{what}}: no person called '{self.source}'", did_you_mean(self.source, people),
                          at=("source",))
        _inside(self.at, info, "at", "be heard")
        if self.count > 1 and self.every < self.length:
            raise Invalid(f"{{what}} repeats every {self.every:g} s but each sound lasts {self.length:g} s",
                          at=("every",))
        return self


class EventPart(_Part):
    """An operator event at a mission time: a request (from a place) or a button press."""

    at: Annotated[float, Duration]
    request: Text | None = None
    from_: Point | None = Field(None, alias="from")
    button: Text | None = None

    @model_validator(mode="after")
    def _one_kind(self, info: ValidationInfo) -> EventPart:
        if (self.request is None) == (self.button is None):
            raise Invalid("{what} needs exactly one of 'request' or 'button'")
        if self.button is not None and self.from_ is not None:
            raise Invalid("{what}: 'from' belongs to a request, not a button press", at=("from",), key=True)
        _inside(self.from_, info, "from", "be reached", free=True)
        return self


class ScenarioDocument(_Part):
    """A scenario file's keys (docs/formats.md)."""

    name: Text | None = None
    map: Annotated[Path, PlainValidator(lambda v, info: _map_file(v, (info.context or {}).get("base", Path("."))))]
    mission: Annotated[Path, PlainValidator(_mission_file)]
    seed: Annotated[int, Whole(ge=0, le=2**63 - 1)] = 0
    tick: Annotated[float, Quantity("duration", "s", ge=MIN_TICK, le=MAX_TICK)] = 0.1
    duration: Annotated[float, Quantity("duration", "s", gt=0, le=MAX_DURATION)] = 900.0
    clock: Annotated[float, PlainValidator(_clock)] = 9 * 3600.0
    robot: RobotPart = Field(default_factory=dict, validate_default=True)
    people: list[PersonPart] = []
    sounds: list[SoundPart] = []
    events: list[EventPart] = []
    localization: Annotated[str, Choice(LOCALIZATION_MODES, "localization")] = "none"
    localization_delay: Annotated[float, Duration] = LOCALIZATION_DELAY
    success: Annotated[tuple[str, ...], PlainValidator(_outcomes)] | None = None

    @model_validator(mode="after")
    def _consistent(self, info: ValidationInfo) -> ScenarioDocument:
        timing = ("tick",) if "tick" in self.model_fields_set else ("duration",)  # where the file says it
        if self.tick > self.duration:
            raise Invalid(f"tick {self.tick:g} s is longer than the duration, {self.duration:g} s", at=timing)
        ticks = self.duration / self.tick
        if ticks > MAX_TICKS:
            raise Invalid(f"a tick of {self.tick:g} s for {self.duration:g} s makes {ticks:,.0f} ticks: a run has at "
                          f"most {MAX_TICKS:,} (a longer tick, or a shorter duration)", at=timing)
        names: dict[str, int] = {}
        for i, p in enumerate(self.people):
            if p.name in names:
                raise Invalid(f"two people are called '{p.name}'", at=("people", i, "name"))
            names[p.name] = i
        fm = _map(info)
        if fm is None:
            return self
        start = self.robot.start or (fm.places["home"].pose if "home" in fm.places else None)
        if start is None:
            raise Invalid(f"the scenario has no robot start and map '{fm.name}' has no place 'home'", at=("map",),
                          hint="give the robot's start: robot: {start: PLACE or [x, y, heading_deg]}")
        for i, p in enumerate(self.people):  # where each one first stands, clear of the robot at its start
            first, key = (p.at, "at") if p.at is not None else (p.route[0] if p.route else None, "route")
            if first is not None and math.dist(first, start[:2]) < RADIUS + PERSON_RADIUS:
                raise Invalid(f"person '{p.name}' at {xy_text(first)} stands on the robot's start {xy_text(start)}: "
                              f"their centres need {RADIUS + PERSON_RADIUS:g} m between them",
                              at=("people", i, key) if key == "at" else ("people", i, key, 0))
        return self
