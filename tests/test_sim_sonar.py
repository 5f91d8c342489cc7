"""The simulated Polaroid ring against analytic answers: planes, corners, edges, cylinders, noise, the prefilter."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl.deliberative.generate import office
from missionctl.deliberative.maps import map_from_dict
from missionctl.executive.executive import Context
from missionctl.executive.monitor import ProcessMonitor
from missionctl.robots.sim import SimRobot
from missionctl.robots.sim.grid import SegmentGrid, grid_for
from missionctl.robots.sim.noise import Normals
from missionctl.robots.sim.sonar import BEARINGS, EDGE_RANGE, HALF_BEAM, MAX_RANGE, SonarRing
from missionctl.robots.sim.world import World

R = 0.23
# a 6 x 4 m room: inner faces at x = 0.1 and 5.9, y = 0.1 and 3.9
ROOM = {"walls": [{"points": [[0, 0], [6, 0], [6, 4], [0, 4], [0, 0]], "thickness": 0.2}]}
FACES = [((0.1, 0.1), (1.0, 0.0)), ((5.9, 0.1), (-1.0, 0.0)), ((0.1, 0.1), (0.0, 1.0)), ((0.1, 3.9), (0.0, -1.0))]
CORNERS = [(0.1, 0.1), (5.9, 0.1), (5.9, 3.9), (0.1, 3.9)]


@pytest.fixture(scope="module")
def room_grid():
    return grid_for(map_from_dict(ROOM))


def within_beam(ux: float, uy: float, dx: float, dy: float) -> bool:
    return ux * dx + uy * dy >= math.cos(HALF_BEAM) * math.hypot(dx, dy)


def room_by_hand(x: float, y: float, theta: float) -> list[float]:
    """In a convex rectangular room each transducer hears the walls square to it and the corners in its beam."""
    out = []
    for b in BEARINGS:
        ux, uy = math.cos(theta + b), math.sin(theta + b)
        tx, ty = x + R * ux, y + R * uy
        best = math.inf
        for (px, py), (nx, ny) in FACES:
            if within_beam(ux, uy, -nx, -ny):  # the wall's normal within the beam: it echoes from the foot
                best = min(best, (tx - px) * nx + (ty - py) * ny)
        for cx, cy in CORNERS:
            if within_beam(ux, uy, cx - tx, cy - ty):  # a corner within the beam retro-reflects
                best = min(best, math.hypot(cx - tx, cy - ty))
        out.append(best)
    return out


@settings(max_examples=200, deadline=None)
@given(st.floats(0.5, 5.5), st.floats(0.5, 3.5), st.floats(-math.pi, math.pi))
def test_in_a_room_a_transducer_hears_the_walls_square_to_it_and_the_corners_in_its_beam(room_grid, x, y, theta):
    got = SonarRing(room_grid, None).cast(x, y, theta)
    assert got == pytest.approx(room_by_hand(x, y, theta), abs=1e-9)


def test_a_wall_square_to_a_transducer_is_heard_at_its_perpendicular_distance_and_lost_at_grazing(room_grid):
    ring = SonarRing(room_grid, None)
    assert ring.cast(3.0, 2.0, 0.0)[0] == pytest.approx(2.9 - R)  # straight at the east wall
    assert ring.cast(3.0, 2.0, 0.0)[4] == pytest.approx(1.9 - R)  # north
    tilted = math.radians(10.0)  # within the beam: the foot of the perpendicular from the transducer
    assert ring.cast(3.0, 2.0, tilted)[0] == pytest.approx(2.9 - R * math.cos(tilted))
    # 45 deg off every wall, no corner in the beam: the pulse is reflected away
    assert ring.cast(3.0, 2.0, 0.0)[2] == math.inf and ring.cast(3.0, 2.0, 0.0)[3] == math.inf


def test_a_concave_corner_seen_obliquely_echoes_from_the_corner(room_grid):
    ring = SonarRing(room_grid, None)
    x, y = 4.4, 2.4  # the north-east corner (5.9, 3.9) straight ahead at 45 deg, 45 deg off both its walls
    theta = math.atan2(3.9 - y, 5.9 - x)
    tx, ty = x + R * math.cos(theta), y + R * math.sin(theta)
    assert ring.cast(x, y, theta)[0] == pytest.approx(math.hypot(5.9 - tx, 3.9 - ty))


# a wall from (0, 0) to (5, 0) in an open hall: its east end is a convex edge (two 270 deg vertices)
HALL = {"walls": [{"points": [[-10, -10], [20, -10], [20, 10], [-10, 10], [-10, -10]], "thickness": 0.2},
                  {"points": [[0, 0], [5, 0]], "thickness": 0.2}]}


@pytest.mark.parametrize("distance", [0.8, 1.5, 1.9, 2.1, 3.0, 5.0])
def test_a_convex_edge_is_heard_only_within_its_range(distance):
    ring = SonarRing(grid_for(map_from_dict(HALL)), None)
    edge = (5.0, 0.1)  # the wall end's north corner
    bearing = math.radians(35.0)  # looked at obliquely: no face of the wall end square to the transducer
    tx, ty = edge[0] - distance * math.cos(bearing), edge[1] + distance * math.sin(bearing)
    theta = math.atan2(edge[1] - ty, edge[0] - tx)
    x, y = tx - R * math.cos(theta), ty - R * math.sin(theta)
    reading = ring.cast(x, y, theta)[0]
    if distance <= EDGE_RANGE:
        assert reading == pytest.approx(distance)
    else:
        assert reading == math.inf


def test_a_round_pillar_and_a_square_one_and_people_are_heard():
    plan = {"walls": HALL["walls"][:1], "obstacles": [{"circle": [4.0, 0.0], "radius": 0.2},
                                                      {"polygon": [[3.8, 3.8], [4.2, 3.8], [4.2, 4.2], [3.8, 4.2]]}]}
    ring = SonarRing(grid_for(map_from_dict(plan)), None)
    # a cylinder echoes from whatever side and at whatever angle within the beam
    for bearing in (0.0, math.radians(8.0), math.radians(-11.0)):
        got = ring.cast(0.0, 0.0, bearing)[0]
        tx, ty = R * math.cos(bearing), R * math.sin(bearing)
        assert got == pytest.approx(math.hypot(4.0 - tx, 0.0 - ty) - 0.2)
    assert ring.cast(4.0, 1.0, math.pi / 2)[0] == pytest.approx(3.8 - 1.0 - R)  # the square pillar's face
    # a person in front of the round pillar is heard instead of it, and hides it from the transducer
    assert ring.cast(0.0, 0.0, 0.0, people=[(2.0, 0.1, 0.25)])[0] == pytest.approx(math.hypot(2.0 - R, 0.1) - 0.25)
    # a person beside the path does not
    assert ring.cast(0.0, 0.0, 0.0, people=[(2.0, 0.6, 0.25)])[0] == pytest.approx(4.0 - 0.2 - R)


def test_a_person_in_the_path_of_a_wall_echo_blocks_it(room_grid):
    ring = SonarRing(room_grid, None)
    # sonar 4 (north) hears the north wall; a person beside its axis, out of its beam, still stands in the way
    assert ring.cast(3.0, 1.0, 0.0)[4] == pytest.approx(3.9 - 1.0 - R)
    assert ring.cast(3.0, 1.0, 0.0, people=[(3.2, 2.0, 0.25)])[4] == math.inf
    # straight ahead of it, the person is what it hears
    assert ring.cast(3.0, 1.0, 0.0, people=[(3.0, 2.0, 0.25)])[4] == pytest.approx(2.0 - 1.0 - R - 0.25)


CORRIDOR = {"walls": [{"points": [[0, 0], [40, 0], [40, 2.35], [0, 2.35], [0, 0]], "thickness": 0.15}]}
# inner faces at y = 0.075 and 2.275: a 2.2 m corridor, 40 m long


@settings(max_examples=100, deadline=None)
@given(st.floats(8.0, 30.0), st.floats(0.7, 1.65), st.floats(-HALF_BEAM, HALF_BEAM), st.booleans())
def test_no_phantom_obstacle_ahead_in_an_empty_corridor(x, y, theta, back):
    theta += math.pi if back else 0.0
    world = World(map_from_dict(CORRIDOR), (x, y, theta), noise=False)
    robot = SimRobot(world)
    context = Context({}, None, ProcessMonitor())
    context.update(robot.sense(), robot.radius, robot.sonar_bearings)
    ahead = [o for o in context.obstacles
             if abs(math.remainder(math.atan2(o.dy, o.dx) - theta, 2 * math.pi)) < math.radians(60)]
    assert ahead == []  # the cone model placed the side walls' nearest points here, 1.5 to 5 m ahead
    assert context.obstacles  # what it does hear is the side walls, square to the side transducers
    for o in context.obstacles:
        assert min(abs(y + o.dy - 0.075), abs(y + o.dy - 2.275)) < 0.05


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


def test_nothing_beyond_range_and_the_blind_zone_is_clipped():
    hall = map_from_dict({"walls": [{"points": [[0, 0], [20, 0], [20, 8], [0, 8], [0, 0]], "thickness": 0.2}]})
    ring = SonarRing(grid_for(hall), None)
    ring.fire(1.0, 4.0, 0.0)
    assert ring.ranges[0] == math.inf and ring.ranges[8] == pytest.approx(0.9 - R)
    ring.fire(0.35, 4.0, math.pi)
    assert ring.ranges[0] == pytest.approx(0.15)  # 0.02 m from the face: inside the ring-down blind zone


def test_the_grid_gives_the_brute_force_answer_with_pillars_and_people():
    fm = office(14, pillars=True, seed=3)
    grid = grid_for(fm)
    # one cell holding every edge, vertex and cylinder, and nothing hidden: the brute force
    brute = SegmentGrid(fm.segments(), fm.solid, cell=1000.0, reach=1000.0, cylinders=fm.cylinders)
    fast, slow = SonarRing(grid, None), SonarRing(brute, None)
    rng = np.random.default_rng(0)
    x0, y0, x1, y1 = fm.bounds()
    checked = heard = 0
    while checked < 300:
        x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        if shapely.distance(fm.solid, shapely.Point(x, y)) < 0.25 or not fm.solid.envelope.contains(
                shapely.Point(x, y)) or shapely.contains_xy(fm.solid, x, y):
            continue
        th = rng.uniform(-math.pi, math.pi)
        people = [(x + rng.uniform(-3, 3), y + rng.uniform(-3, 3), 0.25) for _ in range(2)]
        people = [p for p in people if math.hypot(p[0] - x, p[1] - y) > 0.5]
        a, b = fast.cast(x, y, th, people), slow.cast(x, y, th, people)
        b[b > MAX_RANGE] = math.inf
        a[a > MAX_RANGE] = math.inf
        assert a == pytest.approx(b, abs=1e-9)
        assert grid.clearance(x, y) == pytest.approx(min(brute.clearance(x, y), grid.reach))
        heard += int(np.isfinite(a).sum())
        checked += 1
    assert heard > 300 * 4  # most casts hear something: the comparison is not between two silences


def test_the_same_seed_gives_the_same_readings():
    def readings(seed: int) -> list[tuple[float, ...]]:
        world = World(office(6, pillars=True, seed=1), (1.0, 5.5, 0.2), seed=seed)
        out = []
        for _ in range(40):
            world.step(0.1, 0.4, 0.3)
            out.append(world.sonar())
        return out

    assert readings(5) == readings(5)
    assert readings(5) != readings(6)


def test_the_ring_fires_every_sonar_period_and_at_start():
    world = World(map_from_dict(ROOM), (3.0, 2.0, 0.1), noise=False)
    before = world.sonar()
    assert sum(math.isfinite(r) for r in before) >= 4
    changed = []
    for _ in range(8):
        world.step(0.1, 0.5, 0.0)  # moving: new ranges only when the ring fires
        changed.append(world.sonar() != before)
        before = world.sonar()
    assert changed == [False, False, False, True] * 2
    every_step = World(map_from_dict(ROOM), (3.0, 2.0, 0.1), noise=False, sonar_period=0.0)
    before = every_step.sonar()
    every_step.step(0.1, 0.5, 0.0)
    assert every_step.sonar() != before


def test_the_infrared_ring_hears_what_is_near_at_any_incidence_in_whole_inches():
    hall = map_from_dict(HALL)
    inch = 0.0254
    # 0.30 m from the wall's north face (y = 0.1), heading along it: grazing for the sonar
    world = World(hall, (2.5, 0.1 + R + 0.30, 0.0), noise=False)
    assert world.sonar()[12] == pytest.approx(0.30)  # square to the wall, right below
    ir = world.infrared()
    assert ir[12] == pytest.approx(round(0.30 / inch) * inch)
    # sensor 11's sector reaches to 10 deg off the wall's normal, and so does what it sees of the wall
    assert ir[11] == pytest.approx(round(((0.30 + R) / math.cos(math.radians(10.0)) - R) / inch) * inch)
    assert world.sonar()[11] == math.inf  # 22.5 deg off the wall's normal: the sonar hears nothing
    assert all(r == math.inf for r in ir[:9])  # nothing within 14 in above the robot
    far = World(hall, (2.5, 0.1 + R + 0.40, 0.0), noise=False)
    assert all(r == math.inf for r in far.infrared())  # 0.40 m > 14 in


def test_a_jamb_touching_the_rim_between_two_transducers_reaches_the_executive_by_infrared():
    hall = map_from_dict(HALL)
    # the wall end's north corner (5.0, 0.1) 2 cm off the rim, midway between sonars 0 and 1, and no face of
    # the wall end square to a transducer with the foot of its perpendicular on the face
    robot = SimRobot(World(hall, (5.2, 0.25, math.radians(205.65)), noise=False))
    assert robot.world.sonar() == (math.inf,) * 16  # deaf to it
    p = robot.sense()
    assert p.sonar[0] == p.sonar[1] == pytest.approx(0.0254)  # 1 in, merged as the Nomad driver merges it
