"""The built-in simulator: a Nomad 200 in an office full of people (docs/simulator.md)."""

from missionctl.robots.sim.robot import SimRobot
from missionctl.robots.sim.world import World

__all__ = ["SimRobot", "World"]
