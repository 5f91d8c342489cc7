"""The Nomad 200's body: steering law, speed and turn limits, accelerations, bumpers that stop it."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl import platform
from missionctl.deliberative.loaders import load_map
from missionctl.deliberative.maps import map_from_dict
from missionctl.robots import synchro
from missionctl.robots.sim import SimRobot, World
from missionctl.robots.sim.people import Person

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def room():
    return load_map(DATA / "sim_room.yaml")


@pytest.fixture(scope="module")
def open_floor():
    return map_from_dict({"places": {"origin": [0, 0]}})


@settings(max_examples=200, deadline=None)
@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi))
def test_steer_command_stays_within_the_nomads_limits(vx, vy, heading):
    trans, turn = synchro.steer_command(vx, vy, heading)
    assert 0.0 <= trans <= platform.MAX_SPEED + 1e-12
    assert abs(turn) <= platform.MAX_TURN + 1e-12
    err = synchro.wrap_angle(math.atan2(vy, vx) - heading)
    if math.hypot(vx, vy) > 1e-6 and abs(err) > 1e-6:
        assert math.copysign(1.0, turn) == math.copysign(1.0, err)  # turns the short way
    if abs(err) >= math.pi / 2:
        assert trans < 1e-12  # never drives while facing away


def test_steer_command_drives_straight_at_the_asked_speed_when_aligned():
    assert synchro.steer_command(0.3, 0.0, 0.0) == (pytest.approx(0.3), 0.0)
    assert synchro.steer_command(2.0, 0.0, 0.0)[0] == pytest.approx(0.5)
    assert synchro.steer_command(0.0, 0.0, 1.0) == (0.0, 0.0)


def test_drive_obeys_speed_acceleration_and_turn_limits(open_floor):
    world = World(open_floor, (0.0, 0.0, 0.0), noise=False)
    speeds, turns = [0.0], [0.0]
    for _ in range(100):  # 10 s, full speed and full turn asked
        world.step(0.1, 5.0, 5.0)
        speeds.append(world.body.v)
        turns.append(world.body.w)
    assert max(speeds) == pytest.approx(0.5)
    assert max(turns) == pytest.approx(math.radians(45))
    assert all(b - a <= platform.MAX_ACCEL * 0.1 + 1e-9 for a, b in zip(speeds, speeds[1:]))
    assert all(b - a <= platform.MAX_TURN_ACCEL * 0.1 + 1e-9 for a, b in zip(turns, turns[1:]))


def test_distance_from_rest_matches_the_acceleration_limit(open_floor):
    world = World(open_floor, (0.0, 0.0, 0.0), noise=False)
    for _ in range(100):
        world.step(0.1, 0.5, 0.0)
    # 1 s ramp at 0.5 m/s^2 (0.25 m), then 9 s at 0.5 m/s
    assert world.true_pose[0] == pytest.approx(0.25 + 4.5, abs=1e-9)


def test_bumper_contact_stops_the_robot_at_the_wall(room):
    world = World(room, (2.0, 1.0, 0.0), noise=False)  # facing the partition's face at x = 4.9
    for _ in range(100):
        world.step(0.1, 0.5, 0.0)
    x, y, _ = world.true_pose
    assert x == pytest.approx(4.9 - 0.23, abs=1e-3)  # rim on the wall: nothing passes through
    assert y == pytest.approx(1.0)
    assert world.body.v == 0.0
    bumpers = world.bumpers()
    assert bumpers[0] and sum(bumpers) == 1  # the front bumper
    world.step(0.1, -0.3, 0.0)
    world.step(0.1, -0.3, 0.0)
    assert world.true_pose[0] < 4.9 - 0.23 and not any(world.bumpers())  # backs off freely


def test_a_person_stops_the_robot_too(open_floor):
    world = World(open_floor, (0.0, 0.0, 0.0), people=[Person("p", ((3.0, 0.0),))], noise=False)
    for _ in range(100):
        world.step(0.1, 0.5, 0.0)
    assert world.true_pose[0] == pytest.approx(3.0 - 0.25 - 0.23, abs=1e-3)
    assert world.bumpers()[0]


def test_simrobot_steers_to_a_new_direction_without_overshooting(open_floor):
    robot = SimRobot(World(open_floor, (0.0, 0.0, 0.0), noise=False))
    headings = []
    for _ in range(80):
        robot.sense()
        robot.drive(0.0, 0.5)  # north: 90 deg to the left
        robot.advance()
        headings.append(robot.world.true_pose[2])
    assert max(headings) < math.radians(90 + 3)
    assert headings[-1] == pytest.approx(math.pi / 2, abs=math.radians(1))
    assert robot.world.true_pose[1] > 2.0  # and it drove there


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.5, 0.5), st.floats(-1.0, 1.0)), min_size=20, max_size=20),
       st.integers(0, 1000))
def test_nothing_passes_through_walls_whatever_the_commands(room, commands, seed):
    world = World(room, (2.0, 2.0, 0.0), seed=seed)
    for trans, turn in commands:
        for _ in range(15):  # each command held 1.5 s
            world.step(0.1, trans, turn)
            x, y, _ = world.true_pose
            assert world.grid.clearance(x, y) >= world.body.radius - 1e-6
            assert 0.0 < x < 10.0 and 0.0 < y < 4.0
