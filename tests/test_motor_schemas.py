"""Motor schemas against MissionLab's formulas (architecture.md)."""

import math
import random
from dataclasses import dataclass, field

import pytest

from missionctl.reactive.schemas import AVOID_INSIDE_GAIN, Noise, Obstacle, avoid_static_obstacles, move_to_goal


@dataclass
class S:
    x: float = 0.0
    y: float = 0.0
    obstacles: list = field(default_factory=list)


def test_move_to_goal_is_a_unit_vector_toward_the_goal_and_zero_at_it():
    vx, vy = move_to_goal(S(1, 1), (4, 5))
    assert (vx, vy) == pytest.approx((0.6, 0.8))
    assert move_to_goal(S(4, 5), (4, 5)) == (0.0, 0.0)


@pytest.mark.parametrize("gap, expected", [
    (0.2, AVOID_INSIDE_GAIN),        # inside the safety margin: dominates everything
    (0.5, 1.0),                      # at R: 1
    (1.25, 0.5),                     # half-way through the sphere of influence
    (2.0, 0.0),                      # at R + sphere: 0
    (3.0, 0.0),                      # beyond: nothing
])
def test_avoid_static_obstacles_magnitude_follows_the_linear_falloff(gap, expected):
    # one obstacle straight ahead along +x, sphere 1.5, safety margin 0.5
    o = Obstacle(dx=gap + 0.23, dy=0.0, gap=gap)
    vx, vy = avoid_static_obstacles(S(obstacles=[o]), sphere=1.5, safety_margin=0.5)
    assert vx == pytest.approx(-expected)  # pushes away from the obstacle
    assert vy == pytest.approx(0.0)


def test_avoid_static_obstacles_sums_over_points_so_a_corridor_cancels_out():
    left, right = Obstacle(0, 1.0, 0.77), Obstacle(0, -1.0, 0.77)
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
