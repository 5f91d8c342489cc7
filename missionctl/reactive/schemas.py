"""Primitive motor schemas, with MissionLab's mathematics.

Each schema maps what the robot senses to one velocity vector in the world
frame (the robot's believed frame); an assemblage sums them, weighted
(cooperative coordination). Vectors are plain ``(x, y)`` tuples: a schema runs
every tick, and a 2-vector is cheaper in Python than in numpy.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from typing import NamedTuple, Protocol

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


class SeenObject(NamedTuple):
    """An object in sight (an overlay OBJECT): its class, and its nearest point in robot-centred coordinates
    (world axes) with that point's distance from the robot's centre."""

    cls: str
    dx: float
    dy: float
    distance: float


class Situation(Protocol):
    """What the schemas read: the believed pose, the sensed obstacles and the objects in sight."""

    x: float
    y: float
    theta: float
    obstacles: Sequence[Obstacle]
    objects: Sequence[SeenObject]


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
    return _repulsion(s.obstacles, sphere, safety_margin)


def _repulsion(points: Sequence[tuple[float, float, float]], sphere: float, safety_margin: float) -> Vector:
    """AVOID_OBJECTS' sum over (dx, dy, dist) points: see ``avoid_static_obstacles``."""
    vx = vy = 0.0
    reach = safety_margin + sphere
    for dx, dy, dist in points:
        if dist >= reach or dist <= 1e-9:  # at reach the magnitude is 0 (and sphere = 0 never divides)
            continue
        mag = AVOID_INFINITY if dist < safety_margin else (sphere - (dist - safety_margin)) / sphere
        vx -= mag * dx / dist
        vy -= mag * dy / dist
    return vx, vy


def inside_margin(points: Sequence[tuple[float, ...]], safety_margin: float) -> bool:
    """Whether some point is nearer than the safety margin: the avoidance is "infinite" (MissionLab's cautious
    mode slows down then). Points are (dx, dy, dist) or SeenObjects; the distance is the last field."""
    return any(p[-1] < safety_margin for p in points)


def _of_class(s: Situation, cls: str) -> list[tuple[float, float, float]]:
    return [(o.dx, o.dy, o.distance) for o in s.objects if o.cls == cls]


def move_to_object(s: Situation, cls: str) -> Vector:
    """MissionLab's MoveToObject: a unit vector toward the nearest point of the nearest object of ``cls`` in
    sight (its OBJECT_LOCATION is the closest point); zero when none is in sight."""
    seen = _of_class(s, cls)
    if not seen:
        return (0.0, 0.0)
    dx, dy, d = min(seen, key=lambda o: o[2])
    return (dx / d, dy / d) if d > 1e-6 else (0.0, 0.0)


def avoid_objects(s: Situation, cls: str, sphere: float, safety_margin: float) -> Vector:
    """MissionLab's AVOID_OBJECTS over the objects of ``cls`` in sight (MoveAway, MoveFrom): the repulsion of
    ``avoid_static_obstacles`` from each one's nearest point."""
    return _repulsion(_of_class(s, cls), sphere, safety_margin)


#: MOVE_TO_FREE_SPACE looks at twelve 30 deg sectors around the robot's heading
_SECTORS = 12


def move_to_free_space(s: Situation, horizon: float) -> Vector:
    """MissionLab's MOVE_TO_FREE_SPACE (Wander's Probe): toward the open sector nearest the heading.

    Twelve 30 deg sectors centred on the robot's heading and every 30 deg from it; a sector is closed when
    a sensed point within ``horizon`` lies in it. The open sector fewest steps from straight ahead wins
    (left before right at the same step), with magnitude 1 - steps / 6: 1 straight ahead, 0 straight back.
    All closed: no vector.
    """
    closed = [False] * _SECTORS
    width = 2.0 * math.pi / _SECTORS
    for dx, dy, dist in s.obstacles:
        if dist < horizon:
            rel = (math.atan2(dy, dx) - s.theta) % (2.0 * math.pi)
            closed[int((rel + width / 2) // width) % _SECTORS] = True
    half = _SECTORS // 2
    for step in range(half + 1):
        for sector in ((step, -step) if 0 < step < half else (step,)):
            if not closed[sector % _SECTORS]:
                a = s.theta + sector * width
                mag = 1.0 - step / half
                return (mag * math.cos(a), mag * math.sin(a))
    return (0.0, 0.0)


def jamb_push(width: float, sphere: float, safety_margin: float, gain: float = 1.0) -> float:
    """The strongest push back the two jambs of a door give a robot driving head-on down its middle.

    Each jamb is one object (perception.py) at half the width to the side; as
    the robot closes in, its repulsion turns from backward to sideways, so the
    push back peaks some way in front of the door. Against MoveToGoal's unit
    pull this says whether an avoidance lets the robot through a door at all:
    inf when the door is no wider than twice the safety margin.
    """
    half = width / 2
    if half <= safety_margin:
        return math.inf
    best = 0.0
    for k in range(1, 401):
        f = (safety_margin + sphere) * k / 400  # how far in front of the door
        d = math.hypot(half, f)
        if d < safety_margin + sphere:
            best = max(best, 2 * gain * (sphere - (d - safety_margin)) / sphere * f / d)
    return best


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


def stop(s: Situation, *_: object) -> Vector:
    """No motion (whatever the arguments: SetPose's are the executive's)."""
    return (0.0, 0.0)
