"""Navigation on maps nobody tuned for: the standard GoTo, Wander, the steering, the door physics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from missionctl.compiler import compile_source
from missionctl.deliberative.generate import office
from missionctl.deliberative.planner import planner_for
from missionctl.events import EventStream
from missionctl.executive.executive import Executive
from missionctl.platform import MAX_TURN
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
