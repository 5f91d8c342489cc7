"""Sonar ranges against analytic answers, the noise model, and the grid prefilter against brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from missionctl.deliberative.generate import office
from missionctl.deliberative.maps import map_from_dict
from missionctl.robots.sim.grid import SegmentGrid, grid_for
from missionctl.robots.sim.noise import Normals
from missionctl.robots.sim.sonar import BEARINGS, MAX_RANGE, SonarRing
from missionctl.robots.sim.world import World

HALF = math.radians(12.5)
R = 0.23
# a 6 x 4 m room: inner faces at x = 0.1 and 5.9, y = 0.1 and 3.9
ROOM = {"walls": [{"points": [[0, 0], [6, 0], [6, 4], [0, 4], [0, 0]], "thickness": 0.2}]}
FACES = [(0.1, "x", 1.0), (5.9, "x", -1.0), (0.1, "y", 1.0), (3.9, "y", -1.0)]


@pytest.fixture(scope="module")
def room_grid():
    return grid_for(map_from_dict(ROOM))


def analytic(x: float, y: float, theta: float) -> list[float]:
    """In a convex room the nearest point of a cone is on the wall whose normal is angularly closest."""
    out = []
    for b in BEARINGS:
        best = math.inf
        for pos, axis, inward in FACES:
            d = (x - pos if axis == "x" else y - pos) * inward
            toward = math.atan2(0.0, -inward) if axis == "x" else math.atan2(-inward, 0.0)
            off = max(0.0, abs(math.remainder(theta + b - toward, 2 * math.pi)) - HALF)
            if off < math.pi / 2:
                best = min(best, d / math.cos(off))
        out.append(best - R)
    return out


@settings(max_examples=150, deadline=None)
@given(st.floats(0.5, 5.5), st.floats(0.5, 3.5), st.floats(-math.pi, math.pi))
def test_sonar_ranges_in_a_known_room_are_the_cone_models(room_grid, x, y, theta):
    ring = SonarRing(room_grid, None)
    got = ring.cast(x, y, theta) - R
    assert got == pytest.approx(analytic(x, y, theta), abs=1e-9)


def test_sonar_from_the_room_centre(room_grid):
    ring = SonarRing(room_grid, None)
    ring.fire(3.0, 2.0, 0.0)
    r = ring.ranges
    assert r[0] == pytest.approx(2.9 - R)  # straight at the east wall
    assert r[4] == pytest.approx(1.9 - R)  # north
    assert r[2] == pytest.approx(1.9 / math.cos(math.radians(45 - 12.5)) - R)  # cone edge nearest the north wall


def test_nothing_beyond_range_and_people_are_seen():
    hall = map_from_dict({"walls": [{"points": [[0, 0], [20, 0], [20, 8], [0, 8], [0, 0]], "thickness": 0.2}]})
    ring = SonarRing(grid_for(hall), None)
    ring.fire(1.0, 4.0, 0.0)
    assert ring.ranges[0] == math.inf and ring.ranges[8] == pytest.approx(0.9 - R)
    ring.fire(1.0, 4.0, 0.0, people=[(4.0, 4.0, 0.25)])
    assert ring.ranges[0] == pytest.approx(3.0 - 0.25 - R)
    assert ring.ranges[4] == pytest.approx(3.9 - R)  # the person is not in the side cones


def test_noise_is_one_percent_and_echoes_are_sometimes_missed(room_grid):
    ring = SonarRing(room_grid, Normals(np.random.default_rng(3)))
    readings = []
    for _ in range(200):
        ring.fire(3.0, 2.0, 0.0)
        readings += ring.ranges[[0, 8]].tolist()  # both 2.67 m from a wall
    a = np.array(readings)
    hit = a[np.isfinite(a)]
    assert 0.01 < 1 - len(hit) / len(a) < 0.03  # 2 % missed
    assert hit.mean() == pytest.approx(2.9 - R, rel=2e-3)
    assert hit.std() == pytest.approx(0.01 * (2.9 - R), rel=0.1)


def test_the_grid_prefilter_gives_the_brute_force_answer():
    fm = office(14, seed=3)
    grid = grid_for(fm)
    brute = SegmentGrid(fm.segments(), fm.solid, cell=1000.0, reach=1000.0)  # one cell holding every edge
    fast, slow = SonarRing(grid, None), SonarRing(brute, None)
    rng = np.random.default_rng(0)
    import shapely

    checked = 0
    while checked < 150:
        x, y = rng.uniform(0, 30), rng.uniform(0, 10)
        if shapely.distance(fm.solid, shapely.Point(x, y)) < 0.25:
            continue
        th = rng.uniform(-math.pi, math.pi)
        a, b = fast.cast(x, y, th), slow.cast(x, y, th)
        b[b > MAX_RANGE + R] = math.inf
        a[a > MAX_RANGE + R] = math.inf
        assert a == pytest.approx(b, abs=1e-9)
        assert grid.clearance(x, y) == pytest.approx(min(brute.clearance(x, y), grid.reach))
        checked += 1


def test_the_ring_fires_every_sonar_period_and_at_start():
    world = World(map_from_dict(ROOM), (3.0, 2.0, 0.7), noise=False)
    before = world.sonar()
    assert all(math.isfinite(r) for r in before)
    changed = []
    for _ in range(8):
        world.step(0.1, 0.5, 0.0)  # moving: new ranges only when the ring fires
        changed.append(world.sonar() != before)
        before = world.sonar()
    assert changed == [False, False, False, True] * 2
    every_step = World(map_from_dict(ROOM), (3.0, 2.0, 0.7), noise=False, sonar_period=0.0)
    before = every_step.sonar()
    every_step.step(0.1, 0.5, 0.0)
    assert every_step.sonar() != before
