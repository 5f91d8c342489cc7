"""The field an avoidance would feel on a known map: what the deliberative layer asks of a plan before it is driven.

AvoidStaticObstacles sums a push from each sensed object (schemas.py); what
the robot will sense along a planned path can be worked out from the map: an
ideal ring of range readings (no specular misses, no noise) from each point,
grouped into objects as perception.py groups the sonar's. Along a path, the
component of that field against the path's direction is what MoveToGoal must
beat there: where it pushes back at least as hard as MoveToGoal pulls, the
robot stalls in front of the passage (only its Noise can shake it through).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from missionctl.deliberative.exception_manager import Avoidance
from missionctl.events import Point
from missionctl.reactive.perception import nearest, objects
from missionctl.reactive.schemas import Obstacle, _repulsion

#: readings of the ideal ring: 5 deg apart, so at a 1.5 m reach neighbouring readings of one wall are 0.13 m
#: apart, well within the robot's width that makes them one object (resolution, not calibration)
RAYS = 72


#: points cast at once: bounds the arrays (a point and each segment near it, by 72 rays)
CHUNK = 64


def sensed(segments: np.ndarray, points: np.ndarray, reach: float, radius: float) -> list[list[Obstacle]]:
    """For each point, the objects an ideal ring there senses within ``reach``, as (dx, dy, dist) nearest points.

    ``segments`` is the solid's outline, (N, 4) x1 y1 x2 y2 (FloorMap.segments()).
    A point's rays meet only the segments whose box comes within ``reach`` of
    it: the rays of each (point, near segment) pair are cast in one array for
    CHUNK points at a time (numpy's cost is per call more than per element).
    """
    a = np.linspace(-math.pi, math.pi, RAYS, endpoint=False)
    cx, cy = np.cos(a), np.sin(a)
    lo, hi = np.minimum(segments[:, :2], segments[:, 2:]), np.maximum(segments[:, :2], segments[:, 2:])
    out: list[list[Obstacle]] = []
    for chunk in np.array_split(points, max(1, math.ceil(len(points) / CHUNK))):
        x, y = chunk[:, :1], chunk[:, 1:]
        at, seg = np.nonzero((lo[:, 0] <= x + reach) & (hi[:, 0] >= x - reach)
                             & (lo[:, 1] <= y + reach) & (hi[:, 1] >= y - reach))  # the pairs, point by point
        x1, y1, x2, y2 = segments[seg].T
        ex, ey = x2 - x1, y2 - y1
        dx, dy = x1 - x[at, 0], y1 - y[at, 0]
        den = cx * ey[:, None] - cy * ex[:, None]  # (pairs, rays)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (dx * ey - dy * ex)[:, None] / den
            u = (dx[:, None] * cy - dy[:, None] * cx) / den
        hit = np.where((t > 0) & (u >= 0) & (u <= 1) & np.isfinite(t), t, np.inf)
        first = np.full((len(chunk), RAYS), np.inf)  # each ray's nearest hit; none for a point with no segment near
        if len(at):
            starts = np.flatnonzero(np.r_[True, at[1:] != at[:-1]])
            first[at[starts]] = np.minimum.reduceat(hit, starts, axis=0)
        at, ray = np.nonzero(first < reach)  # the rays that hit, point by point
        d = first[at, ray]
        rings: list[list[Point | None]] = [[None] * RAYS for _ in range(len(chunk))]
        for k, r, hx, hy in zip(at.tolist(), ray.tolist(), (x[at, 0] + d * cx[ray]).tolist(),
                                (y[at, 0] + d * cy[ray]).tolist()):
            rings[k][r] = (hx, hy)
        out += [nearest(objects(ring, 2 * radius), px, py) for (px, py), ring in zip(chunk.tolist(), rings)]
    return out


class Field:
    """One map's avoidance field, worked out where a plan asks and remembered (a patrol asks the same again)."""

    def __init__(self, floor_map: Any, radius: float) -> None:
        self.segments, self.clearance, self.radius = floor_map.segments(), floor_map.clearance, radius
        self._memo: dict[tuple[float, float, float, float], tuple[float, float]] = {}

    def push(self, x: float, y: float, sphere: float, safety_margin: float) -> tuple[float, float]:
        """The avoidance's vector at (x, y), at gain 1."""
        return self.pushes([(x, y)], sphere, safety_margin)[0]

    def pushes(self, points: Sequence[Point], sphere: float, safety_margin: float) -> list[tuple[float, float]]:
        """The avoidance's vector at each point, at gain 1; those not remembered yet are sensed in one batch."""
        keys = [(round(x, 2), round(y, 2), sphere, safety_margin) for x, y in points]  # a cm: finer than the field
        new: dict[tuple[float, float, float, float], Point] = {}  # each new key from the first point asking
        for key, point in zip(keys, points):
            if key not in self._memo:
                new.setdefault(key, point)
        if new:
            seen = sensed(self.segments, np.array(list(new.values())), sphere + safety_margin, self.radius)
            self._memo.update((key, _repulsion(s, sphere, safety_margin)) for key, s in zip(new, seen))
        return [self._memo[key] for key in keys]

    def held_back(self, waypoints: Sequence[Point], crossings: Sequence[tuple[Any, float]], avoidance: Avoidance,
                  step: float) -> list[Any]:
        """The passages of a plan the avoidance holds the robot back from: somewhere before each (after the one
        before), sampled every ``step`` metres, the field pushes back along the path at least as hard as
        MoveToGoal pulls. ``crossings`` pairs each passage with the path length at which it is crossed.

        Only points where the nearest object pushes more than half as hard as it can are looked at: farther out
        every object pushes less, and more than two would have to line up against the path.
        """
        sphere, margin = avoidance.sphere, avoidance.safety_margin
        pts, along, tangent = [], [], []
        done = 0.0
        for (x0, y0), (x1, y1) in zip(waypoints, waypoints[1:]):
            length = math.hypot(x1 - x0, y1 - y0)
            if length < 1e-9:
                continue
            n = max(1, math.ceil(length / step))
            for k in range(n):
                pts.append((x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n))
                along.append(done + length * k / n)
                tangent.append(((x1 - x0) / length, (y1 - y0) / length))
            done += length
        if not pts:
            return []
        near = self.clearance(np.asarray(pts)) < margin + sphere / 2  # the path is outside the solid
        close = [k for k, c in enumerate(near) if c]
        held: list[Any] = []
        for k, (vx, vy) in zip(close, self.pushes([pts[k] for k in close], sphere, margin)):
            s, (tx, ty) = along[k], tangent[k]
            if avoidance.gain * -(vx * tx + vy * ty) >= avoidance.pull:
                ahead = next((q for q, at in crossings if at >= s), None)
                if ahead is not None and ahead not in held:
                    held.append(ahead)
        return held
