"""Motor schemas against MissionLab's formulas (reactive/schemas.py says each)."""

import math
import random
from dataclasses import dataclass, field

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl.executive.executive import Context
from missionctl.executive.monitor import ProcessMonitor
from missionctl.reactive.schemas import AVOID_INFINITY, Noise, Obstacle, avoid_static_obstacles, move_to_goal
from missionctl.robots.base import Percepts


@dataclass
class S:
    x: float = 0.0
    y: float = 0.0
    obstacles: list = field(default_factory=list)


def test_move_to_goal_is_a_unit_vector_toward_the_goal_and_zero_at_it():
    vx, vy = move_to_goal(S(1, 1), (4, 5))
    assert (vx, vy) == pytest.approx((0.6, 0.8))
    assert move_to_goal(S(4, 5), (4, 5)) == (0.0, 0.0)


def missionlab_avoid_objects(points: list[tuple[float, float]], sphere: float, safety_margin: float):
    """MissionLab's AVOID_OBJECTS as its author wrote it down: robot-centred points, dist from the centre."""
    out_x = out_y = 0.0
    for px, py in points:
        dist = math.hypot(px, py)  # pt = closest_point(); dist = len_2d(pt)
        if dist < safety_margin:
            mag = AVOID_INFINITY  # GT_INFINITY
        elif dist <= safety_margin + sphere:
            mag = (sphere - (dist - safety_margin)) / sphere
        else:
            continue
        out_x -= mag * px / dist  # away from the point
        out_y -= mag * py / dist
    return out_x, out_y


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)).filter(lambda p: math.hypot(*p) > 1e-3),
                max_size=16),
       st.floats(0.05, 2.0), st.floats(0.0, 1.0), st.floats(-50, 50), st.floats(-50, 50))
def test_avoid_static_obstacles_is_missionlabs_formula(points, sphere, safety_margin, x, y):
    obstacles = [Obstacle(px, py, math.hypot(px, py)) for px, py in points]
    got = avoid_static_obstacles(S(x, y, obstacles), sphere, safety_margin)
    assert got == pytest.approx(missionlab_avoid_objects(points, sphere, safety_margin), rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("dist, expected", [
    (0.4, AVOID_INFINITY),           # inside the safety margin: dominates everything
    (0.5, 1.0),                      # at the margin: 1
    (1.25, 0.5),                     # half-way through the sphere of influence
    (2.0, 0.0),                      # at margin + sphere: 0
    (3.0, 0.0),                      # beyond: nothing
])
def test_avoid_static_obstacles_magnitude_follows_the_linear_falloff(dist, expected):
    # one obstacle straight ahead along +x, sphere 1.5, safety margin 0.5, both from the robot's centre
    vx, vy = avoid_static_obstacles(S(obstacles=[Obstacle(dist, 0.0, dist)]), sphere=1.5, safety_margin=0.5)
    assert vx == pytest.approx(-expected)  # pushes away from the obstacle
    assert vy == pytest.approx(0.0)


def test_a_sonar_echo_is_measured_from_the_robots_centre_not_its_skin():
    # an echo 0.2 m from the front transducer is 0.43 m from the centre of a 0.23 m robot
    context = Context({}, None, ProcessMonitor())
    sonar = (0.2,) + (math.inf,) * 15
    context.update(Percepts(t=0.0, clock=0.0, pose=(4.0, 1.0, math.pi / 2), sonar=sonar), 0.23,
                   tuple(i * math.pi / 8 for i in range(16)))
    (o,) = context.obstacles
    assert (o.dx, o.dy, o.distance) == pytest.approx((0.0, 0.43, 0.43))
    vx, vy = avoid_static_obstacles(context, sphere=0.5, safety_margin=0.33)
    assert (vx, vy) == pytest.approx((0.0, -(0.5 - (0.43 - 0.33)) / 0.5))
    assert avoid_static_obstacles(context, sphere=0.5, safety_margin=0.44) == pytest.approx((0.0, -AVOID_INFINITY))


def test_avoid_static_obstacles_sums_over_points_so_a_corridor_cancels_out():
    left, right = Obstacle(0, 1.0, 1.0), Obstacle(0, -1.0, 1.0)
    vx, vy = avoid_static_obstacles(S(obstacles=[left, right]), 1.5, 0.5)
    assert (vx, vy) == pytest.approx((0.0, 0.0))
    vx, vy = avoid_static_obstacles(S(obstacles=[left]), 1.5, 0.5)
    assert vy < 0 and vx == pytest.approx(0.0)


def test_noise_holds_a_random_unit_direction_for_persistence_ticks():
    noise = Noise(random.Random(3))
    dirs = [noise(S(), 5) for _ in range(15)]
    assert all(math.hypot(*d) == pytest.approx(1.0) for d in dirs)
    assert dirs[0] == dirs[4] and dirs[5] == dirs[9] and dirs[10] == dirs[14]
    assert len({dirs[0], dirs[5], dirs[10]}) == 3
    again = Noise(random.Random(3))
    assert [again(S(), 5) for _ in range(15)] == dirs  # seeded: the same run twice
