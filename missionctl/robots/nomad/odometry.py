"""The Nomad's registers in SI, and the frame change from its odometry to the map.

The robot counts in 1/10 inch and 1/10 degree from wherever it was switched
on (or zeroed); the executive believes in metres and radians in the map's
frame. The believed pose is the start pose composed with the motion the
configuration registers report since the first reading.
"""

from __future__ import annotations

import math

from missionctl.robots.base import Pose
from missionctl.robots.synchro import wrap_angle

TENTH_INCH = 0.00254  # m
TENTH_DEG = math.pi / 1800.0  # rad
INCH = 0.0254  # m


def to_tenth_inch(metres: float) -> int:
    return round(metres / TENTH_INCH)


def to_tenth_deg(radians: float) -> int:
    return round(radians / TENTH_DEG)


def registers_pose(x: int, y: int, steer: int) -> Pose:
    """Configuration registers (1/10 in, 1/10 in, 1/10 deg) as a pose in metres and radians."""
    return (x * TENTH_INCH, y * TENTH_INCH, steer * TENTH_DEG)


def compose(a: Pose, b: Pose) -> Pose:
    """Pose b, given in a's frame, expressed in the frame a is given in."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap_angle(a[2] + b[2]))


def relative(a: Pose, b: Pose) -> Pose:
    """Pose b expressed in a's frame (the inverse of ``compose``)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, wrap_angle(b[2] - a[2]))


class OdometryFrame:
    """Maps the robot's register pose into the map, anchored at the start pose."""

    def __init__(self, start: Pose, first_reading: Pose):
        self.start = start
        self.anchor = first_reading

    def believe(self, reading: Pose) -> Pose:
        return compose(self.start, relative(self.anchor, reading))
