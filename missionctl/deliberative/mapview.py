"""A floor map shown (``missionctl map``): as JSON for scripts (``missionctl-map/1``) and as text for people.

Both say the same: bounds, walls, obstacles (with their classes), rooms and
their doors, places (and the room each is in), aliases, and the warnings of
a conversion. docs/missionlab.md gives the JSON's shape.
"""

from __future__ import annotations

import math
from typing import Any

from shapely.geometry import Point

from missionctl.deliberative.floormap import FloorMap

FORMAT = "missionctl-map/1"


def _xy(p: Any) -> list[float]:
    return [round(float(p[0]), 6), round(float(p[1]), 6)]


def _ring(poly: Any) -> list[list[float]]:
    return [_xy(c) for c in list(poly.exterior.coords)[:-1]]


def map_json(fm: FloorMap) -> dict[str, Any]:
    """The map as plain data; aliases are listed apart, not among the rooms and places they name."""
    rooms = {n: r for n, r in fm.rooms.items() if n not in fm.aliases}
    places = {n: p for n, p in fm.places.items() if n not in fm.aliases}
    classes = {id(o.polygon): o for o in fm.objects}
    return {
        "format": FORMAT,
        "name": fm.name,
        "path": fm.path,
        "site": fm.site,
        "scenario": fm.scenario,
        "bounds": [round(v, 6) for v in fm.bounds()],
        "bounds_given": fm.area is not None,
        "walls": [_ring(w) for w in fm.walls],
        "obstacles": [{"polygon": _ring(o), "class": getattr(classes.get(id(o)), "cls", None),
                       "name": getattr(classes.get(id(o)), "name", None)} for o in fm.obstacles],
        "rooms": {n: {"polygon": _ring(r.polygon), "door": [_xy(r.door[0]), _xy(r.door[1])],
                      "door_width": round(_width(r.door), 6)} for n, r in rooms.items()},
        "doors": [{"room": n, "ends": [_xy(r.door[0]), _xy(r.door[1])], "width": round(_width(r.door), 6)}
                  for n, r in rooms.items()],
        "places": {n: {"x": round(p.x, 6), "y": round(p.y, 6),
                       "heading_deg": None if p.heading is None else round(math.degrees(p.heading), 6),
                       "room": _room_of(fm, rooms, p.x, p.y)} for n, p in places.items()},
        "aliases": {a.name: {"place": a.place, "room": a.room} for a in fm.aliases.values()},
        "warnings": [{"file": d.span.path if d.span else None, "line": d.span.line if d.span else None,
                      "col": d.span.col if d.span else None, "message": d.message} for d in fm.warnings],
    }


def map_text(fm: FloorMap) -> str:
    """The map in a few lines a person reads: counts, then every room, place and alias."""
    data = map_json(fm)
    x0, y0, x1, y1 = data["bounds"]
    out = [f"{fm.name}" + (f" ({fm.path})" if fm.path else "")]
    about = [f"site: {fm.site}"] if fm.site else []
    about += [f"scenario: {fm.scenario}"] if fm.scenario else []
    if about:
        out.append("  " + "; ".join(about))
    given = "the map's own" if fm.area is not None else "around the walls"
    out.append(f"  bounds: x {x0:g} .. {x1:g}, y {y0:g} .. {y1:g} m ({given})")
    out.append(f"  walls: {len(fm.walls)}")
    classes = sorted({o.cls for o in fm.objects})
    out.append(f"  obstacles: {len(fm.obstacles)}" + (f" (classes: {', '.join(classes)})" if classes else ""))
    width = max([len(n) for n in [*data["rooms"], *data["places"], *data["aliases"]]] or [4])
    out.append(f"  rooms: {len(data['rooms'])}")
    for n, r in data["rooms"].items():
        (a, b), (c, d) = r["door"]
        out.append(f"    {n:<{width}}  door ({a:g}, {b:g})-({c:g}, {d:g}), {r['door_width']:.2f} m wide")
    out.append(f"  places: {len(data['places'])}")
    for n, p in data["places"].items():
        heading = "" if p["heading_deg"] is None else f", heading {p['heading_deg']:g} deg"
        where = f"  in {p['room']}" if p["room"] else ""
        out.append(f"    {n:<{width}}  ({p['x']:g}, {p['y']:g}){heading}{where}")
    if data["aliases"]:
        out.append(f"  aliases: {len(data['aliases'])}")
        for n, a in data["aliases"].items():
            named = [f"{k} {v}" for k, v in a.items() if v]
            out.append(f"    {n:<{width}}  = {', '.join(named)}")
    if fm.warnings:
        out.append(f"  warnings: {len(fm.warnings)} (on standard error)")
    return "\n".join(out) + "\n"


def _width(door: Any) -> float:
    (x0, y0), (x1, y1) = door
    return math.hypot(x1 - x0, y1 - y0)


def _room_of(fm: FloorMap, rooms: dict[str, Any], x: float, y: float) -> str | None:
    pt = Point(x, y)
    return next((n for n, r in rooms.items() if r.polygon.contains(pt)), None)
