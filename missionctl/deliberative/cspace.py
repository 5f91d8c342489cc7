"""Configuration space: where the robot's centre may be (the planner's step 1).

Walls and obstacles are grown by the robot's radius plus a clearance and
taken out of the floor (the map's bounding box); what is left is free space.
The growth has square (mitred) corners rather than round ones: it contains
the exact grown shape, so every free point is at least the margin away from
any wall, and it has half the vertices, which halves the regions and the work
of every later step. The cost is a corner cut of at most
``margin * (sqrt(2) - 1)`` (14 cm at 0.33 m) on the outside of a turn.
"""

from __future__ import annotations

import shapely
from shapely.geometry import box

from missionctl.deliberative.floormap import FloorMap


def configuration_space(floor_map: FloorMap, margin: float) -> tuple[shapely.Geometry, shapely.Geometry]:
    """The solid grown by ``margin`` (where the robot's centre must not be) and the free space left."""
    grown = floor_map.solid.buffer(margin, join_style="mitre")
    return grown, box(*floor_map.bounds()).difference(grown)
