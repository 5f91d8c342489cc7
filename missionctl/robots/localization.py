"""Map localization: a particle filter that corrects dead reckoning from the sonar ring against the floor plan.

The paper's three failed trials were dead reckoning gone wrong, and it names
better localization as its future work. This is Monte Carlo localization
(Thrun, Burgard and Fox, *Probabilistic Robotics*, ch. 8): particles are
candidate poses, moved by the odometry deltas with extra noise, weighted by
how well the 16 sonar ranges fit the map, and resampled.

Sensor model: the likelihood field (ibid., 6.4), adapted to a sonar's cone. A
reading r means a solid point somewhere on the arc at distance r across the
25 deg cone, so a particle is scored by the smallest distance from the map's
walls of a few points on that arc (looked up in a precomputed distance grid),
mixed with a uniform share for readings the map does not explain (people,
missed echoes). One update is a few (particles x 16 x arc points) array
operations and no geometry, which is what makes it cheap enough to run on
every sonar firing. The arc holds for a specular ring too (the simulator's):
a wall's foot, a corner, an edge or a cylinder's nearest point, every echo
comes from within the beam at the range read; no echo says nothing.

The filter knows the map's segments and nothing about who moves the robot:
it takes the believed pose, the odometry deltas, the ranges and their
bearings, so the simulator and a real robot driver use it alike. All
randomness comes from the seed it is given.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from missionctl.platform import RADIUS

if TYPE_CHECKING:
    from missionctl.deliberative.floormap import FloorMap

Pose = tuple[float, float, float]

#: side of the distance grid's cells, m (the sensor model's sigma is three times it)
FIELD_CELL = 0.05
#: distances to walls are capped here, m: farther than this a reading is simply unexplained
FIELD_CAP = 1.0
#: the grid is built tile by tile, each against the walls within FIELD_CAP of it
_TILE = 2.0
#: sensor model: spread of a reading's fit to the map (m), and the share of readings it does not explain
HIT_SIGMA = 0.15
UNEXPLAINED = 0.2
#: readings used: beyond this (m) the cone is too wide for its arc to say where the wall is
MAX_USED_RANGE = 5.0
MIN_USED_RANGE = 0.16  # the 0.15 m blind-zone clip says "something is close", not where
#: the cone's half width and how many points of its arc a reading is tried at
HALF_BEAM = math.radians(12.5)
ARC_POINTS = 3
#: the ring's readings are correlated (a wall heard by two transducers, a corner by several): temper them
TEMPER = 0.5
PARTICLES = 200


@dataclass(frozen=True)
class MotionNoise:
    """How much the particles are scattered per metre driven: more than the encoders' real error, on purpose."""

    distance_sigma: float = 0.03  # m per sqrt(m)
    heading_sigma: float = math.radians(2.0)  # rad per sqrt(m)
    drift: float = math.radians(1.0)  # rad per m: an unknown systematic drift up to this
    turn_sigma: float = 0.03  # rad per rad turned
    jitter: float = 0.005  # m per update, so that a stationary cloud does not collapse to one pose


class LikelihoodField:
    """Distance from any point to the nearest wall or obstacle edge, capped, on a grid: the sensor model's table."""

    def __init__(self, segments: np.ndarray, cell: float = FIELD_CELL, cap: float = FIELD_CAP):
        segs = np.asarray(segments, dtype=float).reshape(-1, 4)
        self.cell, self.cap = cell, cap
        lo = np.minimum(segs[:, :2], segs[:, 2:]).min(axis=0) - cap if len(segs) else np.zeros(2)
        hi = np.maximum(segs[:, :2], segs[:, 2:]).max(axis=0) + cap if len(segs) else np.ones(2)
        self.x0, self.y0 = float(lo[0]), float(lo[1])
        self.cols = int(math.ceil((hi[0] - lo[0]) / cell))
        self.rows = int(math.ceil((hi[1] - lo[1]) / cell))
        # one cell of border at the cap, so that clipped indices of points outside read the cap
        self.table = np.full((self.rows + 2, self.cols + 2), cap, dtype=np.float32)
        xs = self.x0 + (np.arange(self.cols) + 0.5) * cell
        ys = self.y0 + (np.arange(self.rows) + 0.5) * cell
        step = max(1, int(round(_TILE / cell)))
        for r0 in range(0, self.rows, step):
            for c0 in range(0, self.cols, step):
                tx, ty = xs[c0:c0 + step], ys[r0:r0 + step]
                near = segs[(np.maximum(segs[:, 0], segs[:, 2]) >= tx[0] - cap)
                            & (np.minimum(segs[:, 0], segs[:, 2]) <= tx[-1] + cap)
                            & (np.maximum(segs[:, 1], segs[:, 3]) >= ty[0] - cap)
                            & (np.minimum(segs[:, 1], segs[:, 3]) <= ty[-1] + cap)]
                if len(near):
                    gx, gy = np.meshgrid(tx, ty)
                    d = _segment_distance(gx.ravel(), gy.ravel(), near).reshape(gx.shape)
                    self.table[1 + r0:1 + r0 + len(ty), 1 + c0:1 + c0 + len(tx)] = np.minimum(d, cap)
        self._flat = self.table.ravel()

    def cells(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The flat index into ``table`` of each point's cell (a border cell, at the cap, for points outside)."""
        c = np.clip((x - self.x0) * (1.0 / self.cell) + 1.0, 0.0, self.cols + 1.0).astype(np.intp)
        r = np.clip((y - self.y0) * (1.0 / self.cell) + 1.0, 0.0, self.rows + 1.0).astype(np.intp)
        return r * (self.cols + 2) + c

    def distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Capped distance to the nearest edge at each point (the cap outside the grid)."""
        return self._flat.take(self.cells(x, y))


def _segment_distance(px: np.ndarray, py: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest of the segments, (points,) from (points,) and (k, 4)."""
    ax, ay, bx, by = (segs[:, i][None, :] for i in range(4))
    ex, ey = bx - ax, by - ay
    length2 = np.maximum(ex * ex + ey * ey, 1e-18)
    qx, qy = px[:, None] - ax, py[:, None] - ay
    t = np.clip((qx * ex + qy * ey) / length2, 0.0, 1.0)
    return np.hypot(qx - t * ex, qy - t * ey).min(axis=1)


_FIELDS: weakref.WeakKeyDictionary[FloorMap, LikelihoodField] = weakref.WeakKeyDictionary()


def field_for(floor_map: FloorMap) -> LikelihoodField:
    """The map's likelihood field, built once per map and process (batch workers run many trials on one map)."""
    field = _FIELDS.get(floor_map)
    if field is None:
        field = _FIELDS[floor_map] = LikelihoodField(floor_map.segments())
    return field


def odometry_delta(before: Pose, after: Pose) -> Pose:
    """The move from one believed pose to another in the robot's frame at ``before``: (forward, left, turn)."""
    dx, dy = after[0] - before[0], after[1] - before[1]
    c, s = math.cos(before[2]), math.sin(before[2])
    return (c * dx + s * dy, -s * dx + c * dy, math.remainder(after[2] - before[2], 2.0 * math.pi))


class MapLocalizer:
    """A particle filter over the robot's pose in the map's frame, fed odometry deltas and sonar ranges."""

    def __init__(self, field: LikelihoodField, start: Pose, *, seed: int | np.random.SeedSequence,
                 particles: int = PARTICLES, radius: float = RADIUS, noise: MotionNoise = MotionNoise(),
                 start_sigma: tuple[float, float] = (0.05, math.radians(1.0))):
        self.field = field
        self.radius = radius
        self.noise = noise
        self._rng = np.random.default_rng(seed)
        self._n = particles
        self._arc = np.linspace(-HALF_BEAM, HALF_BEAM, ARC_POINTS)
        # the sensor model's log-likelihood of a reading ending in each cell, looked up instead of computed
        fit = (1.0 - UNEXPLAINED) * np.exp(-0.5 * (field.table.ravel() / HIT_SIGMA) ** 2) + UNEXPLAINED
        self._score = (TEMPER * np.log(fit)).astype(np.float32)
        self._scatter(start, *start_sigma)

    @property
    def estimate(self) -> Pose:
        """The weighted mean pose (circular mean for the heading)."""
        w = self._w
        th = math.atan2(float(w @ np.sin(self._p[:, 2])), float(w @ np.cos(self._p[:, 2])))
        return (float(w @ self._p[:, 0]), float(w @ self._p[:, 1]), th)

    @property
    def spread(self) -> float:
        """How far (m, rms) the particles are from their mean: small when the filter is sure."""
        x, y, _ = self.estimate
        w = self._w
        return math.sqrt(float(w @ ((self._p[:, 0] - x) ** 2 + (self._p[:, 1] - y) ** 2)))

    def relocalize(self, belief: Pose, sigma_xy: float, sigma_theta: float) -> None:
        """Forget the track and scatter the particles around a doubted ``belief`` (``recover localize``)."""
        self._scatter(belief, sigma_xy, sigma_theta)

    def update(self, delta: Pose, ranges: Sequence[float] | np.ndarray, bearings: Sequence[float] | np.ndarray) -> Pose:
        """Move the particles by an odometry delta (forward, left, turn), weigh them by the ranges; the new estimate.

        ``ranges`` are m from the transducer faces (inf: no echo), ``bearings`` the transducers' angles in the
        robot frame.
        """
        self._move(delta)
        self._weigh(np.asarray(ranges, dtype=float), np.asarray(bearings, dtype=float))
        return self.estimate

    # -- inside -----------------------------------------------------------------------------------

    def _scatter(self, pose: Pose, sigma_xy: float, sigma_theta: float) -> None:
        z = self._rng.standard_normal((self._n, 3))
        self._p = np.column_stack([pose[0] + sigma_xy * z[:, 0], pose[1] + sigma_xy * z[:, 1],
                                   pose[2] + sigma_theta * z[:, 2]])
        self._w = np.full(self._n, 1.0 / self._n)

    def _move(self, delta: Pose) -> None:
        fwd, left, turn = delta
        dist = math.hypot(fwd, left)
        m = self.noise
        z = self._rng.standard_normal((self._n, 4))
        th = self._p[:, 2]
        along = fwd + m.distance_sigma * math.sqrt(dist) * z[:, 0]
        side = left + m.jitter * z[:, 1]
        c, s = np.cos(th), np.sin(th)
        self._p[:, 0] += c * along - s * side + m.jitter * z[:, 3]
        self._p[:, 1] += s * along + c * side
        sigma_th = m.heading_sigma * math.sqrt(dist) + m.drift * dist + m.turn_sigma * abs(turn)
        self._p[:, 2] = th + turn + sigma_th * z[:, 2]

    def _weigh(self, ranges: np.ndarray, bearings: np.ndarray) -> None:
        used = np.isfinite(ranges) & (ranges >= MIN_USED_RANGE) & (ranges <= MAX_USED_RANGE)
        if not used.any():
            return
        beams = int(used.sum())
        reach = np.tile(ranges[used] + self.radius, ARC_POINTS)  # from the robot's centre
        angles = (self._arc[:, None] + bearings[used][None, :]).ravel()  # arc-major, in the robot frame
        # the arc points in the map frame, by the angle-sum formulas: two small outer products, no big cos/sin
        ux, uy = reach * np.cos(angles), reach * np.sin(angles)
        c, s = np.cos(self._p[:, 2:3]), np.sin(self._p[:, 2:3])
        score = self._score.take(self.field.cells(self._p[:, 0:1] + c * ux - s * uy,
                                                  self._p[:, 1:2] + s * ux + c * uy))
        best = score[:, :beams]  # the arc's best-fitting point, per beam
        for k in range(1, ARC_POINTS):
            best = np.maximum(best, score[:, k * beams:(k + 1) * beams])
        log_w = np.log(self._w) + best.sum(axis=1)
        log_w -= log_w.max()
        w = np.exp(log_w)
        self._w = w / w.sum()
        if 1.0 / float(self._w @ self._w) < self._n / 2:
            self._resample()

    def _resample(self) -> None:
        """Low-variance (systematic) resampling: one random number, particles kept in proportion to weight."""
        positions = (self._rng.random() + np.arange(self._n)) / self._n
        idx = np.minimum(np.searchsorted(np.cumsum(self._w), positions), self._n - 1)
        self._p = self._p[idx]
        self._w = np.full(self._n, 1.0 / self._n)
