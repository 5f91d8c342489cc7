"""Synchro-drive steering: from the executive's velocity vector to (translation, steering) commands.

A Nomad 200 has no lateral motion: its three wheels steer together, so to
follow a world-frame velocity the robot must first turn its wheels toward it.
This is the one place that decision is made, for the simulator and for the
real robot alike, so a mission tuned in simulation steers the same way on the
hardware. Pure functions of their arguments, no state.
"""

from __future__ import annotations

import math

from missionctl.platform import MAX_SPEED, MAX_TURN, MAX_TURN_ACCEL

#: proportional steering gain, 1/s: a 10 deg heading error asks for 15 deg/s
STEER_GAIN = 1.5


def wrap_angle(a: float) -> float:
    """``a`` in [-pi, pi]: the short way round, so the robot never turns 350 degrees for a 10 degree error."""
    return math.remainder(a, 2.0 * math.pi)


def steer_command(vx: float, vy: float, believed_heading: float, max_speed: float = MAX_SPEED,
                  max_turn: float = MAX_TURN, turn_accel: float = MAX_TURN_ACCEL,
                  gain: float = STEER_GAIN, full_speed: float | None = None) -> tuple[float, float]:
    """(trans_v m/s, turn_rate rad/s) that steer toward the world-frame velocity (vx, vy).

    The turn rate is proportional to the heading error, clipped to ``max_turn``
    and to sqrt(2 * turn_accel * |error|), the fastest rate from which the
    steering can still stop at the goal heading without overshooting. With
    ``full_speed`` (the speed of a full-strength command: a lone MoveToGoal at
    the base speed), a weaker command also turns proportionally slower: where
    attraction and repulsion nearly cancel, what is left is a weak, wavering
    vector, mostly Noise, and chasing its direction at the full rate spins the
    robot on the spot (the night patrol of issue 10: heading swings at
    ~40 deg/s, no progress); turning in proportion lets the heading follow the
    vector's average and the robot keep moving. The
    translation is the vector's magnitude clipped to ``max_speed`` and scaled
    by max(0, cos(error))^2: the robot does not drive while facing away, and at
    45 deg off it goes at half speed, so a robot turning onto its next leg does
    not carry on far along its old heading (with cos alone, 71 %: on the night
    patrol it overshot into a doorway beside each pillar gap, 15 contacts in
    7 km; with cos squared none).
    ``believed_heading`` is the robot's own estimate, so on a robot with
    odometry error the true path deviates exactly as much as the belief is off.
    """
    speed = math.hypot(vx, vy)
    if speed < 1e-9:
        return 0.0, 0.0
    err = wrap_angle(math.atan2(vy, vx) - believed_heading)
    cap = max_turn if full_speed is None else max_turn * min(1.0, speed / full_speed)
    rate = min(cap, gain * abs(err), math.sqrt(2.0 * turn_accel * abs(err)) * 0.9)
    return min(speed, max_speed) * max(0.0, math.cos(err)) ** 2, math.copysign(rate, err)
