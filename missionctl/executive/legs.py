"""Legs of a planned state: the waypoints the planner filled in, driven one by one.

Each leg runs the state's assemblage with the leg's waypoint as the goal; the
next leg starts when the AtGoal of this one fires. The state's goal counts as
reached only at the final waypoint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

Point = tuple[float, float]


@dataclass
class Legs:
    """Waypoints (start excluded) and the leg being driven."""

    waypoints: list[Point]
    tolerance: float = 0.5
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

    def follow(self, x: float, y: float) -> bool:
        """Move on to the next leg if this one's waypoint is reached; True if the leg changed."""
        if self.leg < len(self.waypoints) - 1 and math.hypot(self.waypoint[0] - x, self.waypoint[1] - y) <= self.tolerance:
            self.leg += 1
            return True
        return False

    def remaining(self, x: float, y: float) -> float:
        """Distance still to go along the plan."""
        wx, wy = self.waypoint
        return math.hypot(wx - x, wy - y) + self._suffix[self.leg]
