"""The Nomad 200's 16 infrared proximity sensors: the near field that the sonar cannot hear.

A Polaroid transducer hears a wall only square to it, a door jamb only in its
narrow beam, and nothing within its 0.15 m ring-down: a robot brushing past a
jamb between two transducers is deaf to it. The Nomad has, at the sonars'
bearings, a ring of infrared sensors that measure light reflected diffusely,
from any surface at any incidence, and our Nomad driver merges their readings
below 15 inches into the sonar ranges (docs/nomad.md). The simulated robot
does the same, so the executive sees what it sees on the robot.

Model: sensor i reports the nearest solid point within its 25 deg sector,
seen from the robot's centre (the sensors' wide lobes overlap: the sectors
tile the circle without gaps), less the robot's radius, in whole inches, the
unit the robot reports them in, and only within 14 inches (the Ndirect
nibble's 15 means no return). It is the "cone model" the sonar had before,
computed exactly per wall edge, which fits diffuse light better than sound.
Not modelled: the dependence of an infrared return on the surface's colour
and finish, and noise.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from missionctl.platform import RADIUS
from missionctl.robots.sim.sonar import BEARINGS, COUNT
from missionctl.units import UNITS

if TYPE_CHECKING:
    from missionctl.robots.sim.grid import SegmentGrid

INCH = UNITS["in"][1]
#: the largest reading, m from the rim: 14 inches (15 is the nibble's "no return")
RANGE = 14 * INCH
SECTOR = math.radians(25.0)
_TWO_PI = 2.0 * math.pi


class InfraredRing:
    """The 16 infrared sensors' readings (m from the rim, whole inches; inf = no return)."""

    def __init__(self, grid: SegmentGrid, radius: float = RADIUS):
        self.grid = grid
        self.radius = radius
        self._half = SECTOR / 2.0
        self._bearings = np.array(BEARINGS)[:, None]  # one row per sensor
        self.ranges = np.full(COUNT, math.inf)

    def sense(self, x: float, y: float, theta: float, clearance: float,
              people: Sequence[tuple[float, float, float]] = ()) -> None:
        """Read the ring from a true pose; ``clearance`` is a lower bound on the distance to the nearest wall."""
        reach = self.radius + RANGE
        near = [p for p in people if math.hypot(p[0] - x, p[1] - y) - p[2] < reach]
        if clearance >= reach and not near:
            self.ranges = np.full(COUNT, math.inf)
            return
        d = self._walls(x, y, theta) if clearance < reach else np.full(COUNT, math.inf)
        for px, py, pr in near:
            rho = math.hypot(px - x, py - y)
            bearing = math.atan2(py - y, px - x) - theta
            spread = self._half + math.asin(min(1.0, pr / rho))
            for i, b in enumerate(BEARINGS):
                if abs(math.remainder(b - bearing, _TWO_PI)) <= spread:
                    d[i] = min(d[i], rho - pr)
        inches = np.round((d - self.radius) / INCH)
        self.ranges = np.where(inches * INCH <= RANGE, np.maximum(inches, 0.0) * INCH, math.inf)

    def _walls(self, x: float, y: float, theta: float) -> np.ndarray:
        """Exact distances from the centre to the nearest solid point within each sector (inf: none near).

        For an edge at perpendicular distance d, a point seen at angle u from the perpendicular is at
        d / cos(u), so the nearest point in a sector is at the angle of the sector-edge interval closest
        to the perpendicular.
        """
        segs = self.grid.near(x, y)
        k = segs.size
        if k == 0:
            return np.full(COUNT, math.inf)
        g = np.array((x, y)) @ segs.proj
        d = g[:k] - segs.normal_offset  # perpendicular distance, > 0 on the free side
        d[d <= 1e-9] = math.inf  # back faces from here: hidden behind front ones
        # the angles of the edge's two ends, seen from the perpendicular
        u_a, u_b = np.arctan2(segs.end_offsets - g[k:].reshape(2, k), d)
        w = self._bearings - (segs.psi - theta)  # sector axes relative to the perpendicular
        w -= _TWO_PI * np.rint(w * (1.0 / _TWO_PI))
        lo = np.maximum(u_a, w - self._half)
        hi = np.minimum(u_b, w + self._half)
        u = np.maximum(lo, np.minimum(hi, 0.0))  # the angle in [lo, hi] closest to the perpendicular
        r = d / np.cos(u)
        r[lo > hi] = math.inf
        return r.min(axis=1)
