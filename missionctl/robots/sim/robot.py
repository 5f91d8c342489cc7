"""``SimRobot``: the simulated Nomad 200 behind the Robot interface the executive drives.

The executive's velocity vector is turned into synchro-drive commands with
the robot's *believed* heading (synchro.py), exactly as on the real robot, and
those commands move the *true* body: this is how odometry error becomes a
real-world error, the paper's failure mode.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from missionctl.robots.base import OperatorInput, Percepts, Robot
from missionctl.robots.sim.sonar import BEARINGS
from missionctl.robots.sim.world import World
from missionctl.robots.synchro import steer_command

_DAY = 24 * 3600.0


class SimRobot(Robot):
    """A Robot whose body, sensors and surroundings are a ``World``.

    Besides the scenario's own events, ``operator`` (the console) may tell the
    robot things while it runs, as a person at the real robot's GUI would; its
    sounds are made in the world. ``on_tick`` is called in the simulation's
    thread after every tick, with the world: a pace holds simulated time to the
    wall clock there, and the console looks at the world's people and sounds.
    """

    sonar_bearings = BEARINGS

    def __init__(self, world: World, tick: float = 0.1, clock: float = 0.0, *,
                 operator: OperatorInput | None = None, on_tick: Callable[[World], None] | None = None):
        self.world = world
        self.tick = tick
        self.radius = world.body.radius
        self.max_speed = world.body.max_speed
        self.operator = operator
        self.on_tick = on_tick
        self._clock = clock
        self._command = (0.0, 0.0)
        self._closed = False

    def sense(self) -> Percepts:
        """The percepts of this tick: sonar and truth from the true pose, the belief from odometry.

        The sonar readings, with the infrared's merged in below 15 in as on the robot, come with the believed
        pose of the instant the ring fired (``sonar_pose``).
        """
        w = self.world
        told = self.operator.poll(w.t) if self.operator is not None else []
        for e in told:
            if e.kind == "sound" and e.place is not None and e.value is not None:
                w.make_sound(e.place, e.value)
        heard = w.hearing()
        bx, by, bth = w.odometry_pose
        if heard is None:
            level, bearing, source = 0.0, 0.0, None
        else:
            level, bearing = heard.level, heard.bearing
            source = (bx + heard.distance * math.cos(bth + bearing), by + heard.distance * math.sin(bth + bearing))
        return Percepts(
            t=w.t, clock=(self._clock + w.t) % _DAY, pose=(bx, by, bth), sonar=w.ranges(), sonar_pose=w.sonar_pose,
            bumped=w.bumped(), sound_level=level, sound_bearing=bearing, sound_source=source,
            nearest_person=w.nearest_person(), objects=w.objects_in_sight(), events=w.pop_events() + told,
            localizing=w.localizing,
            true_pose=w.true_pose)

    def drive(self, vx: float, vy: float, full_speed: float | None = None) -> None:
        if not self._closed:
            self._command = steer_command(vx, vy, self.world.odometry_pose[2], full_speed=full_speed)

    def say(self, text: str) -> None:
        self.world.hear(text)

    def stop(self) -> None:
        self._command = (0.0, 0.0)

    def advance(self) -> float:
        """One tick of simulated time with the last drive command (the motors decelerate after ``stop``)."""
        self.world.step(self.tick, *self._command)
        if self.on_tick is not None:
            self.on_tick(self.world)
        return self.world.t

    def set_pose(self, pose: tuple[float, float, float]) -> None:
        self.world.set_pose(pose)

    def localize(self) -> None:
        self.world.localize()

    def close(self) -> None:
        self.stop()
        self._closed = True
