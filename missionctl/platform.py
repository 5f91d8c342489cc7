"""The robot the missions are written for, a Nomad 200: its size and motion limits, with one owner each.

The planner grows walls by the radius, the simulator's body and sensors sit on
it, the drivers clip commands to the limits, and the compiler warns of speeds
beyond them; all of them read these. The limits are what the Nomad drivers of
the Ndirect protocol set (SP 200, 450; AC 200, 300, in 1/10 in and 1/10 deg).
"""

from __future__ import annotations

import math

#: the Nomad 200's radius (9 in), m
RADIUS = 0.23
MAX_SPEED = 0.5  # m/s (SP 200 = 20 in/s = 0.51 m/s)
MAX_TURN = math.radians(45.0)  # rad/s (SP 450)
MAX_ACCEL = 0.5  # m/s^2 (AC 200 = 20 in/s^2 = 0.51 m/s^2)
MAX_TURN_ACCEL = math.radians(30.0)  # rad/s^2 (AC 300)
