"""The executive's obstacle points: each echo placed with the believed pose the ring fired from."""

from __future__ import annotations

import math

import numpy as np
import pytest

from missionctl.deliberative.maps import map_from_dict
from missionctl.executive.executive import Context
from missionctl.executive.monitor import ProcessMonitor
from missionctl.robots.sim import SimRobot, World

# a 6 x 4 m room: inner faces at x = 0.1 and 5.9, y = 0.1 and 3.9
ROOM = {"walls": [{"points": [[0, 0], [6, 0], [6, 4], [0, 4], [0, 0]], "thickness": 0.2}]}


def points_after(robot: SimRobot, ticks: int, trans: float, turn: float) -> list[list[tuple[float, float]]]:
    """The obstacle points in the world frame (believed position + offset) on each of ``ticks`` ticks."""
    context = Context({}, None, ProcessMonitor())
    out = []
    for _ in range(ticks):
        p = robot.sense()
        context.update(p, robot.radius, robot.sonar_bearings)
        out.append([(context.x + o.dx, context.y + o.dy) for o in context.obstacles])
        robot.world.step(robot.tick, trans, turn)
    return out


@pytest.mark.parametrize("trans, turn", [(0.0, math.radians(45)), (0.5, 0.0), (0.4, math.radians(-30))],
                         ids=["turning in place", "driving past a wall", "driving and turning"])
def test_obstacle_points_stay_put_in_the_world_between_two_firings(trans, turn):
    world = World(map_from_dict(ROOM), (1.5, 1.0, 0.3), noise=False, sonar_period=2.0)
    robot = SimRobot(world)
    for _ in range(20):  # up to speed; the ring fires at t = 2 s
        world.step(robot.tick, trans, turn)
    start = world.true_pose
    ticks = points_after(robot, 20, trans, turn)  # t = 2.0 .. 3.9 s: one firing's readings
    assert len(ticks[0]) >= 4
    for later in ticks[1:]:
        assert np.array(later) == pytest.approx(np.array(ticks[0]), abs=1e-9)
    moved = math.dist(world.true_pose[:2], start[:2]) + abs(world.true_pose[2] - start[2])
    assert moved > 0.5  # the robot did move (the points would have moved with a per-tick placement)


def test_obstacle_points_are_relative_to_the_robot_where_it_is_now():
    world = World(map_from_dict(ROOM), (1.5, 1.0, 0.3), noise=False, sonar_period=2.0)
    robot = SimRobot(world)
    for _ in range(20):
        world.step(0.1, 0.5, 0.0)  # the ring fires at t = 2 s
    context = Context({}, None, ProcessMonitor())
    p0 = robot.sense()
    context.update(p0, robot.radius, robot.sonar_bearings)
    at_firing = [(o.dx, o.dy) for o in context.obstacles]
    for _ in range(3):
        world.step(0.1, 0.5, 0.0)
    p = robot.sense()
    context.update(p, robot.radius, robot.sonar_bearings)
    dx, dy = p.pose[0] - p0.pose[0], p.pose[1] - p0.pose[1]
    assert math.hypot(dx, dy) > 0.1
    assert np.array([(o.dx, o.dy) for o in context.obstacles]) == pytest.approx(
        np.array([(a - dx, b - dy) for a, b in at_firing]))


def test_a_localization_between_firings_moves_the_readings_pose_with_the_belief():
    world = World(map_from_dict(ROOM), (2.0, 1.0, 0.3), noise=False, localization="operator",
                  localization_delay=0.2)
    robot = SimRobot(world)
    world.odometry.reset((2.3, 0.8, 0.5))  # a wrong belief, before the ring fires at 0.4 s
    for _ in range(4):
        world.step(0.1, 0.3, 0.2)
    fired_from = world.true_pose
    readings = world.sonar()
    world.step(0.1, 0.3, 0.2)
    world.localize()  # the operator's answer comes at 0.7 s, before the next firing
    world.step(0.1, 0.3, 0.2)
    world.step(0.1, 0.3, 0.2)
    assert world.sonar() == readings and world.odometry_pose == pytest.approx(world.true_pose, abs=1e-12)
    context = Context({}, None, ProcessMonitor())
    context.update(robot.sense(), robot.radius, robot.sonar_bearings)
    x, y, th = fired_from
    truth = [(x + (robot.radius + r) * math.cos(th + b), y + (robot.radius + r) * math.sin(th + b))
             for r, b in zip(readings, robot.sonar_bearings) if r < 6.4]
    placed = [(context.x + o.dx, context.y + o.dy) for o in context.obstacles]
    assert np.array(placed) == pytest.approx(np.array(truth), abs=1e-9)
