"""World steps per second (sense + move) of the built-in simulator, in a small and a 160-room office.

The robot patrols its wing's corridor end to end (steered by the same
synchro-drive law as in missions) past a standing and a walking person, so a
step does everything a mission step does: a sonar firing, odometry, people,
collision checks, bumpers, hearing and person detection.

Baseline, measured in the same run: the same world with the spatial prefilter
switched off (one grid cell holding every wall edge), which is what a
simulator without one pays; it grows with the building while the grid stays
flat. Target: >= 20,000 steps/s on one core.
"""

from __future__ import annotations

import math
import time

import numpy as np

from missionctl.deliberative.generate import office
from missionctl.deliberative.maps import FloorMap, load_map
from missionctl.resources import data_dir
from missionctl.robots.sim import SimRobot, World
from missionctl.robots.sim.grid import SegmentGrid, grid_for
from missionctl.robots.sim.odometry import OdometryModel
from missionctl.robots.sim.people import Person

STEPS = 20_000


def patrol(floor_map: FloorMap, grid: SegmentGrid, steps: int) -> float:
    """Steps per second of sense + drive + advance along the corridor, back and forth."""
    west, east = floor_map.places["corridor_w"], floor_map.places["corridor_e"]
    mid = (west.x + east.x) / 2
    people = [Person("standing", ((mid, west.y + 0.7),)),
              Person("walking", ((west.x + 2, west.y - 0.5), (east.x - 2, west.y - 0.5)), speed=0.8)]
    # no heading error: without the executive's obstacle avoidance a drifting robot would end against a wall
    odometry = OdometryModel(distance_sigma=0.01, heading_sigma=0.0)
    robot = SimRobot(World(floor_map, (west.x + 1, west.y, 0.0), seed=1, people=people, grid=grid,
                           odometry=odometry))
    goals = [(east.x - 1, east.y), (west.x + 1, west.y)]
    leg = 0
    start = time.process_time()
    for _ in range(steps):
        p = robot.sense()
        gx, gy = goals[leg]  # steered on the truth: this measures the world, not the robot's navigation
        dx, dy = gx - p.true_pose[0], gy - p.true_pose[1]
        if math.hypot(dx, dy) < 0.5:
            leg = 1 - leg
        robot.drive(dx, dy)
        robot.advance()
    return steps / (time.process_time() - start)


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
    print(f"{'map':<28}{'edges':>7}{'grid':>12}{'no prefilter':>15}")
    for label, fm in ((f"{small.name} ({'maps/office.yaml' if shipped.exists() else 'generated'})", small),
                      ("office160 (160 rooms)", big)):
        grid = grid_for(fm)
        brute = SegmentGrid(fm.segments(), fm.solid, cell=1e4, reach=1e4)
        fast = patrol(fm, grid, STEPS)
        slow = patrol(fm, brute, STEPS // 10)
        print(f"{label:<28}{len(fm.segments()):>7}{fast:>12,.0f}{slow:>15,.0f}")


if __name__ == "__main__":
    main()
