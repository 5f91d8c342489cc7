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


def sensed(segments: np.ndarray, points: np.ndarray, reach: float, radius: float) -> list[list[Obstacle]]:
    """For each point, the objects an ideal ring there senses within ``reach``, as (dx, dy, dist) nearest points.

    ``segments`` is the solid's outline, (N, 4) x1 y1 x2 y2 (FloorMap.segments()).
    """
    a = np.linspace(-math.pi, math.pi, RAYS, endpoint=False)
    cx, cy = np.cos(a), np.sin(a)
    out: list[list[Obstacle]] = []
    for x, y in points:
        near = segments[(np.minimum(segments[:, 0], segments[:, 2]) <= x + reach)
                        & (np.maximum(segments[:, 0], segments[:, 2]) >= x - reach)
                        & (np.minimum(segments[:, 1], segments[:, 3]) <= y + reach)
                        & (np.maximum(segments[:, 1], segments[:, 3]) >= y - reach)]
        if not len(near):
            out.append([])
            continue
        x1, y1, x2, y2 = near.T
        ex, ey = x2 - x1, y2 - y1
        den = cx[:, None] * ey[None] - cy[:, None] * ex[None]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((x1 - x) * ey - (y1 - y) * ex)[None] / den
            u = ((x1 - x)[None] * cy[:, None] - (y1 - y)[None] * cx[:, None]) / den
        t = np.where((t > 0) & (u >= 0) & (u <= 1) & np.isfinite(t), t, np.inf).min(axis=1)
        hits: list[Point | None] = [(x + d * c, y + d * s) if d < reach else None for d, c, s in zip(t, cx, cy)]
        out.append(nearest(objects(hits, 2 * radius), x, y))
    return out


class Field:
    """One map's avoidance field, worked out where a plan asks and remembered (a patrol asks the same again)."""

    def __init__(self, floor_map: Any, radius: float) -> None:
        self.segments, self.solid, self.radius = floor_map.segments(), floor_map.solid, radius
        self._memo: dict[tuple[float, float, float, float], tuple[float, float]] = {}

    def push(self, x: float, y: float, sphere: float, safety_margin: float) -> tuple[float, float]:
        """The avoidance's vector at (x, y), at gain 1."""
        key = (round(x, 2), round(y, 2), sphere, safety_margin)  # a cm: finer than the field changes
        if key not in self._memo:
            seen = sensed(self.segments, np.array([(x, y)]), sphere + safety_margin, self.radius)[0]
            self._memo[key] = _repulsion(seen, sphere, safety_margin)
        return self._memo[key]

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
        import shapely

        near = shapely.distance(self.solid, shapely.points(np.asarray(pts))) < margin + sphere / 2
        held: list[Any] = []
        for (x, y), s, (tx, ty), close in zip(pts, along, tangent, near):
            if not close:
                continue
            vx, vy = self.push(x, y, sphere, margin)
            if avoidance.gain * -(vx * tx + vy * ty) >= avoidance.pull:
                ahead = next((q for q, at in crossings if at >= s), None)
                if ahead is not None and ahead not in held:
                    held.append(ahead)
        return held
