"""Obstacle perception for the motor schemas: range readings placed in the world and grouped into objects.

A ring of range sensors reports, per transducer, the distance of the first
echo. Each reading is placed from the believed pose the ring fired from (the
robot moves and turns between firings) and given relative to where the robot
believes it is now. Readings of neighbouring transducers that lie less than
the robot's width apart come from one object as far as the robot is
concerned (it cannot pass between them), so they are grouped, and each
object counts once, at its nearest point: MissionLab's AVOID_OBJECTS sums
over objects, taking each one's closest point. Without the grouping an
object's push would grow with the number of transducers that happen to hear
it (a door's two jambs, heard by six readings, would hold the robot back
three times as hard as by two).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence

from missionctl.events import Point, Pose
from missionctl.reactive.schemas import Obstacle


def echo_points(ranges: Sequence[float], bearings: Sequence[tuple[float, float]], fired_from: Pose,
                radius: float, reach: float) -> list[Point | None]:
    """Each reading as a point in the world, in ring order; None where there is no echo.

    ``bearings`` are the transducers' unit vectors in the robot frame; a reading
    is the distance from the transducer on the rim, so the point is ``radius +
    range`` out along it from the pose the ring fired from.
    """
    sx, sy, sth = fired_from
    c0, s0 = math.cos(sth), math.sin(sth)
    out: list[Point | None] = []
    for r, (cb, sb) in zip(ranges, bearings):
        if r < reach:
            d = radius + r
            out.append((sx + d * (c0 * cb - s0 * sb), sy + d * (s0 * cb + c0 * sb)))
        else:
            out.append(None)
    return out


def objects(points: Sequence[Point | None], gap: float) -> list[list[Point]]:
    """The objects: runs of neighbouring readings (round the ring) less than ``gap`` apart.

    Where they are does not depend on where the robot is now, so this is worked
    out once a firing; ``nearest`` then finds each object's point nearest the robot.
    Only the readings with an echo are walked (a ring is mostly silent).
    """
    n = len(points)
    present = [(i, p) for i, p in enumerate(points) if p is not None]
    if not present:
        return []
    joined = [False] * n  # joined[i]: reading i and i + 1 are one object
    hypot = math.hypot
    for i, a in present:
        b = points[(i + 1) % n]
        joined[i] = b is not None and hypot(a[0] - b[0], a[1] - b[1]) < gap
    if all(joined):
        return [[p for _, p in present]]
    start = joined.index(False) + 1  # begin just after a break, so no object is split by the wrap-around
    k = bisect.bisect_left(present, (start,))
    out: list[list[Point]] = []
    run: list[Point] = []
    for i, p in present[k:] + present[:k]:
        run.append(p)
        if not joined[i]:  # the walk ends at the break before start: every run is closed
            out.append(run)
            run = []
    return out


def nearest(objects: Sequence[Sequence[Point]], x: float, y: float) -> list[Obstacle]:
    """Each object at its point nearest the robot at (x, y), relative to it (world axes)."""
    out = []
    hypot = math.hypot
    for points in objects:
        best, far = None, math.inf
        for point in points:
            d = hypot(point[0] - x, point[1] - y)
            if best is None or d < far:
                best, far = point, d
        if best is not None:
            out.append(Obstacle(best[0] - x, best[1] - y, far))
    return out
