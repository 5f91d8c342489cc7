"""People, sounds, operator events and localization in the simulated world; runs are reproducible."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl.deliberative.loaders import load_map
from missionctl.robots.sim import SimRobot, World
from missionctl.robots.sim.people import Person
from missionctl.robots.sim.scenario import build_robot, load_scenario
from missionctl.robots.sim.sounds import Sound, heard_level
from missionctl.robots.sim.world import ScheduledEvent

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def room():
    return load_map(DATA / "sim_room.yaml")  # two rooms, a partition at x = 5 with a door at y = 1.5..2.5


def run(world: World, seconds: float) -> list:
    events = []
    for _ in range(int(round(seconds / 0.1))):
        world.step(0.1, 0.0, 0.0)
        events += world.pop_events()
    return events


def helper_at(x: float, y: float, **kw) -> Person:
    return Person("helper", ((x, y),), helps=True, response=3.0, **kw)


def test_a_helper_within_earshot_loads_the_fax_after_the_response_delay(room):
    world = World(room, (1.0, 2.0, 0.0), people=[helper_at(3.0, 2.0)], noise=False)
    world.hear("Could somebody please put the fax on my tray?")
    events = run(world, 5.0)
    assert [(e.kind, e.name) for e in events] == [("button", "fax_loaded")]
    assert events[0].t == pytest.approx(3.0)
    world.hear("Again?")
    assert run(world, 5.0) == []  # a fax is loaded once


@pytest.mark.parametrize("where", [(4.8, 0.5), (9.0, 3.5)], ids=["behind-the-partition", "too-far"])
def test_helpers_out_of_earshot_do_not_answer(room, where):
    world = World(room, (1.0, 2.0, 0.0), people=[helper_at(*where, earshot=4.0)], noise=False)
    world.hear("Help, please")
    assert run(world, 10.0) == []


def test_a_helper_does_not_answer_a_robot_that_left(room):
    world = World(room, (1.0, 2.0, 0.0), people=[helper_at(3.0, 2.0, earshot=2.5)], noise=False)
    world.hear("Help, please")
    for _ in range(30):
        world.step(0.1, 0.0, 0.0)
        world.body.x = 0.4  # carried away, out of earshot
    assert world.pop_events() == []


def test_the_requester_takes_the_fax_when_told_and_listens_for_words(room):
    requester = Person("boss", ((3.0, 2.0),), picks_up=True, response=1.0, listens_for="fax")
    world = World(room, (1.0, 2.0, 0.0), people=[requester], noise=False)
    world.hear("Hello")
    assert run(world, 2.0) == []
    world.hear("Your FAX is here")
    assert [e.name for e in run(world, 2.0)] == ["fax_taken"]


@settings(max_examples=100, deadline=None)
@given(st.floats(0.0, 5.0), st.floats(0.01, 30.0), st.floats(0.01, 30.0), st.integers(0, 3))
def test_sound_level_falls_with_distance_and_walls(level, d1, d2, walls):
    near, far = sorted((d1, d2))
    assert heard_level(level, near, walls) >= heard_level(level, far, walls)
    assert heard_level(level, near, walls + 1) <= heard_level(level, near, walls)
    assert 0.0 <= heard_level(level, far, walls) <= 5.0


def test_a_clap_of_four_is_loud_only_within_a_couple_of_metres():
    assert heard_level(4, 2.0, 0) > 3 and heard_level(4, 3.0, 0) < 3


def test_claps_are_heard_with_their_bearing_for_at_least_two_ticks(room):
    clapper = Person("clapper", ((3.0, 3.0),))
    clap = Sound(start=1.0, level=4, every=2.0, count=3, source="clapper")
    heard = []
    for seed in range(10):
        robot = SimRobot(World(room, (1.0, 2.0, 0.0), seed=seed, people=[clapper], sounds=[clap]))
        for _ in range(40):
            p = robot.sense()
            if p.sound_level > 0:
                heard.append(p)
            robot.advance()
    assert len(heard) >= 10 * 3 * 2  # 3 claps, 0.25 s each, a 10 Hz robot
    truth = math.atan2(1.0, 2.0)
    errors = [math.degrees(abs(p.sound_bearing - truth)) for p in heard]
    assert max(errors) < 12 and sum(errors) / len(errors) < 4  # a few degrees
    assert all(p.sound_level == pytest.approx(heard_level(4, math.hypot(2, 1), 0)) for p in heard)
    assert all(math.hypot(p.sound_source[0] - 3, p.sound_source[1] - 3) < 1.5 for p in heard)


def test_operator_events_arrive_once_at_their_time(room):
    events = [ScheduledEvent(0.5, "request", "fax_delivery", (8.0, 1.0)), ScheduledEvent(1.0, "button", "fax_taken")]
    robot = SimRobot(World(room, (1.0, 2.0, 0.0), events=events))
    seen = []
    for _ in range(20):
        seen += [(round(robot.sense().t, 3), e.kind, e.name, e.place) for e in robot.sense().events]
        robot.advance()
    assert seen == [(0.5, "request", "fax_delivery", (8.0, 1.0)), (1.0, "button", "fax_taken", None)]


def test_operator_localization_corrects_the_belief_after_the_delay(room):
    world = World(room, (1.0, 2.0, 0.0), seed=3, localization="operator", localization_delay=2.0)
    world.odometry.reset((3.0, 3.0, 1.0))  # badly lost
    robot = SimRobot(world)
    robot.localize()
    assert robot.sense().localizing
    for _ in range(19):
        robot.advance()
    assert robot.sense().localizing
    robot.advance()
    p = robot.sense()
    assert not p.localizing
    assert math.hypot(p.pose[0] - 1.0, p.pose[1] - 2.0) < 0.25 and abs(p.pose[2]) < math.radians(4)


def test_without_a_localizer_localize_does_nothing(room):
    world = World(room, (1.0, 2.0, 0.0), localization="none")
    world.localize()
    assert not world.localizing


def wander(robot: SimRobot, ticks: int) -> list:
    out = []
    for i in range(ticks):
        p = robot.sense()
        robot.drive(math.cos(i / 30), math.sin(i / 20))
        if i == 50:
            robot.say("help")
        robot.advance()
        out.append((p.t, p.pose, p.true_pose, p.sonar, p.sound_level, p.sound_bearing, p.bumped,
                    [(e.kind, e.name, e.t) for e in p.events]))
    return out


def test_the_same_scenario_and_seed_give_identical_runs():
    scenario = load_scenario(str(DATA / "sim_scenario.yaml"))
    a, b = wander(build_robot(scenario), 300), wander(build_robot(scenario), 300)
    assert a == b
    assert wander(build_robot(scenario, seed=8), 300) != a


def test_people_who_may_be_there_turn_up_as_often_as_the_scenario_says(room):
    maybe = Person("maybe", ((3.0, 3.0),), present=0.5)
    there = sum(len(World(room, (1.0, 2.0, 0.0), seed=s, people=[maybe]).people) for s in range(400))
    assert 160 < there < 240


def test_walkers_follow_their_route_and_give_way(room):
    walker = Person("w", ((6.0, 1.0), (9.0, 1.0)), speed=1.0)
    world = World(room, (1.0, 2.0, 0.0), people=[walker], noise=False)
    xs = []
    for _ in range(60):
        world.step(0.1, 0.0, 0.0)
        xs.append(world.people[0].x)
    assert max(xs) == pytest.approx(9.0) and xs[-1] == pytest.approx(6.0, abs=0.11)
    blocked = World(room, (7.0, 1.0, 0.0), people=[walker], noise=False)
    run(blocked, 3.0)
    assert blocked.people[0].x == pytest.approx(7.0 - 0.23 - 0.25 - 0.05, abs=0.11)
    assert world.nearest_person() == math.inf  # behind the partition, out of sight
