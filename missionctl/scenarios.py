"""Scenario files (formats.md, plus the simulator's extensions in docs/simulator.md) -> a ready simulated world.

A scenario says which map and mission, who is in the office and what they
do, which sounds and operator events happen when, and how the robot's
odometry errs. Every mistake is a ``BadInput`` pointing at the offending key
or value (file:line:col, taken from the YAML node tree), with "did you mean"
for misspelt keys, names and places; all of a file's mistakes are reported
together.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import yaml

from missionctl.diagnostics import BadInput, Diagnostic, Span, did_you_mean
from missionctl.resources import scenario_names, scenario_path
from missionctl.robots.sim.odometry import OdometryModel
from missionctl.robots.sim.people import EARSHOT, PERSON_RADIUS, RESPONSE, WALK_SPEED, Person
from missionctl.robots.sim.sounds import CLAP_LENGTH, MAX_LEVEL, Sound
from missionctl.robots.sim.world import (LOCALIZATION_DELAY, LOCALIZATION_MODES, SONAR_PERIOD, ScheduledEvent,
                                         World)
from missionctl.units import parse_clock, parse_quantity

if TYPE_CHECKING:
    from missionctl.deliberative.maps import FloorMap
    from missionctl.robots.base import OperatorInput
    from missionctl.robots.sim.robot import SimRobot

_TOP = ("name", "map", "mission", "seed", "tick", "duration", "clock", "robot", "people", "sounds", "events",
        "localization", "localization_delay")
_ROBOT = ("start", "odometry", "sonar_period")
_ODOMETRY = ("distance_sigma", "heading_sigma_deg", "drift_deg_per_m")
_PERSON = ("name", "at", "route", "speed", "helps", "picks_up", "button", "response", "earshot", "present",
           "listens_for")
_SOUND = ("source", "at", "start", "every", "count", "level", "length")
_EVENT = ("at", "request", "from", "button")
ROBOT_RADIUS = 0.23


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
    raw: dict
    localization_delay: float = LOCALIZATION_DELAY
    sonar_period: float = SONAR_PERIOD


def load_scenario(name_or_path: str) -> Scenario:
    """A shipped scenario by name (``no_helpers``) or a scenario file; BadInput with file:line:col if bad."""
    path = scenario_path(name_or_path)
    if not path.is_file():
        if Path(name_or_path).suffix in (".yaml", ".yml") or "/" in name_or_path:
            raise BadInput.at(f"no scenario file {path}")
        names = scenario_names()
        hint = did_you_mean(name_or_path, names) or (f"shipped scenarios: {', '.join(names)}" if names else None)
        raise BadInput.at(f"no scenario named '{name_or_path}'", hint=hint)
    try:
        text = path.read_text(encoding="utf-8")
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except (OSError, UnicodeDecodeError) as e:
        raise BadInput.at(f"cannot read scenario file {path}: {getattr(e, 'strerror', None) or e}") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        span = Span(str(path), mark.line + 1, mark.column + 1) if mark else None
        raise BadInput.at(f"not valid YAML: {getattr(e, 'problem', None) or e}", span) from None
    if node is None:
        raise BadInput.at("the scenario file is empty", Span(str(path), 1, 1))
    return _Reader(path).scenario(_value(node, str(path)), yaml.safe_load(text))


def build_robot(scenario: Scenario, seed: int | None = None, floor_map: "FloorMap | None" = None, *,
                operator: "OperatorInput | None" = None,
                on_tick: "Callable[[World], None] | None" = None) -> "SimRobot":
    """A simulated Nomad 200 standing at the scenario's start, its world seeded by ``seed`` (default: the file's).

    Pass ``floor_map`` to reuse a map already loaded (batch runs); ``operator`` and
    ``on_tick`` are the SimRobot's (the console's input, a pace).
    """
    from missionctl.deliberative.maps import load_map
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


# -- the YAML value tree, with where each value was written ----------------------------------------

_LOADER = yaml.SafeLoader("")


@dataclass
class _V:
    """A YAML value: a scalar, or dict of key -> (key span, _V), or list of _V; and its span."""

    data: Any
    span: Span


def _value(node: yaml.Node, path: str) -> _V:
    span = Span(path, node.start_mark.line + 1, node.start_mark.column + 1,
                node.end_mark.line + 1, node.end_mark.column + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict[str, tuple[Span, _V]] = {}
        for k, v in node.value:
            kspan = Span(path, k.start_mark.line + 1, k.start_mark.column + 1,
                         k.end_mark.line + 1, k.end_mark.column + 1)
            out[str(k.value)] = (kspan, _value(v, path))
        return _V(out, span)
    if isinstance(node, yaml.SequenceNode):
        return _V([_value(v, path) for v in node.value], span)
    return _V(_LOADER.construct_object(node), span)


def _describe(v: _V) -> str:
    if isinstance(v.data, dict):
        return "a mapping"
    if isinstance(v.data, list):
        return "a list"
    return repr(v.data)


class _Reader:
    """Turns a scenario document into a Scenario, collecting every problem before raising."""

    def __init__(self, path: Path):
        self.path = path
        self.errors: list[Diagnostic] = []
        self.map: "FloorMap | None" = None

    def error(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self.errors.append(Diagnostic(message, span, hint=hint))

    def fields(self, v: _V, what: str, allowed: tuple[str, ...]) -> dict[str, tuple[Span, _V]]:
        if not isinstance(v.data, dict):
            self.error(f"{what} must be a mapping, got {_describe(v)}", v.span)
            return {}
        for key, (kspan, _) in v.data.items():
            if key not in allowed:
                self.error(f"unknown key '{key}' in {what}", kspan,
                           did_you_mean(key, allowed) or f"expected one of: {', '.join(allowed)}")
        return v.data

    def quantity(self, v: _V, what: str, dimension: str, unit: str | None, minimum: float = 0.0,
                 positive: bool = False) -> float | None:
        try:
            if isinstance(v.data, (dict, list)) or v.data is None:
                raise ValueError(f"expected a {dimension}, got {_describe(v)}")
            q = parse_quantity(v.data, dimension, unit)
        except ValueError as e:
            self.error(f"{what}: {e}", v.span)
            return None
        if not math.isfinite(q) or q < minimum or (positive and q <= 0):
            self.error(f"{what} must be {'positive' if positive else f'at least {minimum:g}'}, got {v.data}",
                       v.span)
            return None
        return q

    def boolean(self, v: _V, what: str) -> bool:
        if not isinstance(v.data, bool):
            self.error(f"{what} must be true or false, got {_describe(v)}", v.span)
            return False
        return v.data

    def text(self, v: _V, what: str) -> str | None:
        if not isinstance(v.data, str) or not v.data.strip():
            self.error(f"{what} must be a name, got {_describe(v)}", v.span)
            return None
        return v.data.strip()

    def file(self, v: _V, what: str) -> Path | None:
        name = self.text(v, f"the {what} file")
        if name is None:
            return None
        p = (self.path.parent / name).resolve()
        if not p.is_file():
            self.error(f"the {what} file {name} does not exist (looked for {p})", v.span)
            return None
        return p

    def point(self, v: _V, what: str) -> tuple[float, float] | None:
        """A place of the map or [x, y]."""
        assert self.map is not None
        if isinstance(v.data, str):
            if v.data in self.map.places:
                p = self.map.places[v.data]
                return (p.x, p.y)
            self.error(f"{what}: '{v.data}' is not a place of map '{self.map.name}'", v.span,
                       did_you_mean(v.data, self.map.places))
            return None
        pose = self.numbers(v, what, (2,))
        return None if pose is None else (pose[0], pose[1])

    def numbers(self, v: _V, what: str, sizes: tuple[int, ...]) -> list[float] | None:
        items = v.data if isinstance(v.data, list) else None
        ok = items is not None and len(items) in sizes and all(
            isinstance(i.data, (int, float)) and not isinstance(i.data, bool) and math.isfinite(i.data)
            for i in items)
        if not ok:
            shape = " or ".join({2: "[x, y]", 3: "[x, y, heading_deg]"}[n] for n in sizes)
            self.error(f"{what} must be a place name or {shape}, got {_describe(v)}", v.span)
            return None
        return [float(i.data) for i in items]  # type: ignore[union-attr]

    def solid_distance(self, x: float, y: float) -> float:
        from shapely.geometry import Point

        assert self.map is not None
        return float(self.map.solid.distance(Point(x, y))) if not self.map.solid.is_empty else math.inf

    # -- the document ----------------------------------------------------------------------------

    def scenario(self, doc: _V, raw: Any) -> Scenario:
        from missionctl.deliberative.maps import load_map

        top = self.fields(doc, "the scenario", _TOP)
        if not isinstance(doc.data, dict):
            raise BadInput(self.errors)
        for required in ("map", "mission"):
            if required not in top:
                self.error(f"the scenario has no '{required}'", doc.span)
        map_path = self.file(top["map"][1], "map") if "map" in top else None
        mission_path = self.file(top["mission"][1], "mission") if "mission" in top else None
        if map_path is None:
            raise BadInput(self.errors)
        self.map = load_map(map_path)

        name = self.text(top["name"][1], "name") if "name" in top else self.path.stem
        seed = 0
        if "seed" in top:
            sv = top["seed"][1]
            if isinstance(sv.data, int) and not isinstance(sv.data, bool) and sv.data >= 0:
                seed = sv.data
            else:
                self.error(f"seed must be a whole number >= 0, got {_describe(sv)}", sv.span)
        tick = self.quantity(top["tick"][1], "tick", "duration", "s", positive=True) if "tick" in top else 0.1
        duration = (self.quantity(top["duration"][1], "duration", "duration", "s", positive=True)
                    if "duration" in top else 900.0)
        clock = 9 * 3600.0
        if "clock" in top:
            cv = top["clock"][1]
            try:
                clock = parse_clock(_clock_text(cv.data))
            except ValueError as e:
                self.error(f"clock: {e}", cv.span)
        localization = "none"
        if "localization" in top:
            lv = top["localization"][1]
            if lv.data in LOCALIZATION_MODES:
                localization = lv.data
            else:
                self.error(f"unknown localization {_describe(lv)}", lv.span,
                           did_you_mean(str(lv.data), LOCALIZATION_MODES)
                           or f"expected one of: {', '.join(LOCALIZATION_MODES)}")
        delay = (self.quantity(top["localization_delay"][1], "localization_delay", "duration", "s")
                 if "localization_delay" in top else LOCALIZATION_DELAY)
        start, odometry, sonar_period = self.robot(top["robot"][1] if "robot" in top else None)
        people = self.people(top["people"][1]) if "people" in top else ()
        sounds = self.sounds(top["sounds"][1], {p.name for p in people}) if "sounds" in top else ()
        events = self.events(top["events"][1]) if "events" in top else ()
        if self.errors:
            raise BadInput(sorted(self.errors, key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0)))
        assert mission_path is not None and name is not None and tick and duration and delay is not None
        return Scenario(name=name, path=self.path, map_path=map_path, mission_path=mission_path, seed=seed,
                        tick=tick, duration=duration, clock=clock, start=start, odometry=odometry,
                        people=people, sounds=sounds, events=events, localization=localization,
                        raw=raw if isinstance(raw, dict) else {}, localization_delay=delay,
                        sonar_period=sonar_period)

    def robot(self, v: _V | None) -> tuple[tuple[float, float, float], OdometryModel, float]:
        assert self.map is not None
        f = self.fields(v, "robot", _ROBOT) if v is not None else {}
        start = (0.0, 0.0, 0.0)
        if "start" in f:
            sv = f["start"][1]
            if isinstance(sv.data, str):
                if sv.data in self.map.places:
                    start = self.map.places[sv.data].pose
                else:
                    self.error(f"robot start: '{sv.data}' is not a place of map '{self.map.name}'", sv.span,
                               did_you_mean(sv.data, self.map.places))
            else:
                nums = self.numbers(sv, "robot start", (2, 3))
                if nums is not None:
                    start = (nums[0], nums[1], math.radians(nums[2]) if len(nums) == 3 else 0.0)
            span = sv.span
        elif "home" in self.map.places:
            start = self.map.places["home"].pose
            span = v.span if v is not None else None
        else:
            self.error("the scenario has no robot start and the map has no place 'home'", v.span if v else None)
            span = None
        if not self.errors and self.solid_distance(start[0], start[1]) < ROBOT_RADIUS:
            self.error(f"the robot cannot start at ({start[0]:.2f}, {start[1]:.2f}): it would overlap a wall or "
                       "an obstacle", span)
        odometry = OdometryModel()
        if "odometry" in f:
            of = self.fields(f["odometry"][1], "robot odometry", _ODOMETRY)

            def get(key: str, dim: str, unit: str | None, minimum: float = 0.0) -> float | None:
                return self.quantity(of[key][1], key, dim, unit, minimum) if key in of else None

            sigma = get("distance_sigma", "length", "m")
            heading = get("heading_sigma_deg", "number", None)
            drift = get("drift_deg_per_m", "number", None, minimum=-math.inf)
            odometry = OdometryModel(
                distance_sigma=odometry.distance_sigma if sigma is None else sigma,
                heading_sigma=odometry.heading_sigma if heading is None else math.radians(heading),
                drift=odometry.drift if drift is None else math.radians(drift))
        period = (self.quantity(f["sonar_period"][1], "sonar_period", "duration", "s")
                  if "sonar_period" in f else SONAR_PERIOD)
        return start, odometry, period if period is not None else SONAR_PERIOD

    def people(self, v: _V) -> tuple[Person, ...]:
        if not isinstance(v.data, list):
            self.error(f"people must be a list, got {_describe(v)}", v.span)
            return ()
        out: list[Person] = []
        seen: set[str] = set()
        for i, item in enumerate(v.data):
            what = f"person {i + 1}"
            f = self.fields(item, what, _PERSON)
            if not f:
                continue
            name = self.text(f["name"][1], f"{what}'s name") if "name" in f else None
            if "name" not in f:
                self.error(f"{what} has no 'name'", item.span)
            if name is not None:
                what = f"person '{name}'"
                if name in seen:
                    self.error(f"two people are called '{name}'", f["name"][1].span)
                seen.add(name)
            route: list[tuple[float, float]] = []
            if ("at" in f) == ("route" in f):
                self.error(f"{what} needs exactly one of 'at' (a place) or 'route' (places to walk)", item.span)
            elif "at" in f:
                p = self.point(f["at"][1], f"{what} at")
                route = [p] if p else []
            else:
                rv = f["route"][1]
                if not isinstance(rv.data, list) or len(rv.data) < 2:
                    self.error(f"{what}'s route must be a list of at least two places", rv.span)
                else:
                    pts = [self.point(p, f"{what}'s route") for p in rv.data]
                    route = [p for p in pts if p is not None] if all(pts) else []
                    self.check_route(route, what, rv.span)
            for p in route[:1]:
                if self.solid_distance(*p) < PERSON_RADIUS:
                    self.error(f"{what} would stand inside a wall or an obstacle at ({p[0]:.2f}, {p[1]:.2f})",
                               (f["at"] if "at" in f else f["route"])[1].span)
            opts: dict[str, Any] = {}
            for key, dim, unit, default in (("speed", "speed", "m/s", WALK_SPEED),
                                            ("response", "duration", "s", RESPONSE),
                                            ("earshot", "length", "m", EARSHOT)):
                q = self.quantity(f[key][1], f"{what} {key}", dim, unit, positive=key == "speed") \
                    if key in f else default
                opts[key] = default if q is None else q
            for key in ("helps", "picks_up"):
                opts[key] = self.boolean(f[key][1], f"{what} {key}") if key in f else False
            for key in ("button", "listens_for"):
                opts[key] = self.text(f[key][1], f"{what} {key}") if key in f else None
            present = 1.0
            if "present" in f:
                pq = self.quantity(f["present"][1], f"{what} present", "number", None)
                if pq is not None and pq > 1.0:
                    self.error(f"{what} present is a probability, 0 to 1, got {pq:g}", f["present"][1].span)
                present = 1.0 if pq is None else min(pq, 1.0)
            if name is not None and route:
                out.append(Person(name=name, route=tuple(route), present=present, **opts))
        return tuple(out)

    def check_route(self, route: list[tuple[float, float]], what: str, span: Span) -> None:
        from shapely.geometry import LineString

        assert self.map is not None
        for a, b in zip(route, route[1:] + route[:1]):
            if a != b and LineString([a, b]).intersects(self.map.solid):
                self.error(f"{what} would walk through a wall from ({a[0]:.2f}, {a[1]:.2f}) to "
                           f"({b[0]:.2f}, {b[1]:.2f}): give waypoints (a route is walked in a loop, in straight "
                           "lines)", span)
                return

    def sounds(self, v: _V, people: set[str]) -> tuple[Sound, ...]:
        if not isinstance(v.data, list):
            self.error(f"sounds must be a list, got {_describe(v)}", v.span)
            return ()
        out = []
        for i, item in enumerate(v.data):
            what = f"sound {i + 1}"
            f = self.fields(item, what, _SOUND)
            if not f:
                continue
            source, at = None, None
            if ("source" in f) == ("at" in f):
                self.error(f"{what} needs exactly one of 'source' (a person) or 'at' (a place)", item.span)
            elif "source" in f:
                source = self.text(f["source"][1], f"{what} source")
                if source is not None and source not in people:
                    self.error(f"{what}: no person called '{source}'", f["source"][1].span,
                               did_you_mean(source, people))
            else:
                at = self.point(f["at"][1], f"{what} at")
            start = self.quantity(f["start"][1], f"{what} start", "duration", "s") if "start" in f else 0.0
            every = self.quantity(f["every"][1], f"{what} every", "duration", "s") if "every" in f else 0.0
            length = (self.quantity(f["length"][1], f"{what} length", "duration", "s", positive=True)
                      if "length" in f else CLAP_LENGTH)
            count = 1
            if "count" in f:
                cv = f["count"][1]
                if isinstance(cv.data, int) and not isinstance(cv.data, bool) and cv.data >= 1:
                    count = cv.data
                else:
                    self.error(f"{what} count must be a whole number >= 1, got {_describe(cv)}", cv.span)
            level = None
            if "level" not in f:
                self.error(f"{what} has no 'level' (0..5)", item.span)
            else:
                level = self.quantity(f["level"][1], f"{what} level", "number", None)
                if level is not None and level > MAX_LEVEL:
                    self.error(f"{what} level must be 0..5, got {level:g}", f["level"][1].span)
            if count > 1 and every is not None and length is not None and every < length:
                self.error(f"{what} repeats every {every:g} s but each sound lasts {length:g} s",
                           f["every"][1].span if "every" in f else item.span)
            if None not in (start, every, length, level) and (source is not None or at is not None):
                out.append(Sound(start=start, level=level, every=every, count=count, source=source, at=at,
                                 length=length))  # type: ignore[arg-type]
        return tuple(out)

    def events(self, v: _V) -> tuple[ScheduledEvent, ...]:
        if not isinstance(v.data, list):
            self.error(f"events must be a list, got {_describe(v)}", v.span)
            return ()
        out = []
        for i, item in enumerate(v.data):
            what = f"event {i + 1}"
            f = self.fields(item, what, _EVENT)
            if not f:
                continue
            at = self.quantity(f["at"][1], f"{what} at", "duration", "s") if "at" in f else None
            if "at" not in f:
                self.error(f"{what} has no 'at' (when it happens)", item.span)
            if ("request" in f) == ("button" in f):
                self.error(f"{what} needs exactly one of 'request' or 'button'", item.span)
                continue
            kind = "request" if "request" in f else "button"
            name = self.text(f[kind][1], f"{what} {kind}")
            place = None
            if "from" in f:
                if kind == "button":
                    self.error(f"{what}: 'from' belongs to a request, not a button press", f["from"][0])
                else:
                    place = self.point(f["from"][1], f"{what} from")
            if at is not None and name is not None:
                out.append(ScheduledEvent(at=at, kind=kind, name=name, place=place))
        return tuple(out)


def _clock_text(value: Any) -> str:
    """YAML reads an unquoted 9:00 as the sexagesimal number 540: give it back as the text written."""
    if isinstance(value, int) and not isinstance(value, bool):
        return f"{value // 60}:{value % 60:02d}"
    return str(value)


def override(scenario: Scenario, overrides: str) -> Scenario:
    """A variant of a scenario: ``"localization=map,duration=600"`` changes its top-level settings."""
    changes: dict[str, Any] = {}
    fields = {f.name: f for f in dataclasses.fields(scenario)}
    for item in filter(None, (x.strip() for x in overrides.split(","))):
        key, _, value = item.partition("=")
        if key not in fields or key in ("raw", "path", "name") or not value:
            raise BadInput.at(f"cannot override '{item}': expected KEY=VALUE with KEY one of "
                              f"{', '.join(k for k in fields if k not in ('raw', 'path', 'name'))}",
                              hint=did_you_mean(key, fields))
        current = getattr(scenario, key)
        try:
            changes[key] = type(current)(value) if isinstance(current, (int, float, str)) else value
        except ValueError:
            raise BadInput.at(f"cannot override '{item}': expected a {type(current).__name__}") from None
    return dataclasses.replace(scenario, **changes) if changes else scenario
