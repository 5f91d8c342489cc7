"""The Nomad 200's body: synchro-drive kinematics with speed and acceleration limits, and its bumper ring.

A synchro-drive turns all three wheels together, so the body moves along its
heading at the translation speed while the heading turns at the steering
rate; it cannot move sideways. Commands are targets: the velocities approach
them no faster than the acceleration limits allow, as the Nomad's motor
controllers do. Nothing passes through walls or people: a move that would
overlap a solid stops at first contact (found by conservative advancement
along the move, to 0.1 mm) and, as a bumper hit does on the real robot, stops both
motors.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from missionctl.platform import MAX_ACCEL, MAX_SPEED, MAX_TURN, MAX_TURN_ACCEL, RADIUS
from missionctl.robots import synchro

BUMPERS = 20
#: bumper i is centred on bearing i * 18 deg of the robot frame
BUMPER_BEARINGS = tuple(i * 2.0 * math.pi / BUMPERS for i in range(BUMPERS))
#: a bumper closes when a solid is this close to the robot's rim (its travel), m
BUMPER_TRAVEL = 0.005
#: the longest stretch integrated at once: 5 cm at full speed, far less than a wall is thick
MAX_SUBSTEP = 0.1
_ADVANCES = 8  # steps toward a contact; head-on it is reached in one
_CONTACT = 1e-4  # m: closer than this is touching


def _ramp(current: float, target: float, change: float) -> float:
    """``current`` moved toward ``target`` by at most ``change``."""
    if target > current + change:
        return current + change
    if target < current - change:
        return current - change
    return target


class SynchroBody:
    """The true state of the robot: pose and velocities.

    ``clearance(x, y)`` is the world's answer to "how far can the robot's rim
    be from every solid with its centre at (x, y)" (negative when it would
    overlap); the body asks it only for the points it moves to.
    """

    def __init__(self, x: float, y: float, theta: float, radius: float = RADIUS,
                 max_speed: float = MAX_SPEED, max_turn: float = MAX_TURN,
                 accel: float = MAX_ACCEL, turn_accel: float = MAX_TURN_ACCEL):
        self.x, self.y, self.theta = x, y, theta
        self.v = 0.0  # translation, m/s
        self.w = 0.0  # steering, rad/s
        self.radius = radius
        self.max_speed, self.max_turn = max_speed, max_turn
        self.accel, self.turn_accel = accel, turn_accel

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.theta)

    def step(self, dt: float, trans_v: float, turn_rate: float,
             clearance: Callable[[float, float], float]) -> tuple[float, float]:
        """Drive for ``dt`` seconds toward the commanded velocities; return (distance, turn) actually made."""
        if dt <= MAX_SUBSTEP:
            return self._substep(dt, trans_v, turn_rate, clearance)
        moved = turned = 0.0
        n = math.ceil(dt / MAX_SUBSTEP - 1e-9)
        for _ in range(n):
            ds, dth = self._substep(dt / n, trans_v, turn_rate, clearance)
            moved += ds
            turned += dth
        return moved, turned

    def _substep(self, h: float, trans_v: float, turn_rate: float,
                 clearance: Callable[[float, float], float]) -> tuple[float, float]:
        v0, w0 = self.v, self.w
        target_v = max(-self.max_speed, min(self.max_speed, trans_v))
        target_w = max(-self.max_turn, min(self.max_turn, turn_rate))
        self.v = _ramp(v0, target_v, self.accel * h)
        self.w = _ramp(w0, target_w, self.turn_accel * h)
        ds = 0.5 * (v0 + self.v) * h
        dth = 0.5 * (w0 + self.w) * h
        heading = self.theta + 0.5 * dth
        self.theta = synchro.wrap_angle(self.theta + dth)
        if ds == 0.0:
            return 0.0, dth
        dx, dy = ds * math.cos(heading), ds * math.sin(heading)
        if clearance(self.x + dx, self.y + dy) >= 0.0:
            self.x += dx
            self.y += dy
            return ds, dth
        # conservative advancement: the gap is 1-Lipschitz, so moving by it never overshoots the contact
        length, done, gap = abs(ds), 0.0, clearance(self.x, self.y)
        for _ in range(_ADVANCES):
            if gap <= _CONTACT:
                break
            done = min(1.0, done + gap / length)
            gap = clearance(self.x + done * dx, self.y + done * dy)
            if gap < 0.0:  # numerically past it: back off to the last free point
                done -= _CONTACT / length
                break
        lo = max(0.0, done)
        self.x += lo * dx
        self.y += lo * dy
        self.v = self.w = 0.0  # the bumper stops the motors
        return lo * ds, dth
