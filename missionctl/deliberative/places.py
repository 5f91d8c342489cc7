"""Place queries for the exception manager: a room's door, and a point just outside it.

When a delivery fails at a closed room (the paper's exception manager), the
robot is sent to wait outside the door: ``outside(room, offset)`` is the point
``offset`` metres from the door's mid-point, square to the door, on the side
away from the room.
"""

from __future__ import annotations

import math

from shapely.geometry import Point

from missionctl.deliberative.floormap import FloorMap, Room
from missionctl.diagnostics import BadInput, did_you_mean

XY = tuple[float, float]


def room(floor_map: FloorMap, name: str) -> Room:
    """The room called ``name``; BadInput with a did-you-mean otherwise."""
    if name in floor_map.rooms:
        return floor_map.rooms[name]
    hint = did_you_mean(name, floor_map.rooms) or (
        f"rooms of map '{floor_map.name}': {', '.join(sorted(floor_map.rooms))}" if floor_map.rooms else None)
    raise BadInput.at(f"map '{floor_map.name}' has no room '{name}'", hint=hint)


def door(floor_map: FloorMap, name: str) -> XY:
    """The mid-point of the door opening of room ``name``."""
    (x0, y0), (x1, y1) = room(floor_map, name).door
    return ((x0 + x1) / 2, (y0 + y1) / 2)


def outside(floor_map: FloorMap, name: str, offset: float = 1.0) -> XY:
    """The point ``offset`` metres beyond the door of room ``name``, square to the door, away from the room."""
    r = room(floor_map, name)
    (x0, y0), (x1, y1) = r.door
    mx, my = (x0 + x1) / 2, (y0 + y1) / 2
    width = math.hypot(x1 - x0, y1 - y0)  # never 0: the map refuses a door of no width
    nx, ny = -(y1 - y0) / width, (x1 - x0) / width
    probe = min(0.05, offset) or 0.05
    if r.polygon.contains(Point(mx + probe * nx, my + probe * ny)):
        nx, ny = -nx, -ny
    return (mx + offset * nx, my + offset * ny)
