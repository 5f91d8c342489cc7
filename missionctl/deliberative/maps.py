"""Map files (docs/formats.md): YAML floor plans, read and validated into a ``FloorMap``.

A map file is read by the one document reader (``missionctl.yamldoc``: safe
YAML, every value's position) and checked against ``MapDocument``, the typed
model of its keys: lengths in the file's ``units``, every coordinate finite
and within ``MAX_EXTENT``, sizes within ``MAX_SIZE``, so nothing reaches the
geometry that GEOS cannot compute with. The checks that need the whole map
(doors along their room's outline and open from end to end, places inside the
map and in free space, aliases) come after, on the ``FloorMap`` itself. Every
mistake is a ``BadInput`` pointing at the key or value at fault
(file:line:col), with the file's own units.

``load_map`` is the one place that tells map formats apart, by suffix: a
MissionLab overlay (``.ovl``) is read by ``missionctl.deliberative.overlay``
into the same document a map file holds (``map_from_dict``), and validated
here the same way.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Iterable, Iterator
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, PlainValidator, ValidationInfo, model_validator

from missionctl.deliberative.floormap import (
    Alias,
    FloorMap,
    MapObject,
    Place,
    Room,
    circle_polygon,
    door_fault,
    wall_polygon,
)
from missionctl.diagnostics import BadInput, Diagnostic, did_you_mean
from missionctl.fields import Choice, MapLength, Text, in_range, is_number
from missionctl.units import UNITS
from missionctl.yamldoc import Document, Invalid, Nouns, Spanned, describe, validate

#: length units a map may be written in
MAP_UNITS = tuple(u for u, (dim, _) in UNITS.items() if dim == "length")
#: wall thickness when a wall does not give one (m)
DEFAULT_THICKNESS = 0.15

#: how a map's messages name its parts
NOUNS = Nouns({
    (): "the map",
    ("walls", int): "wall {n}",
    ("walls", int, "points"): "wall {n}",
    ("walls", int, "points", int): "a point of wall {n}",
    ("walls", int, "thickness"): "the thickness of wall {n}",
    ("obstacles", int): "obstacle {n}",
    ("obstacles", int, "polygon"): "obstacle {n}",
    ("obstacles", int, "polygon", int): "a point of obstacle {n}",
    ("obstacles", int, "circle"): "the centre of obstacle {n}",
    ("obstacles", int, "radius"): "the radius of obstacle {n}",
    ("obstacles", int, "class"): "the class of obstacle {n}",
    ("obstacles", int, "name"): "the name of obstacle {n}",
    ("rooms", str): "room '{key}'",
    ("rooms", str, "polygon"): "the outline of room '{key}'",
    ("rooms", str, "polygon", int): "a point of the outline of room '{key}'",
    ("rooms", str, "door"): "the door of room '{key}'",
    ("rooms", str, "door", int): "a point of the door of room '{key}'",
    ("places", str): "place '{key}'",
    ("aliases", str): "alias '{key}'",
}, shapes={
    ("rooms",): "a mapping of names to rooms",
    ("places",): "a mapping of names to [x, y] or [x, y, heading_deg]",
    ("aliases",): "a mapping of new names to places or rooms",
})


def map_from_dict(data: dict[str, Any], name: str = "generated", path: str | None = None,
                  warnings: tuple[Diagnostic, ...] = ()) -> FloorMap:
    """A map from a dict shaped like a map file, with the same validation.

    Generated maps and converted overlays come this way; a value wrapped in
    ``Spanned`` gives its errors that source position.
    """
    fm = floor_map_of(Document.of_data(data, path), default_name=name, path=path)
    fm.warnings = (*warnings, *fm.warnings)
    return fm


def floor_map_of(doc: Document, default_name: str, path: str | None) -> FloorMap:
    """The validated document as a FloorMap, after the checks that need the whole map."""
    units = doc.get(("units",))
    unit = units if isinstance(units, str) and units in MAP_UNITS else "m"
    model = validate(MapDocument, doc, NOUNS, context={"unit": unit, "scale": UNITS[unit][1]})
    walls = [wall_polygon(list(w.points), w.thickness) for w in model.walls]
    objects: list[MapObject] = []
    cylinders = []
    for ob in model.obstacles:
        if ob.circle is not None and ob.radius is not None:
            poly = circle_polygon(ob.circle[0], ob.circle[1], ob.radius)
            cylinders.append((ob.circle[0], ob.circle[1], ob.radius))
        else:
            poly = ob.polygon
        objects.append(MapObject(ob.cls, poly, ob.name))
    fm = FloorMap(name=model.name or default_name, path=path, walls=walls,
                  obstacles=[o.polygon for o in objects],
                  rooms={n: Room(n, r.polygon, r.door) for n, r in model.rooms.items()},
                  places={n: Place(n, x, y, h) for n, (x, y, h) in model.places.items()},
                  objects=[o for o in objects if o.cls], area=model.bounds, site=model.site,
                  scenario=model.scenario, cylinders=tuple(cylinders))
    errors = _whole_map_errors(fm, doc, unit)
    errors += _aliases(fm, doc, model.aliases)
    if errors:
        raise BadInput(errors)
    fm.warnings = tuple(_unnamable(fm, doc))
    return fm


def _unnamable(fm: FloorMap, doc: Document) -> Iterator[Diagnostic]:
    """Places a mission cannot name: not a name of the language, or one it already means (``pi``, ``t``,
    ``requester``, a keyword). The map still has them (``plan --from``, the console), so each is a warning."""
    from missionctl.compiler.builtins import BUILTINS, hides_a_place
    from missionctl.language.parser import KEYWORDS

    for name in fm.places:
        loc = ("aliases", name) if ("aliases", name) in doc.spans else ("places", name)
        if not name.isidentifier():
            yield doc.diagnostic(f"place '{name}' is not a name a mission can write: letters, digits and _, "
                                 "not starting with a digit", loc, key=True, severity="warning")
        elif hides_a_place(name) or name in KEYWORDS:
            what = "a word of the language" if name in KEYWORDS else f"the built-in {BUILTINS[name].kind} '{name}'"
            yield doc.diagnostic(f"place '{name}' cannot be named by a mission: there '{name}' is {what}", loc,
                                 key=True, severity="warning", hint="rename the place")


def shown(x: float, y: float, unit: str) -> str:
    """A point (m) as the file wrote it, in the file's units."""
    scale = UNITS[unit][1]
    return f"({round(x / scale, 6):g}, {round(y / scale, 6):g})" + ("" if unit == "m" else f" {unit}")


def length(value: float, unit: str) -> str:
    """A length (m) as the file would write it, in the file's units."""
    return f"{_numbers((value,), unit)} {unit}"


def _numbers(values: Iterable[float], unit: str) -> str:
    """Lengths (m) in the file's units, as a list of them is written: ``4, 4.5``."""
    return ", ".join(f"{round(v / UNITS[unit][1], 6):g}" for v in values)


def _whole_map_errors(fm: FloorMap, doc: Document, unit: str) -> list[Diagnostic]:
    """Checks that need the whole map: doors off their room, walled up or wider than their gap; places in walls
    or obstacles, or outside the map."""
    import shapely
    from shapely.geometry import Point

    errors = []
    solid = fm.solid
    shapely.prepare(solid)
    for name, room in fm.rooms.items():
        fault = door_fault(room.polygon, room.door, solid)
        loc = ("rooms", name, "door")
        if fault is None:
            continue
        if fault.kind == "off":
            errors.append(doc.diagnostic(f"the door of room '{name}' is not on the room's outline: "
                                         f"{shown(*fault.at, unit)} is {length(fault.distance, unit)} from it", loc))
        elif fault.kind == "walled":
            errors.append(doc.diagnostic(f"the door of room '{name}' is walled up: there is no opening at "
                                         f"{shown(*fault.at, unit)}", loc))
        else:
            assert fault.opening is not None
            a, b = fault.opening
            errors.append(doc.diagnostic(
                f"the door of room '{name}' is {length(math.dist(*room.door), unit)} wide, but walls or obstacles "
                f"cover all but {length(math.dist(a, b), unit)} of it: the door must be the opening itself", loc,
                hint=f"the opening is door: [[{_numbers(a, unit)}], [{_numbers(b, unit)}]]"))
    x0, y0, x1, y1 = fm.bounds()
    extent = (f"its bounds [{_numbers(fm.area, unit)}]" if fm.area else
              f"its walls and obstacles span x {length(x0, unit)} to {length(x1, unit)}, "
              f"y {length(y0, unit)} to {length(y1, unit)}")
    for name, place in fm.places.items():
        pt = Point(place.x, place.y)
        if not (x0 <= place.x <= x1 and y0 <= place.y <= y1):
            errors.append(doc.diagnostic(
                f"place '{name}' at {shown(place.x, place.y, unit)} is outside the map: {extent}", ("places", name),
                hint="give the map 'bounds' that hold it" if fm.area is None else "widen the map's 'bounds'"))
        elif solid.intersects(pt):
            what = "a wall" if any(w.intersects(pt) for w in fm.walls) else "an obstacle"
            errors.append(doc.diagnostic(f"place '{name}' at {shown(place.x, place.y, unit)} is inside {what}",
                                         ("places", name)))
    return errors


def _aliases(fm: FloorMap, doc: Document, aliases: dict[str, dict[str, str]]) -> list[Diagnostic]:
    """Second names: ``home: StartPlace`` (the place and/or room so called) or ``{place: P1, room: Lab}``."""
    errors = []
    for alias, given in aliases.items():
        loc = ("aliases", alias)
        targets: dict[str, str | None] = {"place": None, "room": None}
        if "any" in given:
            name = given["any"]
            targets = {"place": name if name in fm.places else None, "room": name if name in fm.rooms else None}
            if not any(targets.values()):
                errors.append(doc.diagnostic(f"alias '{alias}': '{name}' is neither a place nor a room of the map",
                                             loc, hint=did_you_mean(str(name), [*fm.places, *fm.rooms])))
                continue
        else:
            bad = False
            for kind, name in given.items():
                table: dict[str, Any] = fm.places if kind == "place" else fm.rooms
                if name not in table:
                    errors.append(doc.diagnostic(f"alias '{alias}': '{name}' is not a {kind} of the map",
                                                 (*loc, kind), hint=did_you_mean(str(name), table)))
                    bad = True
                targets[kind] = name
            if bad:
                continue
        for kind, target in targets.items():
            if target is None:
                continue
            if alias in (fm.places if kind == "place" else fm.rooms):
                errors.append(doc.diagnostic(f"alias '{alias}': the map already has a {kind} called '{alias}'",
                                             loc, key=True))
            elif kind == "place":
                fm.places[alias] = dataclasses.replace(fm.places[target], name=alias)
            else:
                fm.rooms[alias] = dataclasses.replace(fm.rooms[target], name=alias)
        fm.aliases[alias] = Alias(alias, targets["place"], targets["room"])
    return errors


# -- the model of a map file -----------------------------------------------------------------------------------

#: every coordinate of a map within this distance (m) of its origin: a site of 200 km, where a double still
#: resolves a nanometre, and far from where GEOS's arithmetic overflows (1e308 thicknesses, coordinates)
MAX_EXTENT = 100_000.0
#: the thickest wall and the largest round obstacle (m): a circle's polygon gets a side per few cm of arc
MAX_SIZE = 1_000.0


def _context(info: ValidationInfo) -> tuple[str, float]:
    ctx = info.context or {}
    return ctx.get("unit", "m"), ctx.get("scale", 1.0)


def _coordinates(value: Any, info: ValidationInfo, sizes: tuple[int, ...]) -> tuple[float, ...]:
    """[x, y] (or [x, y, heading_deg]) in the file's units: metres, finite, within MAX_EXTENT."""
    unit, scale = _context(info)
    shape = " or ".join({2: "[x, y]", 3: "[x, y, heading_deg]"}[n] for n in sizes)
    if not isinstance(value, (list, tuple)):
        raise Invalid(f"{{what}} must be a list, got {describe(value)}")
    if len(value) not in sizes:
        raise Invalid(f"{{what}} must be {shape}, got {len(value)} numbers")
    for v in value:
        if not is_number(v) or not math.isfinite(v):
            raise Invalid(f"a coordinate of {{what}} must be a number, got {describe(v)}")
    x, y = value[0] * scale, value[1] * scale
    if max(abs(x), abs(y)) > MAX_EXTENT:
        raise Invalid(f"{{what}} is {max(abs(x), abs(y)):.3g} m from the origin: a map ends within "
                      f"{MAX_EXTENT:g} m of it")
    if len(value) == 3:
        return (x, y, in_range(float(value[2]), value[2], ge=-3600, le=3600, why=" (degrees)"))
    return (x, y)


def _xy(value: Any, info: ValidationInfo) -> tuple[float, float]:
    x, y = _coordinates(value, info, (2,))
    return (x, y)


def _pose(value: Any, info: ValidationInfo) -> tuple[float, float, float | None]:
    p = _coordinates(value, info, (2, 3))
    return (p[0], p[1], math.radians(p[2]) if len(p) == 3 else None)


def _point_list(value: Any, info: ValidationInfo, minimum: int) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, (list, tuple)):
        raise Invalid(f"{{what}} must be a list, got {describe(value)}")
    pts = []
    for i, v in enumerate(value):
        try:
            pts.append(_xy(v, info))
        except Invalid as e:
            raise Invalid(e.message.replace("{what}", "a point of {what}"), at=(i,)) from None
    if len(pts) < minimum:
        raise Invalid(f"{{what}} needs at least {minimum} points, got {len(pts)}")
    return tuple(pts)


def _points(minimum: int) -> Any:
    return PlainValidator(lambda value, info: _point_list(value, info, minimum))


def _outline(value: Any, info: ValidationInfo) -> Any:
    """A simple polygon of at least 3 points, counter-clockwise; its fault, in our words and with where, otherwise.

    GEOS's validity reason ("Too few points in geometry component[3 3]") is read, never shown.
    """
    import shapely
    from shapely.geometry import MultiPoint, Polygon

    pts = _point_list(value, info, 3)
    poly = Polygon(pts)
    if poly.is_valid and poly.area > 0:
        return shapely.orient_polygons(poly)
    distinct = len(set(pts))
    if distinct < 3:
        raise Invalid(f"{{what}} needs at least 3 distinct points, got {distinct}")
    if MultiPoint(pts).convex_hull.area == 0:
        raise Invalid("{what} has no area: its points lie on one line")
    reason = shapely.is_valid_reason(poly)
    where = _reason_location(reason, _context(info)[0])
    near = f" near {where}" if where else ""
    if reason.startswith("Ring Self-intersection"):
        raise Invalid(f"{{what}} touches itself{near}: its outline must not come back to a point it passed")
    if reason.startswith("Self-intersection"):
        raise Invalid(f"{{what}} crosses itself{near}")
    raise Invalid(f"{{what}} is not a simple polygon{near}")


def _reason_location(reason: str, unit: str) -> str | None:
    """The point in shapely's validity reason ("Self-intersection[3 4]"), in the file's units."""
    if "[" in reason and "]" in reason:
        inner = reason[reason.index("[") + 1: reason.index("]")].split()
        try:
            return shown(float(inner[0]), float(inner[1]), unit)
        except (ValueError, IndexError):
            pass
    return None


def _bounds(value: Any, info: ValidationInfo) -> tuple[float, float, float, float]:
    """``bounds: [minx, miny, maxx, maxy]``: where the world ends (the planner's free space, too)."""
    if not isinstance(value, (list, tuple)) or len(value) != 4:
        raise Invalid("bounds must be [minx, miny, maxx, maxy] with min < max")
    a = _xy(list(value[:2]), info)
    b = _xy(list(value[2:]), info)
    if not (a[0] < b[0] and a[1] < b[1]):
        raise Invalid("bounds must be [minx, miny, maxx, maxy] with min < max")
    return (a[0], a[1], b[0], b[1])


def _door(value: Any, info: ValidationInfo) -> tuple[tuple[float, float], tuple[float, float]]:
    """The opening's two end points, apart: a door of no width has no middle to go through, no side to wait at."""
    pts = _point_list(value, info, 2)
    if len(pts) != 2:
        raise Invalid("{what} must be its opening's two end points")
    if pts[0] == pts[1]:
        raise Invalid(f"{{what}} has no width: both its end points are {shown(*pts[0], _context(info)[0])}")
    return (pts[0], pts[1])


def _alias(value: Any) -> dict[str, str]:
    """``P1`` (whatever is so called) or ``{place: P1, room: Lab}``, as ``{"any": P1}`` or ``{"place": ...}``."""
    if isinstance(value, str) and value.strip():
        return {"any": value}
    if not isinstance(value, dict):
        raise Invalid(f"{{what}} must be a place or room's name or {{place: P, room: R}}, got {describe(value)}")
    if not value:
        raise Invalid("{what} names neither a place nor a room")
    for key, name in value.items():
        if key not in ("place", "room"):
            raise Invalid(f"unknown key '{key}' in {{what}}", did_you_mean(key, ("place", "room"))
                          or "expected one of: place, room", at=(key,), key=True)
        if not isinstance(name, str) or not name.strip():
            raise Invalid(f"{{what}}: {describe(name)} is not a {key} of the map", at=(key,))
    return dict(value)


XY = Annotated[tuple[float, float], PlainValidator(_xy)]
Size = Annotated[float, MapLength(gt=0, le=MAX_SIZE)]


class _Part(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True)


class Wall(_Part):
    """A polyline of a thickness; a closed one (first point = last) stays closed."""

    points: Annotated[tuple[tuple[float, float], ...], _points(2)]
    thickness: Size = DEFAULT_THICKNESS

    @model_validator(mode="after")
    def _has_length(self) -> Wall:
        if len(set(self.points)) < 2:  # a wall of no length has no area: nothing would stand where it is written
            raise Invalid("{what} has no length: all its points are one", at=("points",))
        return self


class Obstacle(_Part):
    """Furniture, a pillar: a polygon, or a circle and its radius; a ``class`` makes it an object to perceive."""

    polygon: Annotated[Any, PlainValidator(_outline)] = None
    circle: XY | None = None
    radius: Size | None = None
    name: Text | None = None
    cls: Text = Field("", alias="class")

    @model_validator(mode="after")
    def _one_shape(self) -> Obstacle:
        if (self.polygon is None) == (self.circle is None):
            raise Invalid("{what} must have exactly one of 'polygon' or 'circle'")
        if self.polygon is not None and self.radius is not None:
            raise Invalid("{what}: 'radius' belongs to a circle, not a polygon", at=("radius",), key=True)
        if self.circle is not None and self.radius is None:
            raise Invalid("{what} is a circle without a 'radius'")
        return self


class RoomPart(_Part):
    """A named region and its one door, the two end points of the opening."""

    polygon: Annotated[Any, PlainValidator(_outline)]
    door: Annotated[tuple[tuple[float, float], tuple[float, float]], PlainValidator(_door)]


class MapDocument(_Part):
    """A map file's keys (docs/formats.md); lengths in metres once validated."""

    name: Text | None = None
    units: Annotated[str, Choice(MAP_UNITS, "length unit")] = "m"
    site: Text | None = None
    scenario: Text | None = None
    bounds: Annotated[tuple[float, float, float, float], PlainValidator(_bounds)] | None = None
    walls: list[Wall] = []
    obstacles: list[Obstacle] = []
    rooms: dict[str, RoomPart] = {}
    places: dict[str, Annotated[tuple[float, float, float | None], PlainValidator(_pose)]] = {}
    aliases: dict[str, Annotated[dict[str, str], PlainValidator(_alias)]] = {}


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

