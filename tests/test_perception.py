"""Obstacle perception: echoes placed where they were measured from, grouped into objects the robot cannot pass between."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from missionctl.reactive.perception import objects, sensed_points
from missionctl.reactive.schemas import Obstacle

RING = [(math.cos(i * math.pi / 8), math.sin(i * math.pi / 8)) for i in range(16)]


def at(x: float, y: float) -> Obstacle:
    return Obstacle(x, y, math.hypot(x, y))


def test_readings_are_placed_from_the_pose_the_ring_fired_from():
    ranges = [math.inf] * 16
    ranges[0] = 0.77  # straight ahead, 1 m from the centre of a robot of radius 0.23
    fired, now = (0.0, 0.0, math.pi / 2), (0.0, 0.4)  # it fired facing +y, then drove 0.4 m on
    (p, *rest) = [q for q in sensed_points(ranges, RING, fired, now, 0.23, 6.4) if q is not None]
    assert not rest
    assert (p.dx, p.dy, p.distance) == pytest.approx((0.0, 0.6, 0.6), abs=1e-9)


def test_a_wall_heard_by_three_neighbouring_transducers_is_one_object_at_its_nearest_point():
    points = [None] * 16
    points[3], points[4], points[5] = at(0.3, 0.8), at(0.0, 0.75), at(-0.3, 0.8)
    (wall,) = objects(points, 0.46)
    assert (wall.dx, wall.dy) == (0.0, 0.75)


def test_a_door_is_two_objects_its_jambs():
    points = [None] * 16
    points[3], points[5] = at(0.45, 0.5), at(-0.45, 0.5)  # 0.9 m apart: the robot fits between them
    assert sorted(o.dx for o in objects(points, 0.46)) == [-0.45, 0.45]


def test_an_object_across_the_start_of_the_ring_is_not_split():
    points = [None] * 16
    points[15], points[0], points[1] = at(1.0, -0.2), at(1.0, 0.0), at(1.0, 0.2)
    assert objects(points, 0.46) == [at(1.0, 0.0)]


@given(st.lists(st.one_of(st.none(), st.tuples(st.floats(-3, 3), st.floats(-3, 3))), min_size=16, max_size=16),
       st.floats(0.05, 1.0))
def test_every_reading_belongs_to_one_object_and_each_object_keeps_its_nearest(raw, gap):
    points = [None if r is None else at(*r) for r in raw]
    found = objects(points, gap)
    heard = [p for p in points if p is not None]
    assert len(found) <= len(heard)
    assert all(p in heard for p in found)
    if heard:
        assert min(p.distance for p in heard) == min(p.distance for p in found)
