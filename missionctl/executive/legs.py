"""Legs of a planned state: the waypoints the planner filled in, driven one by one.

Each leg runs the state's assemblage with the leg's waypoint as the goal; the
next leg starts when the AtGoal of this one fires. The state's goal counts as
reached only at the final waypoint.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from missionctl.deliberative.exception_manager import Passage
from missionctl.events import Point


@dataclass
class Legs:
    """Waypoints (start excluded) and the leg being driven.

    ``length`` is the whole plan's length from where it was made, and
    ``crossings`` the passages it crosses with the length at which each is
    crossed (exception_manager.Route), so the exception manager can tell which
    passage lies just ahead of the robot.
    """

    waypoints: list[Point]
    tolerance: float = 0.5
    length: float = 0.0
    crossings: tuple[tuple[Passage, float], ...] = ()
    leg: int = 0
    _suffix: list[float] = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        # _suffix[i]: path length from waypoint i to the last one
        self._suffix = [0.0] * len(self.waypoints)
        for i in range(len(self.waypoints) - 2, -1, -1):
            a, b = self.waypoints[i], self.waypoints[i + 1]
            self._suffix[i] = self._suffix[i + 1] + math.dist(a, b)

    @property
    def waypoint(self) -> Point:
        return self.waypoints[self.leg]

    @property
    def goal(self) -> Point:
        return self.waypoints[-1]

    def follow(self, x: float, y: float, sees: Callable[[Point, Point], bool] | None = None) -> bool:
        """Move on to the next leg once this one's AtGoal fires; True if the leg changed.

        A waypoint is usually a corner the path bends round; from 0.5 m short of
        it the straight line to the next one can cut through the wall. So when
        ``sees`` (free line of sight in configuration space) is given, the robot
        keeps closing on the corner until it sees the next waypoint, or is
        within a quarter of the tolerance.
        """
        if self.leg >= len(self.waypoints) - 1:
            return False
        d = math.hypot(self.waypoint[0] - x, self.waypoint[1] - y)
        if d > self.tolerance:
            return False
        if sees is not None and d > self.tolerance / 4 and not sees((x, y), self.waypoints[self.leg + 1]):
            return False
        self.leg += 1
        return True

    def remaining(self, x: float, y: float) -> float:
        """Distance still to go along the plan."""
        wx, wy = self.waypoint
        return math.hypot(wx - x, wy - y) + self._suffix[self.leg]

    def travelled(self, x: float, y: float) -> float:
        """How far along the plan the robot at (x, y) has come."""
        return self.length - self.remaining(x, y)
