"""Primitive motor schemas, with MissionLab's mathematics.

Each schema maps what the robot senses to one velocity vector in the world
frame (the robot's believed frame); an assemblage sums them, weighted
(cooperative coordination). Vectors are plain ``(x, y)`` tuples: a schema runs
every tick, and a 2-vector is cheaper in Python than in numpy.
"""

from __future__ import annotations

import math
import random
from typing import NamedTuple, Protocol, Sequence

Vector = tuple[float, float]

#: MissionLab's GT_INFINITY: the magnitude of the repulsion from a point inside the safety margin. Large and
#: finite: it dominates every other schema (the assemblage's sum is clipped to the robot's top speed anyway),
#: and two such points on opposite sides still cancel instead of giving inf - inf.
AVOID_INFINITY = 1000.0


class Obstacle(NamedTuple):
    """A sensed obstacle point in robot-centred coordinates (world axes), and its distance from the robot's centre.

    ``distance`` is ``hypot(dx, dy)``, MissionLab's ``dist = len_2d(pt)``: carried because every schema needs it.
    """

    dx: float
    dy: float
    distance: float  # from the robot's centre, m


class Situation(Protocol):
    """What the schemas read: the believed position and the sensed obstacles."""

    x: float
    y: float
    obstacles: Sequence[Obstacle]


def move_to_goal(s: Situation, goal: tuple[float, float]) -> Vector:
    """Unit vector from the robot toward the goal; zero at the goal."""
    dx, dy = goal[0] - s.x, goal[1] - s.y
    d = math.hypot(dx, dy)
    return (dx / d, dy / d) if d > 1e-6 else (0.0, 0.0)


def avoid_static_obstacles(s: Situation, sphere: float, safety_margin: float) -> Vector:
    """MissionLab's AVOID_OBJECTS (MacKenzie, 1995): a repulsion from each sensed point, summed.

    ``dist`` is measured from the robot's centre to the point, as in MissionLab: nearer than
    ``safety_margin`` the magnitude is AVOID_INFINITY; from ``safety_margin`` to ``safety_margin + sphere``
    it is ``(sphere - (dist - safety_margin)) / sphere``, falling from 1 to 0; beyond, nothing. The
    direction is away from the point. A margin that should keep the robot's skin some gap from obstacles
    is that gap plus the robot's radius.
    """
    vx = vy = 0.0
    reach = safety_margin + sphere
    for dx, dy, dist in s.obstacles:
        if dist >= reach or dist <= 1e-9:  # at reach the magnitude is 0 (and sphere = 0 never divides)
            continue
        mag = AVOID_INFINITY if dist < safety_margin else (sphere - (dist - safety_margin)) / sphere
        vx -= mag * dx / dist
        vy -= mag * dy / dist
    return vx, vy


class Noise:
    """A random unit direction, held for ``persistence`` ticks, so the robot wanders out of local minima."""

    def __init__(self, rng: random.Random) -> None:
        self._rng = rng
        self._held = (0.0, 0.0)
        self._left = 0

    def __call__(self, s: Situation, persistence: float) -> Vector:
        if self._left <= 0:
            a = self._rng.uniform(-math.pi, math.pi)
            self._held = (math.cos(a), math.sin(a))
            self._left = max(1, int(round(persistence)))
        self._left -= 1
        return self._held


def stop(s: Situation) -> Vector:
    """No motion."""
    return (0.0, 0.0)
