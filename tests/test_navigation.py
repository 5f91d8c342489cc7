"""Navigation on maps nobody tuned for: the standard GoTo, Wander, the steering, the door physics."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl.compiler import compile_source
from missionctl.deliberative.exception_manager import Avoidance, ExceptionManager
from missionctl.deliberative.floormap import FloorMap
from missionctl.deliberative.generate import office
from missionctl.deliberative.maps import map_from_dict
from missionctl.deliberative.planner import CENTRE_STEP, planner_for
from missionctl.events import EventStream
from missionctl.executive.executive import Executive
from missionctl.platform import MAX_TURN
from missionctl.reactive.field import Field
from missionctl.reactive.schemas import jamb_push
from missionctl.report.summary import Summary
from missionctl.robots.sim.odometry import OdometryModel
from missionctl.robots.sim.robot import SimRobot
from missionctl.robots.sim.world import World
from missionctl.robots.synchro import steer_command

EXACT = OdometryModel(0.0, 0.0, 0.0)


class Visits(SimRobot):
    """A simulated robot that counts the one-metre cells its body passes through."""

    def __init__(self, world: World) -> None:
        super().__init__(world)
        self.cells: set[tuple[int, int]] = set()

    def advance(self) -> float:
        t = super().advance()
        x, y, _ = self.world.true_pose
        self.cells.add((math.floor(x), math.floor(y)))
        return t


def drive(fm, mission: str, start: tuple[float, float, float], seconds: float, seed: int) -> tuple[dict, Visits]:
    robot = Visits(World(fm, start, seed=seed, odometry=EXACT))
    summary = Summary("navigation", seed)
    Executive(compile_source(mission), robot, EventStream([summary]), planner=planner_for(fm), seed=seed).run(seconds)
    return summary.result, robot


@pytest.mark.parametrize("pillars", [False, True])
def test_the_standard_goto_arrives_without_touching_anything_between_random_places(pillars: bool) -> None:
    fm = office(8, pillars=pillars, seed=7, doors=(0.8, 1.2), clutter=1)
    names = sorted(fm.places)
    rng = np.random.default_rng(3)
    for k in range(3):
        a, b = (fm.places[names[i]] for i in rng.choice(len(names), 2, replace=False))
        mission = f"""import "standard.cdl";
            mission P2P {{ start state Go: GoTo(({b.x}, {b.y}));
                           terminal state There: Stop() {{ on enter {{ outcome arrived; }} }}
                           Go -> There when AtGoal(({b.x}, {b.y})); }}"""
        summary, _ = drive(fm, mission, (a.x, a.y, float(rng.uniform(-3, 3))), 240, seed=k)
        assert (summary.outcome, summary.contacts) == ("arrived", 0), (a.name, b.name)


def test_wander_leaves_where_it_started_and_touches_nothing() -> None:
    fm = office(8, seed=2)
    start = fm.places["junction"]
    summary, robot = drive(fm, 'import "standard.cdl";\nmission M { start state W: Wander(); W -> W when false; }',
                           (start.x, start.y, 0.0), 300, seed=1)
    assert summary.contacts == 0
    assert len(robot.cells) >= 12  # twelve square metres of floor, not a 1.5 m patch


def test_a_lasting_contact_is_one_exception() -> None:
    fm = office(2, seed=1)
    home = fm.places["home"]
    summary, _ = drive(fm, """
        assemblage Ram { MoveToGoal((0, 0)); }  // straight into the room's corner: no avoidance
        mission M { start state Go: Ram(); Go -> Go when false;
                    exception Blocked when bumped -> replan; }""", (home.x, home.y, 0.0), 40, seed=1)
    assert summary.contacts >= 1
    assert len(summary.exceptions) == summary.contacts


def test_a_weak_command_steers_in_proportion_a_full_one_at_full_rate() -> None:
    full = 0.45
    assert steer_command(0.0, full, 0.0, full_speed=full)[1] == pytest.approx(MAX_TURN)
    weak_turn = steer_command(0.0, 0.1 * full, 0.0, full_speed=full)[1]
    assert weak_turn == pytest.approx(0.1 * MAX_TURN)
    assert steer_command(0.0, 0.1 * full, 0.0)[1] == pytest.approx(MAX_TURN)  # without full_speed: as before
    # 45 deg off the heading: half speed, not 71 %
    assert steer_command(0.3, 0.3, 0.0)[0] == pytest.approx(0.5 * math.hypot(0.3, 0.3))


@given(st.floats(0.5, 2.0), st.floats(0.1, 1.5), st.floats(0.24, 0.6), st.floats(0.1, 2.0))
def test_wider_doors_push_back_less_and_a_door_under_twice_the_margin_never_lets_through(
        width: float, sphere: float, margin: float, gain: float) -> None:
    push = jamb_push(width, sphere, margin, gain)
    if width / 2 <= margin:
        assert push == math.inf
    else:
        assert 0 <= push <= 2 * gain
        assert jamb_push(width + 0.1, sphere, margin, gain) <= push + 1e-9


def pillared_corridor(width: float, length: float = 12.0, pillar_at: float = 6.0, offset: float = 0.0):
    """A closed corridor ``width`` wide (wall centres) with one 0.4 m square pillar, ``offset`` off its middle."""
    h = width / 2
    x0, x1, y0, y1 = pillar_at - 0.2, pillar_at + 0.2, offset - 0.2, offset + 0.2
    return map_from_dict({"name": "corridor", "units": "m",
                          "walls": [{"points": [[0, -h], [length, -h], [length, h], [0, h], [0, -h]],
                                     "thickness": 0.15}],
                          "obstacles": [{"polygon": [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]}],
                          "places": {"west": [1.0, 0.0], "east": [length - 1.0, 0.0]}})


SWEEP = """import "standard.cdl";
assemblage Sweep(planned goal) { MoveToGoal(goal) * 1.0; AvoidStaticObstacles(1.2 m, 0.3 m) * 1.0; Noise(5) * 0.3; }
mission M { start state Go: Sweep((11.0, 0.0)); terminal state There: Stop() { on enter { outcome arrived; } }
            Go -> There when AtGoal((11.0, 0.0)); }"""


@pytest.mark.parametrize("width", [2.0, 2.2, 2.4])
def test_a_long_reach_passes_a_pillar_in_the_middle_of_a_corridor(width: float) -> None:
    # Issue 10's patrol assemblage: its 1.5 m reach feels both walls of the corridor everywhere, so its field
    # holds it on the centre line, straight into the pillar. Planned as a taut path off that line, it stalled
    # in front of the pillar (at 2.0 m never arriving in 120 s); planned in its valley it goes round.
    fm = pillared_corridor(width)
    w = fm.places["west"]
    for seed in range(2):
        summary, _ = drive(fm, SWEEP, (w.x, w.y, 0.0), 100, seed=seed)
        assert (summary.outcome, summary.contacts) == ("arrived", 0), seed


@given(st.floats(2.0, 3.2), st.floats(-0.25, 0.25), st.floats(0.5, 2.0))
@settings(max_examples=15, deadline=None)
def test_a_plan_runs_where_its_avoidance_reaches_both_sides_and_their_pushes_balance(width: float, offset: float,
                                                                                    reach: float) -> None:
    fm = pillared_corridor(width, offset=offset)
    planner = planner_for(fm)
    plan = planner.plan((1.0, 0.0), (11.0, 0.0), keep=0.5, reach=reach)
    taut = planner.plan((1.0, 0.0), (11.0, 0.0), keep=0.5)
    line = shapely.LineString(plan.waypoints)
    assert planner.free_space.covers(line)  # still a plan in free space
    beside = line.intersection(shapely.LineString([(6.0, -width), (6.0, width)]))  # where it passes the pillar
    gap = (-width / 2 + 0.075, offset - 0.2) if beside.y < offset else (offset + 0.2, width / 2 - 0.075)
    if gap[1] - gap[0] < 2 * reach:  # the reach spans the gap: down its middle (to the plan's resolution)
        assert abs(beside.y - (gap[0] + gap[1]) / 2) <= CENTRE_STEP
    chord = width - 0.15  # the corridor's free width, away from the pillar
    # not within half a width of the corridor's closed end, where the ridge of clearance forks to its corners
    # (docs/planner.md); a 3.2 m corridor's plan is 0.103 m off the line there at 1.5 m
    for x in (*np.arange(max(1.5, width / 2), 6.0 - 0.2 - 2 * reach, 0.5), *np.arange(6.2 + 2 * reach, 10.5, 0.5)):
        cut = shapely.LineString([(x, -width), (x, width)])
        here, there = line.intersection(cut), shapely.LineString(taut.waypoints).intersection(cut)
        if chord < 2 * reach:  # on the corridor's centre line, where the walls' pushes balance
            assert abs(here.y) <= CENTRE_STEP
        # and never nearer the walls than the taut path
        assert fm.solid.distance(here) >= fm.solid.distance(there) - CENTRE_STEP / 2


@given(st.floats(0.35, 1.45))
@settings(max_examples=20, deadline=None)
def test_the_ideal_ring_feels_a_wall_once_at_its_nearest_point(d: float) -> None:
    # a room 10 m square: the robot d from its west wall's face, the others beyond the 1.5 m reach
    room = map_from_dict({"name": "room", "units": "m", "walls": [
        {"points": [[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]], "thickness": 0.1}]})
    vx, vy = Field(room, 0.23).push(0.05 + d, 5.0, 1.2, 0.3)
    assert vx == pytest.approx((1.2 - (d - 0.3)) / 1.2, abs=1e-6) and vy == pytest.approx(0.0, abs=1e-6)


def jammed_corridor() -> FloorMap:
    """A 2.2 m corridor with a pillar in its middle and a door's jamb under the pillar's south gap (the
    night patrol's office, seed 5, at its first pillar), a room behind the door."""
    return map_from_dict({"name": "jammed", "units": "m", "walls": [
        {"points": [[0, -1.1], [0, 1.1], [12, 1.1], [12, -1.1], [6.1, -1.1]], "thickness": 0.15},
        {"points": [[5.12, -1.1], [0, -1.1]], "thickness": 0.15},
        {"points": [[4.5, -1.1], [4.5, -3.1], [6.7, -3.1], [6.7, -1.1]], "thickness": 0.15}],
        "obstacles": [{"polygon": [[5.8, -0.2], [6.2, -0.2], [6.2, 0.2], [5.8, 0.2]]}]})


def test_a_plan_goes_round_the_gap_its_avoidance_would_be_held_back_at() -> None:
    # Into the south gap the jamb and the pillar's corner push a 1.5 m reach back harder (1.05) than MoveToGoal
    # pulls (1.0); the north gap pushes back at most 0.8. The shorter way is south of the pillar.
    fm = jammed_corridor()
    sweep, field = Avoidance(1.2, 0.3, 1.0, 1.0), Field(fm, 0.23)
    start, goal = (1.0, -0.3), (11.0, -0.3)

    def beside_the_pillar(route) -> float:
        line = shapely.LineString([start, *route.waypoints])
        return line.intersection(shapely.LineString([(6.0, -1.1), (6.0, 1.1)])).y

    def held(route) -> list:
        return field.held_back([start, *route.waypoints], [(p.portal, at) for p, at in route.crossings], sweep, 0.05)

    blind = ExceptionManager(planner_for(fm)).plan(start, goal, avoidance=sweep)
    seeing = ExceptionManager(planner_for(fm), field=field).plan(start, goal, avoidance=sweep)
    assert beside_the_pillar(blind) < 0 and held(blind)  # the taut way south, where it would stall
    assert beside_the_pillar(seeing) > 0 and not held(seeing)
    standard = Avoidance(0.5, 0.3, 0.8, 1.0)  # the standard GoTo's reach is not held back there: it goes south
    assert beside_the_pillar(ExceptionManager(planner_for(fm), field=field).plan(start, goal, avoidance=standard)) < 0
