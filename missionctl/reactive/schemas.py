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

#: magnitude of the repulsion inside an obstacle's safety margin: it must dominate everything
AVOID_INSIDE_GAIN = 1000.0


class Obstacle(NamedTuple):
    """A sensed obstacle point: offset from the robot's centre (world axes) and its gap from the robot's skin."""

    dx: float
    dy: float
    gap: float  # distance from the robot's surface, m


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
    """Repulsion from each sensed point, summed.

    With R = obstacle radius (0 for a sensed point) + safety margin: inside R the
    magnitude is AVOID_INSIDE_GAIN; from R to R + sphere it falls linearly from 1
    to 0; beyond, nothing. The direction is away from the obstacle.
    """
    vx = vy = 0.0
    reach = safety_margin + sphere
    for dx, dy, gap in s.obstacles:
        if gap >= reach:
            continue
        mag = AVOID_INSIDE_GAIN if gap < safety_margin else (sphere - (gap - safety_margin)) / sphere
        n = math.hypot(dx, dy)
        if n > 1e-9:
            vx -= mag * dx / n
            vy -= mag * dy / n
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
