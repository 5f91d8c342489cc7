"""The Nomad 200's ring of 16 Polaroid sonars, cast against the map with numpy.

Beam model: each transducer reports the nearest solid point inside its cone
(25 deg wide, the Polaroid 6500's main lobe), the classic "cone model" of
sonar mapping. It is computed exactly, not with sample rays: for an edge at
perpendicular distance d from the robot, a point seen at angle u from the
perpendicular is at d / cos(u), so the nearest point in a cone is at the
angle of the cone-edge interval closest to the perpendicular. That is a
handful of vector operations on a (n, K) array, n the transducers fired and
K the front faces near the robot (see grid.py). The cone's apex is the robot's centre and the reading is
the distance from the transducer, on the rim: range = distance - radius.

Readings: Gaussian noise of 1 % of the range (the Polaroid 6500 ranging
module's specified accuracy), a missed echo (no reading, ``inf``) with
probability 2 % per reading, nothing beyond 6.5 m (255 inches, the Ndirect
sonar byte's limit) and nothing nearer than 0.15 m (the transducer's ring-down
blind zone: a reading there is clipped to 0.15 m, before noise). Specular reflection (walls
missed at grazing incidence) is not modelled.

Firing: the whole ring fires at once, from the pose of that instant; how
often is the world's business (``World(sonar_period=...)``).
"""

from __future__ import annotations

import math
from statistics import NormalDist
from typing import Sequence

import numpy as np

from missionctl.robots.sim.grid import SegmentGrid
from missionctl.robots.sim.noise import Normals

COUNT = 16
#: sonar i points at i * 22.5 deg, counter-clockwise from the front
BEARINGS = tuple(i * 2.0 * math.pi / COUNT for i in range(COUNT))
BEAM_WIDTH = math.radians(25.0)
MIN_RANGE = 0.15
MAX_RANGE = 6.5
RANGE_NOISE = 0.01  # standard deviation as a fraction of the range
MISSED_ECHO = 0.02  # probability of no echo
_TWO_PI = 2.0 * math.pi
_NOISE_BLOCK = 1024  # readings' noise factors drawn at once (a multiple of 16)


class SonarRing:
    """The 16 transducers' latest readings, and the cone casting that refreshes them."""

    def __init__(self, grid: SegmentGrid, normals: Normals | None, radius: float = 0.23,
                 noise: float = RANGE_NOISE, missed: float = MISSED_ECHO, beam_width: float = BEAM_WIDTH):
        self.grid = grid
        self.radius = radius
        self.noise = noise
        self._normals = normals
        self._half = beam_width / 2.0
        self._miss_z = NormalDist().inv_cdf(1.0 - missed) if missed > 0 else math.inf
        self._bearings = np.array(BEARINGS)[:, None]  # one row per transducer
        self._factors = np.ones(0)
        self._used = 0
        self._cast_at: tuple[float, float, float] | None = None  # a robot standing still needs no new cast
        self._cast = np.zeros(COUNT)
        #: the latest reading of every transducer, m from its face; inf = no echo
        self.ranges = np.full(COUNT, math.inf)

    def cast(self, x: float, y: float, theta: float) -> np.ndarray:
        """Exact distances from the centre (x, y) to the nearest solid point in each of the 16 cones.

        inf where no solid within reach falls in the cone.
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
        w = self._bearings - (segs.psi - theta)  # cone axes relative to the perpendicular
        w -= _TWO_PI * np.rint(w * (1.0 / _TWO_PI))
        lo = np.maximum(u_a, w - self._half)
        hi = np.minimum(u_b, w + self._half)
        u = np.maximum(lo, np.minimum(hi, 0.0))  # the angle in [lo, hi] closest to the perpendicular
        r = d / np.cos(u)
        r[lo > hi] = math.inf
        return r.min(axis=1)

    def fire(self, x: float, y: float, theta: float, people: Sequence[tuple[float, float, float]] = ()) -> None:
        """Fire the ring from a true pose: 16 new noisy readings.

        ``people`` are (x, y, radius) circles, seen by every cone they fall into.
        """
        if self._cast_at != (x, y, theta):
            self._cast = self.cast(x, y, theta) - self.radius
            self._cast_at = (x, y, theta)
        ranges = self._cast.copy()
        if people:
            self._see_people(ranges, x, y, theta, people)
        np.maximum(ranges, MIN_RANGE, out=ranges)
        if self._normals is not None:
            ranges *= self._noise_factors()
        ranges[ranges > MAX_RANGE] = math.inf
        self.ranges = ranges

    def _see_people(self, ranges: np.ndarray, x: float, y: float, theta: float,
                    people: Sequence[tuple[float, float, float]]) -> None:
        for px, py, pr in people:
            rho = math.hypot(px - x, py - y)
            if rho - pr - self.radius > MAX_RANGE or rho <= pr:
                continue
            bearing = math.atan2(py - y, px - x) - theta
            spread = self._half + math.asin(min(1.0, pr / rho))
            surface = rho - pr - self.radius
            for i, b in enumerate(BEARINGS):
                if surface < ranges[i] and abs(math.remainder(b - bearing, _TWO_PI)) <= spread:
                    ranges[i] = surface

    def _noise_factors(self) -> np.ndarray:
        """16 factors 1 + noise * z, inf for a missed echo, from a block drawn ahead."""
        if self._used + COUNT > len(self._factors):
            assert self._normals is not None
            z = self._normals.vector(2 * _NOISE_BLOCK)
            self._factors = 1.0 + self.noise * z[:_NOISE_BLOCK]
            self._factors[z[_NOISE_BLOCK:] > self._miss_z] = math.inf
            self._used = 0
        out = self._factors[self._used:self._used + COUNT]
        self._used += COUNT
        return out
