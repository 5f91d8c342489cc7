"""The floor map: walls, obstacles, rooms, places, in metres, as the planner and the simulator see them.

A map is the world the deliberative subsystem plans in (the paper's section
3.1) and the simulator drives in. This module is the geometry alone; the
files it is read from, and their validation, are ``maps`` (YAML map files)
and ``missionlab.overlay`` (MissionLab's overlays), which both build it
through the same checks. Walls are polylines of a thickness, grown into
polygons with flat caps, so that a gap between two wall ends is exactly the
door's opening.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal, NamedTuple

import numpy as np
import shapely
from shapely.geometry import LinearRing, LineString, Point, Polygon

from missionctl.diagnostics import BadInput, Diagnostic
from missionctl.poses import PoseError, parse_pose, xy_text

#: how far (m) a door's end points may lie from its room's outline
DOOR_TOLERANCE = 0.05
#: the most a circular obstacle's polygon may stand off the true circle (m)
CIRCLE_TOLERANCE = 0.02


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
    """A named region with one door, given by the two (distinct) end points of its opening."""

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

    @cached_property
    def _outline(self) -> shapely.Geometry:
        return shapely.multilinestrings(shapely.get_rings(shapely.get_parts(self.solid)))

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """The distance from each of ``points`` (N, 2), all outside the solid, to the solid.

        Measured to the solid's outline: outside the solid that is the same
        number, and half the work of shapely's distance to the solid itself,
        which first tests whether each point is inside it.
        """
        clear: np.ndarray = shapely.distance(self._outline, shapely.points(points))
        return clear

    def bounds(self) -> tuple[float, float, float, float]:
        """(minx, miny, maxx, maxy): the map's ``area`` if it has one, else that of the walls and obstacles."""
        if self.area is not None:
            return self.area
        if self.solid.is_empty:
            pts = [(p.x, p.y) for p in self.places.values()] or [(0.0, 0.0)]
            xs, ys = zip(*pts)
            return (min(xs), min(ys), max(xs), max(ys))
        x0, y0, x1, y1 = self.solid.bounds
        return (float(x0), float(y0), float(x1), float(y1))

    def outside(self, x: float, y: float) -> str | None:
        """Why (x, y) is not on the map (its ``bounds``), or None."""
        x0, y0, x1, y1 = self.bounds()
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return f"it is outside the map (x {x0:g} to {x1:g}, y {y0:g} to {y1:g})"
        return None

    def obstruction(self, x: float, y: float, radius: float) -> str | None:
        """Why a disc of ``radius`` cannot stand at (x, y): outside the map, or on a wall or obstacle; else None."""
        off = self.outside(x, y)
        if off is not None:
            return off
        clear = float(self.solid.distance(Point(x, y))) if not self.solid.is_empty else math.inf
        if clear < radius or clear == 0.0:
            return "it is in a wall or an obstacle" if radius == 0 else "it would overlap a wall or an obstacle"
        return None

    def point(self, text_or_name: str) -> tuple[float, float]:
        """A place name or ``"x,y[,heading_deg]"`` in metres, as a point; BadInput (with did-you-mean) otherwise."""
        try:
            x, y, _ = parse_pose(text_or_name, self.places, self.name)
        except PoseError as e:
            raise BadInput.at(e.message, hint=e.hint) from None
        return (x, y)

    def free_point(self, text_or_name: str) -> tuple[float, float]:
        """``point``, and somewhere a request can come from: on the map, not in a wall or an obstacle."""
        x, y = self.point(text_or_name)
        why = self.obstruction(x, y, 0.0)
        if why is not None:
            raise BadInput.at(f"{xy_text((x, y))} cannot be reached: {why}")
        return (x, y)


class DoorFault(NamedTuple):
    """Why a door cannot be its room's: ``kind`` "off" (``at`` is ``distance`` m off the room's outline),
    "walled" (a wall or obstacle stands at its middle ``at``), or "narrow" (walls or obstacles cover part of it:
    ``opening`` is the open stretch around its middle)."""

    kind: Literal["off", "walled", "narrow"]
    at: tuple[float, float]
    distance: float = 0.0
    opening: tuple[tuple[float, float], tuple[float, float]] | None = None


def door_fault(outline: Polygon, door: tuple[tuple[float, float], tuple[float, float]],
               solid: shapely.Geometry) -> DoorFault | None:
    """Why ``door`` cannot be the door of a room of this outline, or None.

    A door is what the exception manager waits beside and the planner names
    when it is too narrow: it must lie along its room's outline (DOOR_TOLERANCE),
    and be open from end to end, so that its width and middle are the gap's.
    A door narrower than the gap it is in is taken (a room open on one side
    names the part of that side that is its door).
    """
    ring = outline.exterior
    for end in door:
        d = ring.distance(Point(end))
        if d > DOOR_TOLERANCE:
            return DoorFault("off", end, d)
    line = LineString(door)
    off = line.difference(ring.buffer(DOOR_TOLERANCE, quad_segs=2))
    if not off.is_empty:  # both ends on the outline, the middle across the room (a corner cut)
        p = off.interpolate(0.5, normalized=True)
        return DoorFault("off", (p.x, p.y), ring.distance(p))
    mid = line.interpolate(0.5, normalized=True)
    if solid.intersects(mid):
        return DoorFault("walled", (mid.x, mid.y))
    # pieces that only touch (a corner of an obstacle on the door's line splits it there) are one opening
    opening = min(shapely.get_parts(shapely.line_merge(line.difference(solid))), key=mid.distance)
    if opening.length < line.length - 2 * DOOR_TOLERANCE:
        (ax, ay), (bx, by) = opening.coords[0], opening.coords[-1]
        return DoorFault("narrow", (mid.x, mid.y), opening=((ax, ay), (bx, by)))
    return None


def wall_polygon(points: list[tuple[float, float]], thickness: float) -> Polygon:
    """A wall polyline as a polygon: flat caps at open ends, mitred corners, closed rings stay closed."""
    if len(points) > 3 and points[0] == points[-1]:
        return LinearRing(points).buffer(thickness / 2, cap_style="flat", join_style="mitre")
    return LineString(points).buffer(thickness / 2, cap_style="flat", join_style="mitre")


def circle_polygon(x: float, y: float, radius: float) -> Polygon:
    """A regular polygon around the circle (so it covers it), its corners at most CIRCLE_TOLERANCE outside.

    Few corners matter: each one adds regions to the planner's decomposition.
    """
    sides = max(8, math.ceil(math.pi / math.acos(radius / (radius + CIRCLE_TOLERANCE))))
    r = radius / math.cos(math.pi / sides)
    return Polygon([(x + r * math.cos(2 * math.pi * k / sides), y + r * math.sin(2 * math.pi * k / sides))
                    for k in range(sides)])
