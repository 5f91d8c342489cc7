"""The drive: how fast the robot follows its assemblage's vector (MissionLab's DRIVE actuator).

MissionLab's DRIVE multiplies the motor vector by ``base_vel`` and clips it to
``max_vel``; in cautious mode, while the robot is inside a safety margin (an
avoidance's "infinite" repulsion), it clips to ``cautious_vel`` instead. A
mission gives the same three with its drive settings (``base_speed``,
``max_speed``, ``cautious_speed``: docs/language.md); what it leaves out is
missionctl's default. Every speed is clamped to the robot's own top speed (a
Nomad 200's 0.5 m/s), here and nowhere else.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from missionctl import platform

Vector = tuple[float, float]

#: the speed a unit motor vector is driven at (m/s) when the mission does not say: calibration, chosen so that
#: a lone MoveToGoal keeps 10 % below the Nomad's top speed and the avoidance has speed left to add
BASE_SPEED = 0.45
#: the top speed when the mission does not say: the Nomad 200's own
MAX_SPEED = platform.MAX_SPEED


@dataclass(frozen=True)
class Speeds:
    """One tick's drive: base (m/s per unit of vector), top and cautious (m/s; None: not cautious)."""

    base: float
    top: float
    cautious: float | None = None


@functools.lru_cache(maxsize=64)
def speeds(base: float, top: float, cautious: float | None, robot_top: float) -> Speeds:
    """The drive a mission asks for, within what the robot can do (no speed below 0 or above ``robot_top``).

    Asked every tick with what are mostly the same numbers: remembered (a Speeds is frozen).
    """
    def within(v: float) -> float:
        return min(max(v, 0.0), robot_top)

    return Speeds(max(base, 0.0), within(top), None if cautious is None else within(cautious))


def velocity(v: Vector, s: Speeds, inside_margin: bool) -> Vector:
    """The world-frame velocity (m/s) for motor vector ``v``: scaled by the base speed, clipped to the top speed,
    or to the cautious speed while inside a safety margin."""
    vx, vy = v[0] * s.base, v[1] * s.base
    limit = s.cautious if inside_margin and s.cautious is not None else s.top
    speed = math.hypot(vx, vy)
    if speed > limit:
        return (vx * limit / speed, vy * limit / speed) if speed > 0 else (0.0, 0.0)
    return vx, vy
