"""Configuration space: where the robot's centre may be (the planner's step 1).

Walls and obstacles are grown by the robot's radius plus a clearance and
taken out of the floor (the map's bounding box); what is left is free space.
Round corners of the growth are polygons whose vertices lie on the true arc, so
the chords come at most ``margin * (1 - cos(pi / (4 * QUAD_SEGS)))`` closer to
the solid than the margin (2.5 cm for 0.33 m); the clearance absorbs that.
"""

from __future__ import annotations

import math

import shapely
from shapely.geometry import box

from missionctl.deliberative.maps import FloorMap

#: segments per quarter circle at grown corners (fewer vertices, fewer regions)
QUAD_SEGS = 2


def grown_solid(floor_map: FloorMap, margin: float) -> shapely.Geometry:
    """The walls and obstacles grown by ``margin``: where the robot's centre must not be."""
    return floor_map.solid.buffer(margin, quad_segs=QUAD_SEGS)


def free_space(floor_map: FloorMap, margin: float) -> shapely.Geometry:
    """The free configuration space: the floor minus the grown solid (a (Multi)Polygon, maybe empty)."""
    return box(*floor_map.bounds()).difference(grown_solid(floor_map, margin))


def guaranteed_margin(margin: float) -> float:
    """The least distance from the solid to any point of free space, given the chords at corners."""
    return margin * math.cos(math.pi / (4 * QUAD_SEGS))
