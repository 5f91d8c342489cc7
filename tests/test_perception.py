"""Obstacle perception: echoes placed where they were measured from, grouped into objects the robot cannot pass
between."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from missionctl.reactive.perception import echo_points, nearest, objects
from missionctl.reactive.schemas import Obstacle

RING = [(math.cos(i * math.pi / 8), math.sin(i * math.pi / 8)) for i in range(16)]


def at(x: float, y: float) -> tuple[float, float]:
    return (x, y)


def seen(points, gap=0.46):  # noqa: ANN001, ANN201
    """The objects as the robot at the origin sees them."""
    return nearest(objects(points, gap), 0.0, 0.0)


def test_readings_are_placed_from_the_pose_the_ring_fired_from():
    ranges = [math.inf] * 16
    ranges[0] = 0.77  # straight ahead, 1 m from the centre of a robot of radius 0.23
    fired, now = (0.0, 0.0, math.pi / 2), (0.0, 0.4)  # it fired facing +y, then drove 0.4 m on
    points = echo_points(ranges, RING, fired, 0.23, 6.4)
    (p, *rest) = nearest(objects(points, 0.46), *now)
    assert not rest
    assert (p.dx, p.dy, p.distance) == pytest.approx((0.0, 0.6, 0.6), abs=1e-9)


def test_a_wall_heard_by_three_neighbouring_transducers_is_one_object_at_its_nearest_point():
    points = [None] * 16
    points[3], points[4], points[5] = at(0.3, 0.8), at(0.0, 0.75), at(-0.3, 0.8)
    (wall,) = seen(points)
    assert (wall.dx, wall.dy) == (0.0, 0.75)


def test_a_door_is_two_objects_its_jambs():
    points = [None] * 16
    points[3], points[5] = at(0.45, 0.5), at(-0.45, 0.5)  # 0.9 m apart: the robot fits between them
    assert sorted(o.dx for o in seen(points)) == [-0.45, 0.45]


def test_an_object_across_the_start_of_the_ring_is_not_split():
    points = [None] * 16
    points[15], points[0], points[1] = at(1.0, -0.2), at(1.0, 0.0), at(1.0, 0.2)
    assert seen(points) == [Obstacle(1.0, 0.0, 1.0)]


@given(st.lists(st.one_of(st.none(), st.tuples(st.floats(-3, 3), st.floats(-3, 3))), min_size=16, max_size=16),
       st.floats(0.05, 1.0))
def test_every_reading_belongs_to_one_object_and_each_object_keeps_its_nearest(raw, gap):
    points = [None if r is None else at(*r) for r in raw]
    found = objects(points, gap)
    heard = [p for p in points if p is not None]
    assert sorted(p for obj in found for p in obj) == sorted(heard)  # each reading in exactly one object
    near = nearest(found, 0.0, 0.0)
    assert len(near) == len(found)
    if heard:
        assert min(math.hypot(*p) for p in heard) == min(o.distance for o in near)
