"""World steps per second (sense + move) of the built-in simulator, in a small and a 160-room office.

The robot patrols its wing's corridor end to end (steered by the same
synchro-drive law as in missions, along the corridor's centre line) past a
standing and a walking person, so a step does everything a mission step does:
a sonar firing, odometry, people, collision checks, bumpers, hearing and
person detection. The metres driven are printed: a robot stuck against a
person would only measure a standing robot, whose sonar is not cast again.

Baseline, measured in the same run: the same world with the spatial prefilter
switched off (one grid cell holding every wall edge), which is what a
simulator without one pays; it grows with the building while the grid stays
flat. Target: >= 20,000 steps/s on one core.
"""

from __future__ import annotations

import math
import time

import numpy as np

from missionctl.deliberative.floormap import FloorMap
from missionctl.deliberative.generate import office
from missionctl.deliberative.loaders import load_map
from missionctl.resources import data_dir
from missionctl.robots.sim import SimRobot, World
from missionctl.robots.sim.grid import SegmentGrid, grid_for
from missionctl.robots.sim.odometry import OdometryModel
from missionctl.robots.sim.people import Person

STEPS = 20_000


def patrol(floor_map: FloorMap, grid: SegmentGrid, steps: int) -> tuple[float, float]:
    """(steps per second, metres driven) of sense + drive + advance along the corridor, back and forth."""
    west, east = floor_map.places["corridor_w"], floor_map.places["corridor_e"]
    mid = (west.x + east.x) / 2
    # a person standing by the north wall, one walking by the south wall: both clear of the robot's lane
    people = [Person("standing", ((mid, west.y + 0.7),)),
              Person("walking", ((west.x + 2, west.y - 0.65), (east.x - 2, west.y - 0.65)), speed=0.8)]
    # no heading error: without the executive's obstacle avoidance a drifting robot would end against a wall
    odometry = OdometryModel(distance_sigma=0.01, heading_sigma=0.0)
    robot = SimRobot(World(floor_map, (west.x + 1, west.y, 0.0), seed=1, people=people, grid=grid,
                           odometry=odometry))
    ends = (east.x - 1, west.x + 1)
    leg = 0
    driven = 0.0
    start = time.process_time()
    for _ in range(steps):
        p = robot.sense()
        x, y, _ = p.true_pose  # steered on the truth: this measures the world, not the robot's navigation
        if abs(ends[leg] - x) < 0.5:
            leg = 1 - leg
        # toward a point 1 m ahead on the corridor's centre line: the robot keeps its lane, turns on the spot
        robot.drive(math.copysign(1.0, ends[leg] - x), west.y - y)
        robot.advance()
        driven += math.dist((x, y), robot.world.true_pose[:2])
    return steps / (time.process_time() - start), driven


def numpy_call_us() -> float:
    """What one small numpy operation costs on this machine now: the unit the sonar's cost is made of."""
    a = np.zeros(16)
    start = time.process_time()
    for _ in range(100_000):
        np.add(a, a)
    return (time.process_time() - start) * 10


def main() -> None:
    shipped = data_dir("maps") / "office.yaml"
    small = load_map(shipped) if shipped.exists() else office(14, seed=3)
    big = office(160)
    print(f"world steps per second (sense + move), {STEPS} steps each, one core (process time)")
    print(f"this machine, this run: one small numpy operation = {numpy_call_us():.2f} us")
    print(f"{'map':<28}{'edges':>7}{'grid':>12}{'no prefilter':>15}{'driven (m)':>12}")
    for label, fm in ((f"{small.name} ({'maps/office.yaml' if shipped.exists() else 'generated'})", small),
                      ("office160 (160 rooms)", big)):
        grid = grid_for(fm)
        brute = SegmentGrid(fm.segments(), fm.solid, cell=1e4, reach=1e4, cylinders=fm.cylinders)
        fast, driven = patrol(fm, grid, STEPS)
        slow, _ = patrol(fm, brute, STEPS // 100)  # slow: every edge, vertex and path test on every cast
        print(f"{label:<28}{len(fm.segments()):>7}{fast:>12,.0f}{slow:>15,.0f}{driven:>12,.0f}")


if __name__ == "__main__":
    main()
