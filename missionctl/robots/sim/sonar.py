"""The Nomad 200's ring of 16 Polaroid sonars: what each transducer hears first, cast against the map with numpy.

Echo model (docs/simulator.md gives the evidence and the numbers): at the
Polaroid's 49.4 kHz (a 7 mm wavelength) smooth walls are mirrors, so a
transducer hears only what sends its pulse back to it. With u the
transducer's axis and beta = 12.5 deg the beam's half-angle:

- a wall (plane) echoes at its perpendicular distance, and only when its
  normal lies within the beam (the angle between u and the direction to the
  foot of the perpendicular is at most beta) and the foot lies on the wall;
  at larger incidence the pulse is reflected away: no echo;
- a concave corner of about 90 deg (80 to 100) is a retro-reflector: it
  echoes at its own distance whenever it lies within the beam, seen from
  anywhere in front of both its walls;
- a convex edge (a wall's end, a pillar's corner) diffracts a weak echo,
  heard at the edge's distance when it lies within the beam and within
  ``EDGE_RANGE`` of the transducer;
- a cylinder (a round pillar, a person) always has a patch facing the
  transducer: it echoes at the distance of its nearest point whenever its
  centre lies within the beam.

The reading is the nearest of the echoes a transducer hears whose path is
not blocked by a wall or a person. Distances are from the transducer, on the
rim at the robot's radius; to turn a reading into a point: pose + (radius +
range) * direction of the axis (the echo itself may have come from anywhere
in the beam). Multipath (the long readings of a pulse that came back after
two walls) is not modelled: a lost pulse is no reading.

Readings: Gaussian noise of 1 % of the range (the Polaroid 6500 ranging
module's specified accuracy), a missed echo (no reading, ``inf``) with
probability 2 % per reading, nothing beyond 6.5 m (255 inches, the Ndirect
sonar byte's limit) and nothing nearer than 0.15 m (the transducer's ring-down
blind zone: a reading there is clipped to 0.15 m, before noise).

Cost: a cast is a few dozen numpy operations on (16, K) arrays, K the faces,
corners, edges and cylinders the grid lists near the robot (``grid.echoes``:
without those one face hides from the robot's whole cell), then one test of
the echoes heard against the K faces for a path into a solid; the people, few,
in plain Python. Firing: the whole ring fires at once, from the pose of that
instant; how often is the world's business (``World(sonar_period=...)``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from statistics import NormalDist
from typing import TYPE_CHECKING

import numpy as np

from missionctl.platform import RADIUS
from missionctl.robots.sim.noise import Normals

if TYPE_CHECKING:
    from missionctl.robots.sim.grid import Echoes, SegmentGrid

COUNT = 16
#: sonar i points at i * 22.5 deg, counter-clockwise from the front
BEARINGS = tuple(i * 2.0 * math.pi / COUNT for i in range(COUNT))
#: the main lobe's half-angle: the first null of the 38 mm transducer at 49.4 kHz, asin(0.61 * 6.95 / 19.2) =
#: 12.7 deg, rounded to the 25 deg cone of sonar-mapping practice (docs/simulator.md)
HALF_BEAM = math.radians(12.5)
MIN_RANGE = 0.15
MAX_RANGE = 6.5
#: convex edges are heard only this near (m from the transducer): a choice, see docs/simulator.md
EDGE_RANGE = 2.0
#: concave corners with a free angle in this range (rad) retro-reflect; convex vertices beyond EDGE_ANGLE diffract
CORNER_ANGLES = (math.radians(80.0), math.radians(100.0))
EDGE_ANGLE = math.radians(190.0)
RANGE_NOISE = 0.01  # standard deviation as a fraction of the range
MISSED_ECHO = 0.02  # probability of no echo
_NOISE_BLOCK = 1024  # readings' noise factors drawn at once (a multiple of 16)
_STEP = 2.0 * math.pi / COUNT
_EPS = 1e-9


class SonarRing:
    """The 16 transducers' latest readings, and the casting that refreshes them."""

    def __init__(self, grid: SegmentGrid, normals: Normals | None, radius: float = RADIUS,
                 noise: float = RANGE_NOISE, missed: float = MISSED_ECHO, half_beam: float = HALF_BEAM):
        self.grid = grid
        self.radius = radius
        self.noise = noise
        self._normals = normals
        self._half_beam = half_beam
        self._tan_beam = math.tan(half_beam)
        self._miss_z = NormalDist().inv_cdf(1.0 - missed) if missed > 0 else math.inf
        self._axes = np.exp(1j * np.array(BEARINGS))  # in the robot's frame
        self._factors = np.ones(0)
        self._used = 0
        self._cast_at: tuple | None = None  # a robot standing still among people standing still: no new cast
        self._cast = np.full(COUNT, math.inf)
        #: the latest reading of every transducer, m from its face; inf = no echo
        self.ranges = np.full(COUNT, math.inf)

    def cast(self, x: float, y: float, theta: float,
             people: Sequence[tuple[float, float, float]] = ()) -> np.ndarray:
        """Exact ranges (m from each transducer's face) of the first echo each transducer hears; inf: none.

        ``people`` are (x, y, radius) circles: cylinders that echo, and block the echoes behind them.
        """
        key = (x, y, theta, tuple(people))
        if key != self._cast_at:
            self._cast = self._hear(x, y, theta, people)
            self._cast_at = key
        return self._cast.copy()

    def fire(self, x: float, y: float, theta: float, people: Sequence[tuple[float, float, float]] = ()) -> None:
        """Fire the ring from a true pose: 16 new noisy readings."""
        ranges = self.cast(x, y, theta, people)
        np.maximum(ranges, MIN_RANGE, out=ranges)
        if self._normals is not None:
            ranges *= self._noise_factors()
        ranges[ranges > MAX_RANGE] = math.inf
        self.ranges = ranges

    def _hear(self, x: float, y: float, theta: float, people: Sequence[tuple[float, float, float]]) -> np.ndarray:
        e = self.grid.echoes(x, y)
        k, kc = e.size, len(e.centres)
        f = k + len(e.points)
        u = self._axes * complex(math.cos(theta), math.sin(theta))
        t = u * self.radius + complex(x, y)
        # each transducer T's distance in front of each face's line, n . (T - A), and its place along it
        t2 = t.view(np.float64).reshape(COUNT, 2)
        side, along = t2 @ e.n - e.n_offset, t2 @ e.e - e.e_offset
        # every echo a transducer could hear, as the vector W from it to the echo's source: the foot of its
        # perpendicular on each face's line, each corner and edge, the centre of each cylinder
        w = np.empty((COUNT, f), complex)
        np.multiply(side, e.inward, out=w[:, :k])
        np.subtract(e.points, t[:, None], out=w[:, k:])
        p = w * u.conj()[:, None]  # W in each transducer's frame: (ahead, aside)
        # heard: within the beam, and for a face, the foot on its reflecting stretch. That the transducer is in
        # front of the face, or on the open side of a corner, is in the paths' test: from behind, the path to
        # the echo runs through the solid.
        hear = np.abs(p.imag) <= self._tan_beam * p.real
        hear[:, :k] &= np.abs(along - e.half) <= e.reflects
        i, col = np.nonzero(hear)
        w = w[i, col]
        r = np.abs(w)
        reach = e.reach[col]  # convex edges are heard only within EDGE_RANGE
        if kc:  # a cylinder echoes from its surface, and its path is tested to short of its polygon
            radius, short = e.radius[col], e.short[col]
            w *= 1.0 - (radius + short) / r
            r -= radius
        q = t[i] + w
        near = [c for c in people if math.hypot(c[0] - x, c[1] - y) - c[2] < MAX_RANGE + self.radius]
        if near:
            i, r, q, reach, concerned = self._people(x, y, theta, t, u, near, i, r, q, reach)
        keep = (r <= reach) & _clear(e, side, along, i, q)
        if near:
            self._past_people(t, near, concerned, i, r, q, keep)
        out = np.full(COUNT, math.inf)
        np.minimum.at(out, i[keep], r[keep])
        return out

    # -- people: few, so plain Python but for their echoes' paths, tested with the walls' --------

    def _people(self, x: float, y: float, theta: float, t: np.ndarray, u: np.ndarray,
                people: list[tuple[float, float, float]], i: np.ndarray, r: np.ndarray, q: np.ndarray,
                reach: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The echoes with the people's added (a person is a cylinder), and which transducers people concern."""
        tl, ul = t.tolist(), u.tolist()
        concerned = np.zeros(COUNT, bool)
        extra = []
        for px, py, pr in people:
            c = complex(px, py)
            for j in self._concerned(x, y, theta, c, pr):
                concerned[j] = True
                d = c - tl[j]
                z = d * ul[j].conjugate()
                if abs(z.imag) <= self._tan_beam * z.real:
                    dist = abs(d)
                    extra.append((j, dist - pr, tl[j] + d * (1.0 - pr / dist)))
        if extra:
            js, rs, qs = zip(*extra)
            i = np.concatenate([i, np.array(js, dtype=np.intp)])
            r = np.concatenate([r, rs])
            q = np.concatenate([q, np.array(qs, dtype=complex)])
            reach = np.concatenate([reach, np.full(len(extra), math.inf)])
        return i, r, q, reach, concerned

    def _concerned(self, x: float, y: float, theta: float, c: complex, radius: float) -> range | list[int]:
        """The transducers whose beam a circle at ``c`` may overlap, seen from anywhere on the robot's rim.

        From the centre the circle's points are within asin((radius + robot radius) / distance) of its
        centre's bearing, wherever on the rim they are seen from.
        """
        d = c - complex(x, y)
        spread = math.asin(min(1.0, (radius + self.radius) / max(abs(d), 1e-9)))
        if spread >= math.pi / 2:
            return range(COUNT)
        bearing = (math.atan2(d.imag, d.real) - theta) / _STEP
        width = (self._half_beam + spread) / _STEP
        return [j % COUNT for j in range(math.ceil(bearing - width), math.floor(bearing + width) + 1)]

    @staticmethod
    def _past_people(t: np.ndarray, people: list[tuple[float, float, float]], concerned: np.ndarray,
                     i: np.ndarray, r: np.ndarray, q: np.ndarray, keep: np.ndarray) -> None:
        """Drop (in ``keep``) the echoes whose path from the transducer runs through a person.

        Only the transducers people concern, nearest echo first, until one is clear: it is the reading.
        """
        look = np.flatnonzero(keep & concerned[i])
        if not len(look):
            return
        look = look[np.lexsort((r[look], i[look]))]
        circles = [(complex(px, py), pr) for px, py, pr in people]
        tl = t.tolist()
        heard = set()
        for m, j, qm in zip(look.tolist(), i[look].tolist(), q[look].tolist()):
            if j in heard:
                continue
            if _through(tl[j], qm, circles):
                keep[m] = False
            else:
                heard.add(j)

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


def _clear(cell: Echoes, side: np.ndarray, along: np.ndarray, sonar: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Whether each echo's path, from transducer ``sonar`` to the point ``q``, enters no solid on the way.

    ``side`` and ``along`` are the transducers' n . (T - A) and e . (T - A) for the cell's faces. A path is
    blocked where it crosses a face's line from its free side within the face: at along_t + (along_q -
    along_t) * side_t / (side_t - side_q) from the face's start, multiplied out here to avoid the division.
    """
    if not len(sonar) or not cell.size:
        return np.ones(len(sonar), bool)
    q2 = q.view(np.float64).reshape(-1, 2)
    side_q, along_q = q2 @ cell.n - cell.n_offset, q2 @ cell.e - cell.e_offset
    side_t, along_t = side[sonar], along[sonar]
    at = side_t * along_q
    at -= along_t * side_q
    crossed = side_t > 0.0
    crossed &= side_q < -_EPS
    crossed &= at >= 0.0
    crossed &= at <= cell.length * (side_t - side_q)
    return ~crossed.any(axis=1)


def _through(t: complex, q: complex, circles: list[tuple[complex, float]]) -> bool:
    """Whether the path t -> q passes through one of the circles (centre, radius): a person in the way."""
    v = q - t
    vv = v.real * v.real + v.imag * v.imag
    for c, radius in circles:
        d = c - t
        s = min(1.0, max(0.0, (d.real * v.real + d.imag * v.imag) / vv)) if vv > 0.0 else 0.0
        g = d - s * v
        if g.real * g.real + g.imag * g.imag < (radius - _EPS) ** 2:
            return True
    return False
