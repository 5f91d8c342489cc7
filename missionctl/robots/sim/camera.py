"""The camera: which of the map's objects the simulated robot sees, and where.

MissionLab's robots perceive objects by class (an overlay OBJECT's colour) through
a vision system; the simulated Nomad sees an object when the nearest point of it
is within the camera's range and no wall or other obstacle stands in between. It
reports, for each, the class, the distance from the robot's centre to that
nearest point and its bearing: MissionLab's OBJECT_LOCATION is the closest point
of the object. The Nomad 200 driver has no camera (docs/nomad.md).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from missionctl.robots.base import Sighting

if TYPE_CHECKING:
    from missionctl.deliberative.floormap import MapObject
    from missionctl.robots.sim.grid import SegmentGrid

#: how far (m) the camera recognises a person or an object it has a line of sight to (its useful range)
CAMERA_RANGE = 5.0
#: how far (m) the robot may move before it checks its line of sight to an object again
SIGHT_RECHECK = 0.2
#: the sight line ends this far (m) short of the object's nearest point, on the robot's side of its outline
_SHORT = 0.02


class _Outline:
    """One object's outline as segments A -> B, for the nearest point to the robot."""

    __slots__ = ("cls", "ax", "ay", "ex", "ey", "length", "cx", "cy", "extent")

    def __init__(self, obj: MapObject):
        ring = np.asarray(obj.polygon.exterior.coords, dtype=float)
        a, b = ring[:-1], ring[1:]
        self.cls = obj.cls
        self.ax, self.ay = a[:, 0], a[:, 1]
        d = b - a
        self.length = np.hypot(d[:, 0], d[:, 1])
        keep = self.length > 1e-12
        self.ax, self.ay, self.length = self.ax[keep], self.ay[keep], self.length[keep]
        self.ex, self.ey = d[keep, 0] / self.length, d[keep, 1] / self.length
        self.cx, self.cy = float(ring[:-1, 0].mean()), float(ring[:-1, 1].mean())
        self.extent = float(np.hypot(ring[:, 0] - self.cx, ring[:, 1] - self.cy).max())

    def nearest(self, x: float, y: float) -> tuple[float, float, float]:
        """(distance, px, py): the nearest point of the outline to (x, y)."""
        t = np.clip((x - self.ax) * self.ex + (y - self.ay) * self.ey, 0.0, self.length)
        px, py = self.ax + t * self.ex, self.ay + t * self.ey
        d = np.hypot(px - x, py - y)
        i = int(d.argmin())
        return float(d[i]), float(px[i]), float(py[i])


class Camera:
    """Sightings of the map's objects from a pose; line of sight re-checked only after the robot moved."""

    def __init__(self, objects: Sequence[MapObject], grid: SegmentGrid, reach: float = CAMERA_RANGE):
        self._outlines = [_Outline(o) for o in objects]
        self._grid = grid
        self.reach = reach
        self._sight: dict[int, tuple[float, float, bool]] = {}

    def sightings(self, x: float, y: float, theta: float) -> tuple[Sighting, ...]:
        """The objects in sight from (x, y) facing ``theta``, nearest first."""
        seen = []
        for i, o in enumerate(self._outlines):
            if math.hypot(o.cx - x, o.cy - y) - o.extent > self.reach:
                continue
            d, px, py = o.nearest(x, y)
            if d > self.reach or not self._visible(i, x, y, d, px, py):
                continue
            bearing = math.remainder(math.atan2(py - y, px - x) - theta, 2.0 * math.pi)
            seen.append(Sighting(o.cls, d, bearing))
        return tuple(sorted(seen, key=lambda s: s.distance))

    def _visible(self, i: int, x: float, y: float, d: float, px: float, py: float) -> bool:
        cached = self._sight.get(i)
        if cached is not None and abs(cached[0] - x) + abs(cached[1] - y) < SIGHT_RECHECK:
            return cached[2]
        if d <= _SHORT:
            visible = True
        else:  # stop just short of the outline: the object's own edge is not in the way
            f = (d - _SHORT) / d
            visible = self._grid.entries(x, y, x + f * (px - x), y + f * (py - y)) == 0
        self._sight[i] = (x, y, visible)
        return visible
