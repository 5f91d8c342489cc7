"""Metric floor plans: the map files of formats.md, read and validated.

A map is the world the deliberative subsystem plans in (the paper's section
3.1) and the simulator drives in. Walls are polylines of a thickness, grown
here into polygons with flat caps so that a gap between two wall ends is
exactly the door's opening. Every mistake in a map file is a ``BadInput``
whose diagnostics point at the offending key or value (file:line:col), taken
from the YAML node tree, so a user sees where to fix it.

``load_map`` is the one place that tells map formats apart, by suffix: a
MissionLab overlay (``.ovl``) is read by ``missionctl.missionlab.overlay``
into the same document a map file holds, and validated here the same way.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Iterable, Iterator, NamedTuple

import numpy as np
import shapely
import yaml
from shapely.geometry import LinearRing, LineString, Point, Polygon

from missionctl.diagnostics import BadInput, Diagnostic, Span, did_you_mean
from missionctl.units import UNITS

#: length units a map may be written in
MAP_UNITS = tuple(u for u, (dim, _) in UNITS.items() if dim == "length")
#: how far (m) a door's end points may lie from its room's outline
DOOR_TOLERANCE = 0.05
#: wall thickness when a wall does not give one (m)
DEFAULT_THICKNESS = 0.15
#: the most a circular obstacle's polygon may stand off the true circle (m)
CIRCLE_TOLERANCE = 0.02

_TOP_KEYS = ("name", "units", "site", "scenario", "bounds", "walls", "obstacles", "rooms", "places", "aliases")
_WALL_KEYS = ("points", "thickness")
_OBSTACLE_KEYS = ("polygon", "circle", "radius", "name", "class")
_ROOM_KEYS = ("polygon", "door")
_ALIAS_KEYS = ("place", "room")
#: the suffixes ``load_map`` reads as MissionLab overlays
OVERLAY_SUFFIXES = (".ovl",)


class Spanned(NamedTuple):
    """A value of a map document built in code, with where its source wrote it (an overlay's line)."""

    value: Any
    span: Span | None


@dataclass(frozen=True)
class Place:
    """A named pose of the map; ``heading`` in radians, None when not given."""

    name: str
    x: float
    y: float
    heading: float | None = None

    @property
    def pose(self) -> tuple[float, float, float]:
        """Where a robot started here stands: facing the place's heading, else along x."""
        return (self.x, self.y, self.heading or 0.0)


@dataclass(frozen=True)
class Room:
    """A named region with one door, given by the two end points of its opening."""

    name: str
    polygon: Polygon
    door: tuple[tuple[float, float], tuple[float, float]]


@dataclass(frozen=True)
class MapObject:
    """An obstacle with a class the robot can perceive it by (an overlay OBJECT's colour)."""

    cls: str
    polygon: Polygon
    name: str | None = None

    @property
    def centre(self) -> tuple[float, float]:
        c = self.polygon.centroid
        return (c.x, c.y)


@dataclass(frozen=True)
class Alias:
    """A second name for a place and/or a room of the map (``home`` for an overlay's ``StartPlace``)."""

    name: str
    place: str | None
    room: str | None


@dataclass(eq=False)
class FloorMap:
    """A floor plan in metres. Compared by identity, so planners can be memoised per map.

    ``places`` and ``rooms`` hold the aliases too, under their own names, so
    everything that looks a name up sees them; ``aliases`` says which they are.
    ``area`` is the world's extent when the file gives one (an overlay's
    MISSION-AREA); ``warnings`` are what a conversion left out, as diagnostics.
    """

    name: str
    path: str | None
    walls: list[Polygon]
    obstacles: list[Polygon]
    rooms: dict[str, Room] = field(default_factory=dict)
    places: dict[str, Place] = field(default_factory=dict)
    objects: list[MapObject] = field(default_factory=list)
    aliases: dict[str, Alias] = field(default_factory=dict)
    area: tuple[float, float, float, float] | None = None
    site: str | None = None
    scenario: str | None = None
    warnings: tuple[Diagnostic, ...] = ()
    #: the round obstacles as (x, y, radius): planning and collisions use their polygon (``obstacles``), the
    #: sonar the circle itself (a cylinder reflects back toward a transducer from any side)
    cylinders: tuple[tuple[float, float, float], ...] = ()

    @cached_property
    def solid(self) -> shapely.Geometry:
        """Everything the robot cannot pass through: walls and obstacles, as one geometry."""
        return shapely.union_all(self.walls + self.obstacles)

    @cached_property
    def _segments(self) -> np.ndarray:
        rings = shapely.get_rings(shapely.get_parts(self.solid))
        coords, index = shapely.get_coordinates(rings, return_index=True)
        same_ring = index[:-1] == index[1:]
        segs = np.hstack([coords[:-1][same_ring], coords[1:][same_ring]])
        segs.setflags(write=False)
        return segs

    def segments(self) -> np.ndarray:
        """Every edge of the solid's outline as an (N, 4) array x1, y1, x2, y2 (for sonar and collisions)."""
        return self._segments

    def bounds(self) -> tuple[float, float, float, float]:
        """(minx, miny, maxx, maxy): the map's ``area`` if it has one, else that of the walls and obstacles."""
        if self.area is not None:
            return self.area
        if self.solid.is_empty:
            pts = [(p.x, p.y) for p in self.places.values()] or [(0.0, 0.0)]
            xs, ys = zip(*pts)
            return (min(xs), min(ys), max(xs), max(ys))
        return tuple(float(v) for v in self.solid.bounds)  # type: ignore[return-value]

    def point(self, text_or_name: str) -> tuple[float, float]:
        """A place name or ``"x,y"`` in metres, as a point; BadInput (with did-you-mean) otherwise."""
        text = text_or_name.strip()
        if text in self.places:
            p = self.places[text]
            return (p.x, p.y)
        parts = text.split(",")
        if len(parts) == 2:
            try:
                x, y = float(parts[0]), float(parts[1])
            except ValueError:
                pass
            else:
                if math.isfinite(x) and math.isfinite(y):
                    return (x, y)
        hint = did_you_mean(text, self.places) or (
            f"places of map '{self.name}': {', '.join(sorted(self.places))}" if self.places else None)
        raise BadInput.at(f"'{text}' is neither a place of map '{self.name}' nor a point x,y in metres",
                          hint=hint)


def load_map(path: str | Path) -> FloorMap:
    """Read and validate a map file (YAML, or a MissionLab ``.ovl``); BadInput with file:line:col for every problem."""
    path = Path(path)
    text = read_map_text(path)
    if path.suffix.lower() in OVERLAY_SUFFIXES:
        from missionctl.missionlab.overlay import overlay_map

        return overlay_map(text, str(path))
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        span = Span(str(path), mark.line + 1, mark.column + 1) if mark else None
        problem = getattr(e, "problem", None) or str(e)
        raise BadInput.at(f"not valid YAML: {problem}", span) from None
    if node is None:
        raise BadInput.at("the map file is empty", Span(str(path), 1, 1))
    return _Reader(str(path)).floor_map(_Value.of_node(node, str(path)), default_name=path.stem)


def read_map_text(path: Path) -> str:
    """A map file's text; BadInput naming the shipped maps when it cannot be read."""
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        from missionctl.resources import data_dir

        shipped = sorted(p.stem for p in data_dir("maps").glob("*.yaml"))
        raise BadInput.at(f"cannot read map file {path}: {getattr(e, 'strerror', None) or e}",
                          hint=did_you_mean(path.stem, shipped) or f"shipped maps: {', '.join(shipped)}") from None


def map_from_dict(data: dict[str, Any], name: str = "generated", path: str | None = None,
                  warnings: tuple[Diagnostic, ...] = ()) -> FloorMap:
    """A map from a dict shaped like a map file, with the same validation.

    Generated maps and converted overlays come this way; a value wrapped in
    ``Spanned`` gives its errors that source position.
    """
    fm = _Reader(path).floor_map(_Value.of_data(data), default_name=name)
    fm.warnings = tuple(warnings)
    return fm


def dump_map(doc: dict[str, Any], comments: dict[tuple[str, Any], str] | None = None,
             header: Iterable[str] = ()) -> str:
    """A map document as the text of a map file: one line per wall, room, place; ``# comment`` after each.

    ``comments`` is keyed by (section, index or name), or (key, None) for a
    top-level value. Values may be ``Spanned`` (a converted overlay's).
    """
    comments = comments or {}
    out = [f"# {line}".rstrip() for line in header]

    def note(key: tuple[str, Any]) -> str:
        return f"  # {comments[key]}" if key in comments else ""

    for key, value in doc.items():
        key, value = _plain(key), _plain(value)
        if isinstance(value, dict):
            out.append(f"{key}:")
            out += [f"  {_yaml_key(_plain(k))}: {_flow(v)}{note((key, _plain(k)))}" for k, v in value.items()]
        elif isinstance(value, list) and key in ("walls", "obstacles"):
            out.append(f"{key}:")
            out += [f"  - {_flow(v)}{note((key, i))}" for i, v in enumerate(value)]
        else:
            out.append(f"{key}: {_flow(value)}{note((key, None))}")
    return "\n".join(out) + "\n"


def _plain(v: Any) -> Any:
    return v.value if isinstance(v, Spanned) else v


_YAML_WORDS = {"y", "n", "yes", "no", "on", "off", "true", "false", "null", "~"}


def _yaml_key(name: Any) -> str:
    text = str(name)
    plain = text.replace("_", "a").isalnum() and text[:1].isalpha() and text.lower() not in _YAML_WORDS
    return text if plain else json.dumps(text)


def _flow(v: Any) -> str:
    """A value in YAML flow style (JSON's strings and numbers are YAML's too)."""
    v = _plain(v)
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_yaml_key(_plain(k))}: {_flow(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_flow(x) for x in v) + "]"
    if isinstance(v, str) and v.strip() == v and _yaml_key(v) == v:
        return v
    return json.dumps(v)


# -- the YAML value tree, with where each value was written --------------------------------------

_LOADER = yaml.SafeLoader("")


class _Value:
    """A value of the map document with its span (None for dicts built in Python)."""

    __slots__ = ("data", "span", "fields", "items")

    def __init__(self, data: Any, span: Span | None, fields: dict[str, tuple[Span | None, _Value]] | None = None,
                 items: list[_Value] | None = None):
        self.data = data
        self.span = span
        self.fields = fields  # for mappings: key -> (key span, value)
        self.items = items  # for sequences

    @classmethod
    def of_node(cls, node: yaml.Node, path: str) -> _Value:
        span = Span(path, node.start_mark.line + 1, node.start_mark.column + 1,
                    node.end_mark.line + 1, node.end_mark.column + 1)
        if isinstance(node, yaml.MappingNode):
            fields = {}
            for k, v in node.value:
                key = _LOADER.construct_object(k, deep=True)
                kspan = Span(path, k.start_mark.line + 1, k.start_mark.column + 1,
                             k.end_mark.line + 1, k.end_mark.column + 1)
                fields[str(key)] = (kspan, cls.of_node(v, path))
            return cls(None, span, fields=fields)
        if isinstance(node, yaml.SequenceNode):
            return cls(None, span, items=[cls.of_node(v, path) for v in node.value])
        return cls(_LOADER.construct_object(node, deep=True), span)

    @classmethod
    def of_data(cls, data: Any, span: Span | None = None) -> _Value:
        """Plain data; a ``Spanned`` value (and all inside it) takes its span."""
        if isinstance(data, Spanned):
            return cls.of_data(data.value, data.span)
        if isinstance(data, dict):
            return cls(None, span, fields={str(k.value if isinstance(k, Spanned) else k):
                                           (k.span if isinstance(k, Spanned) else span, cls.of_data(v, span))
                                           for k, v in data.items()})
        if isinstance(data, (list, tuple)):
            return cls(None, span, items=[cls.of_data(v, span) for v in data])
        return cls(data, span)

    def describe(self) -> str:
        if self.fields is not None:
            return "a mapping"
        if self.items is not None:
            return "a list"
        return repr(self.data)


class _Reader:
    """Turns a map document into a FloorMap, collecting every problem before raising."""

    def __init__(self, path: str | None):
        self.path = path
        self.errors: list[Diagnostic] = []
        self.scale = 1.0
        self.unit = "m"
        self.cylinders: list[tuple[float, float, float]] = []  # the circles among the obstacles, as read

    def at(self, x: float, y: float) -> str:
        """A point (m) as the file wrote it, in the file's units."""
        unit = "" if self.unit == "m" else f" {self.unit}"
        return f"({round(x / self.scale, 6):g}, {round(y / self.scale, 6):g}){unit}"

    def error(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self.errors.append(Diagnostic(message, span, hint=hint))

    def check(self) -> None:
        if self.errors:
            raise BadInput(self.errors)

    # -- shapes of values ----------------------------------------------------------------------

    def mapping(self, v: _Value, what: str, keys: tuple[str, ...]) -> dict[str, tuple[Span | None, _Value]] | None:
        if v.fields is None:
            self.error(f"{what} must be a mapping, got {v.describe()}", v.span)
            return None
        for key, (kspan, _) in v.fields.items():
            if key not in keys:
                self.error(f"unknown key '{key}' in {what}", kspan,
                           did_you_mean(key, keys) or f"expected one of: {', '.join(keys)}")
        return v.fields

    def sequence(self, v: _Value, what: str) -> list[_Value] | None:
        if v.items is None:
            self.error(f"{what} must be a list, got {v.describe()}", v.span)
            return None
        return v.items

    def number(self, v: _Value, what: str) -> float | None:
        if isinstance(v.data, bool) or not isinstance(v.data, (int, float)) or not math.isfinite(v.data):
            self.error(f"{what} must be a number, got {v.describe()}", v.span)
            return None
        return float(v.data)

    def length(self, v: _Value, what: str) -> float | None:
        """A positive length, in metres."""
        n = self.number(v, what)
        if n is None:
            return None
        if n <= 0:
            self.error(f"{what} must be positive, got {v.data}", v.span)
            return None
        return n * self.scale

    def xy(self, v: _Value, what: str, allow_heading: bool = False) -> tuple[float, ...] | None:
        items = self.sequence(v, what)
        if items is None:
            return None
        sizes = (2, 3) if allow_heading else (2,)
        if len(items) not in sizes:
            shape = "[x, y] or [x, y, heading_deg]" if allow_heading else "[x, y]"
            self.error(f"{what} must be {shape}, got {len(items)} numbers", v.span)
            return None
        nums = [self.number(item, f"a coordinate of {what}") for item in items]
        if any(n is None for n in nums):
            return None
        return (nums[0] * self.scale, nums[1] * self.scale, *nums[2:])  # type: ignore[operator]

    def points(self, v: _Value, what: str, minimum: int) -> list[tuple[float, float]] | None:
        items = self.sequence(v, what)
        if items is None:
            return None
        pts = [self.xy(item, f"a point of {what}") for item in items]
        if any(p is None for p in pts):
            return None
        if len(pts) < minimum:
            self.error(f"{what} needs at least {minimum} points, got {len(pts)}", v.span)
            return None
        return pts  # type: ignore[return-value]

    def polygon(self, v: _Value, what: str) -> Polygon | None:
        pts = self.points(v, what, 3)
        if pts is None:
            return None
        poly = Polygon(pts)
        if not poly.is_valid or poly.area <= 0:
            reason = shapely.is_valid_reason(poly)
            where = _reason_location(reason, self)
            detail = (f"crosses itself near {where}" if "Self-intersection" in reason
                      else f"is not a simple polygon ({reason})")
            if poly.area <= 0 and poly.is_valid:
                detail = "has no area"
            self.error(f"{what} {detail}", v.span)
            return None
        return shapely.orient_polygons(poly)

    # -- the document ----------------------------------------------------------------------------

    def floor_map(self, doc: _Value, default_name: str) -> FloorMap:
        top = self.mapping(doc, "the map", _TOP_KEYS)
        if top is None:
            self.check()
        assert top is not None
        name = self.text(top["name"][1], "name") if "name" in top else None
        site = self.text(top["site"][1], "site") if "site" in top else None
        scenario = self.text(top["scenario"][1], "scenario") if "scenario" in top else None
        if "units" in top:
            uv = top["units"][1]
            if uv.data in MAP_UNITS:
                self.scale, self.unit = UNITS[uv.data][1], uv.data
            else:
                self.error(f"unknown length unit {uv.describe()}", uv.span,
                           did_you_mean(str(uv.data), MAP_UNITS) or f"units: {', '.join(MAP_UNITS)}")
                self.check()
        area = self.area(top["bounds"][1]) if "bounds" in top else None
        walls = list(self.walls(top["walls"][1])) if "walls" in top else []
        obstacles = list(self.obstacles(top["obstacles"][1])) if "obstacles" in top else []
        rooms = self.rooms(top["rooms"][1]) if "rooms" in top else {}
        places = self.places(top["places"][1]) if "places" in top else {}
        self.check()
        fm = FloorMap(name=name or default_name, path=self.path, walls=[w for w, _ in walls],
                      obstacles=[o.polygon for o, _ in obstacles],
                      rooms={n: r for n, (r, _) in rooms.items()}, places={n: p for n, (p, _) in places.items()},
                      objects=[o for o, _ in obstacles if o.cls], area=area, site=site, scenario=scenario,
                      cylinders=tuple(self.cylinders))
        self.geometry(fm, walls, [(o.polygon, sp) for o, sp in obstacles], rooms, places)
        if "aliases" in top:
            self.aliases(fm, top["aliases"][1])
        self.check()
        return fm

    def text(self, v: _Value, what: str) -> str | None:
        if isinstance(v.data, str) and v.data.strip():
            return v.data
        self.error(f"{what} must be a text, got {v.describe()}", v.span)
        return None

    def area(self, v: _Value) -> tuple[float, float, float, float] | None:
        """``bounds: [minx, miny, maxx, maxy]``: where the world ends (the planner's free space, too)."""
        items = self.sequence(v, "bounds")
        nums = [self.number(i, "a number of bounds") for i in items or []]
        if items is None or None in nums:
            return None
        if len(nums) != 4 or not (nums[0] < nums[2] and nums[1] < nums[3]):  # type: ignore[operator]
            self.error("bounds must be [minx, miny, maxx, maxy] with min < max", v.span)
            return None
        return tuple(n * self.scale for n in nums)  # type: ignore[return-value, operator]

    def aliases(self, fm: FloorMap, v: _Value) -> None:
        """Second names: ``home: StartPlace`` (the place and/or room so called) or ``{place: P1, room: Lab}``."""
        if v.fields is None:
            self.error(f"aliases must be a mapping of new names to places or rooms, got {v.describe()}", v.span)
            return
        for alias, (kspan, item) in v.fields.items():
            targets: dict[str, str | None] = {"place": None, "room": None}
            if isinstance(item.data, str):
                targets = {"place": item.data if item.data in fm.places else None,
                           "room": item.data if item.data in fm.rooms else None}
                if not any(targets.values()):
                    self.error(f"alias '{alias}': '{item.data}' is neither a place nor a room of the map", item.span,
                               did_you_mean(item.data, [*fm.places, *fm.rooms]))
                    continue
            else:
                fields = self.mapping(item, f"alias '{alias}'", _ALIAS_KEYS)
                if not fields:
                    if fields is not None:
                        self.error(f"alias '{alias}' names neither a place nor a room", item.span)
                    continue
                for kind, (_, tv) in fields.items():
                    table: dict[str, Any] = fm.places if kind == "place" else fm.rooms
                    if not isinstance(tv.data, str) or tv.data not in table:
                        self.error(f"alias '{alias}': {tv.describe()} is not a {kind} of the map", tv.span,
                                   did_you_mean(str(tv.data), table))
                    else:
                        targets[kind] = tv.data
            for kind, target in targets.items():
                table = fm.places if kind == "place" else fm.rooms
                if target is None:
                    continue
                if alias in table:
                    self.error(f"alias '{alias}': the map already has a {kind} called '{alias}'", kspan)
                elif kind == "place":
                    fm.places[alias] = dataclasses.replace(fm.places[target], name=alias)
                else:
                    fm.rooms[alias] = dataclasses.replace(fm.rooms[target], name=alias)
            fm.aliases[alias] = Alias(alias, targets["place"], targets["room"])

    def walls(self, v: _Value) -> Iterator[tuple[Polygon, Span | None]]:
        for i, item in enumerate(self.sequence(v, "walls") or []):
            fields = self.mapping(item, f"wall {i + 1}", _WALL_KEYS)
            if fields is None:
                continue
            if "points" not in fields:
                self.error(f"wall {i + 1} has no 'points'", item.span)
                continue
            thickness = DEFAULT_THICKNESS
            if "thickness" in fields:
                thickness = self.length(fields["thickness"][1], "a wall's thickness")
                if thickness is None:
                    continue
            pts = self.points(fields["points"][1], f"wall {i + 1}", 2)
            if pts is None:
                continue
            yield _thicken(pts, thickness), item.span

    def obstacles(self, v: _Value) -> Iterator[tuple[MapObject, Span | None]]:
        """Each obstacle as a MapObject (class "" when it has none)."""
        for i, item in enumerate(self.sequence(v, "obstacles") or []):
            what = f"obstacle {i + 1}"
            fields = self.mapping(item, what, _OBSTACLE_KEYS)
            if fields is None:
                continue
            cls = self.text(fields["class"][1], f"the class of {what}") if "class" in fields else ""
            name = self.text(fields["name"][1], f"the name of {what}") if "name" in fields else None
            poly, circle = None, None
            if "polygon" in fields and "circle" not in fields:
                if "radius" in fields:
                    self.error(f"{what}: 'radius' belongs to a circle, not a polygon", fields["radius"][0])
                    continue
                poly = self.polygon(fields["polygon"][1], what)
            elif "circle" in fields and "polygon" not in fields:
                centre = self.xy(fields["circle"][1], f"the centre of {what}")
                if "radius" not in fields:
                    self.error(f"{what} is a circle without a 'radius'", item.span)
                    continue
                radius = self.length(fields["radius"][1], f"the radius of {what}")
                if centre is not None and radius is not None:
                    poly = _circle(centre[0], centre[1], radius)
                    circle = (centre[0], centre[1], radius)
            else:
                self.error(f"{what} must have exactly one of 'polygon' or 'circle'", item.span)
            if poly is not None and cls is not None:
                if circle is not None:
                    self.cylinders.append(circle)
                yield MapObject(cls, poly, name), item.span

    def rooms(self, v: _Value) -> dict[str, tuple[Room, Span | None]]:
        out: dict[str, tuple[Room, Span | None]] = {}
        if v.fields is None:
            self.error(f"rooms must be a mapping of names to rooms, got {v.describe()}", v.span)
            return out
        for name, (kspan, item) in v.fields.items():
            fields = self.mapping(item, f"room '{name}'", _ROOM_KEYS)
            if fields is None:
                continue
            missing = [k for k in _ROOM_KEYS if k not in fields]
            if missing:
                self.error(f"room '{name}' has no '{missing[0]}'", kspan)
                continue
            poly = self.polygon(fields["polygon"][1], f"the outline of room '{name}'")
            door = self.points(fields["door"][1], f"the door of room '{name}'", 2)
            if door is not None and len(door) != 2:
                self.error(f"the door of room '{name}' must be its opening's two end points", fields["door"][1].span)
                continue
            if poly is None or door is None:
                continue
            out[name] = (Room(name, poly, (door[0], door[1])), fields["door"][1].span)
        return out

    def places(self, v: _Value) -> dict[str, tuple[Place, Span | None]]:
        out: dict[str, tuple[Place, Span | None]] = {}
        if v.fields is None:
            self.error(f"places must be a mapping of names to [x, y] or [x, y, heading_deg], got {v.describe()}",
                       v.span)
            return out
        for name, (_, item) in v.fields.items():
            pose = self.xy(item, f"place '{name}'", allow_heading=True)
            if pose is None:
                continue
            heading = math.radians(pose[2]) if len(pose) == 3 else None
            out[name] = (Place(name, pose[0], pose[1], heading), item.span)
        return out

    def geometry(self, fm: FloorMap, walls: list[tuple[Polygon, Span | None]],
                 obstacles: list[tuple[Polygon, Span | None]], rooms: dict[str, tuple[Room, Span | None]],
                 places: dict[str, tuple[Place, Span | None]]) -> None:
        """Checks that need the whole map: places in walls, doors off their room or walled up."""
        solid = fm.solid
        shapely.prepare(solid)
        for name, (room, span) in rooms.items():
            fault = door_fault(room.polygon, room.door, solid)
            if fault is not None and fault[0] == "off":
                self.error(f"the door of room '{name}' is not on the room's outline: "
                           f"{self.at(*fault[1])} is {fault[2]:.2f} m from it", span)
            elif fault is not None:
                self.error(f"the door of room '{name}' is walled up: there is no opening at {self.at(*fault[1])}",
                           span)
        for name, (place, span) in places.items():
            pt = Point(place.x, place.y)
            if not solid.intersects(pt):
                continue
            what = "a wall" if any(w.intersects(pt) for w, _ in walls) else "an obstacle"
            self.error(f"place '{name}' at {self.at(place.x, place.y)} is inside {what}", span)


def door_fault(outline: Polygon, door: tuple[tuple[float, float], tuple[float, float]],
               solid: shapely.Geometry) -> tuple[str, tuple[float, float], float] | None:
    """Why ``door`` cannot be the door of a room of this outline, or None.

    ``("off", end, distance)``: an end is more than DOOR_TOLERANCE off the
    outline; ``("walled", middle, 0)``: a wall or obstacle fills the opening.
    """
    for end in door:
        d = outline.exterior.distance(Point(end))
        if d > DOOR_TOLERANCE:
            return ("off", end, d)
    mid = ((door[0][0] + door[1][0]) / 2, (door[0][1] + door[1][1]) / 2)
    return ("walled", mid, 0.0) if solid.contains(Point(mid)) else None


def _thicken(points: list[tuple[float, float]], thickness: float) -> Polygon:
    """A wall polyline as a polygon: flat caps at open ends, mitred corners, closed rings stay closed."""
    if len(points) > 3 and points[0] == points[-1]:
        return LinearRing(points).buffer(thickness / 2, cap_style="flat", join_style="mitre")
    return LineString(points).buffer(thickness / 2, cap_style="flat", join_style="mitre")


def _circle(x: float, y: float, radius: float) -> Polygon:
    """A regular polygon around the circle (so it covers it), its corners at most CIRCLE_TOLERANCE outside.

    Few corners matter: each one adds regions to the planner's decomposition.
    """
    sides = max(8, math.ceil(math.pi / math.acos(radius / (radius + CIRCLE_TOLERANCE))))
    r = radius / math.cos(math.pi / sides)
    return Polygon([(x + r * math.cos(2 * math.pi * k / sides), y + r * math.sin(2 * math.pi * k / sides))
                    for k in range(sides)])


def _reason_location(reason: str, reader: _Reader) -> str:
    """The point in shapely's validity reason ("Self-intersection[3 4]"), in the file's units."""
    if "[" in reason and "]" in reason:
        inner = reason[reason.index("[") + 1: reason.index("]")].split()
        try:
            return reader.at(float(inner[0]), float(inner[1]))
        except (ValueError, IndexError):
            pass
    return "an unknown point"
