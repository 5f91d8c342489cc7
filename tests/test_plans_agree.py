"""One truth about plans: check, compile, sim and run agree on what can be planned, and say what closes the way."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from click.testing import CliRunner

from missionctl.app import prepare, simulate
from missionctl.cli import main
from missionctl.diagnostics import BadInput

ROOMS = """
name: {name}
walls:
  - {{points: [[0, 0], [12, 0], [12, 6], [0, 6], [0, 0]], thickness: 0.15}}
  - {{points: [[6, 0], [6, {lo}]], thickness: 0.15}}
  - {{points: [[6, {hi}], [6, 6]], thickness: 0.15}}
obstacles: {obstacles}
rooms:
  east_room: {{polygon: [[6, 0], [12, 0], [12, 6], [6, 6]], door: [[6, {lo}], [6, {hi}]]}}
places:
  home: [1.5, 1.5, 0]
  east: [10, 4]
"""
MISSION = """
import "standard.cdl";
mission Visit {
    start state Idle: Stop();
    state Go: GoTo(GOAL);
    terminal state There: Stop() { on enter { outcome arrived; } }
    Idle -> Go when request(go);
    Go -> There when AtGoal(GOAL);
}
"""


def world(tmp_path: Path, *, lo: float = 2.5, hi: float = 3.5, obstacles: str = "[]", goal: str = "east") -> Path:
    (tmp_path / "map.yaml").write_text(ROOMS.format(name="rooms", lo=lo, hi=hi, obstacles=obstacles))
    (tmp_path / "m.cdl").write_text(MISSION.replace("GOAL", goal))
    (tmp_path / "s.yaml").write_text(textwrap.dedent("""\
        name: visit
        map: map.yaml
        mission: m.cdl
        duration: 60 s
        events:
          - {at: 1 s, request: go, from: east}
        """))
    return tmp_path


def cli(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, list(args))
    assert "Traceback" not in result.output
    return result.exit_code, result.output


def test_check_refuses_what_compile_refuses_and_names_the_narrow_door(tmp_path):
    w = world(tmp_path, lo=2.7, hi=3.3)  # a 0.6 m door
    for command in ("check", "compile"):
        code, out = cli(command, str(w / "m.cdl"), "--map", str(w / "map.yaml"))
        assert code == 1, command
        assert "cannot plan state 'Go'" in out and "m.cdl:5:" in out
        assert "the door of room 'east_room' is 0.60 m wide" in out and "needs 0.66 m" in out


def test_an_obstacle_in_front_of_a_door_is_named(tmp_path):
    w = world(tmp_path, obstacles="[{circle: [6.6, 3], radius: 0.3}]")
    code, out = cli("check", str(w / "m.cdl"), "--map", str(w / "map.yaml"))
    assert code == 1
    assert "the obstacle at (6.60, 3.00) in front of the door of room 'east_room' closes the way" in out


def test_sim_refuses_a_mission_whose_static_goal_cannot_be_planned(tmp_path):
    w = world(tmp_path, lo=2.7, hi=3.3)
    with pytest.raises(BadInput, match="cannot plan state 'Go'"):
        prepare(str(w / "s.yaml"))
    code, out = cli("sim", "--scenario", str(w / "s.yaml"), "--quiet")
    assert code == 1 and "east_room" in out


def test_a_plan_that_fails_at_run_time_is_in_the_summary(tmp_path):
    w = world(tmp_path, lo=2.7, hi=3.3, goal="requester")  # known only when the request comes
    summary = simulate(prepare(str(w / "s.yaml")))
    (fault,) = summary.faults
    assert fault["kind"] == "plan" and "east_room" in fault["detail"]
    code, out = cli("sim", "--scenario", str(w / "s.yaml"), "--quiet")
    assert code == 0 and "fault (plan)" in out


def test_check_warns_of_an_exception_shadowed_by_an_earlier_one(tmp_path):
    (tmp_path / "m.cdl").write_text(MISSION.replace("GOAL", "east").replace("Go -> There", """
    exception Quick when no_progress(20 s) -> recover localize;
    exception Slow when no_progress(45 s) -> replan;
    Go -> There"""))
    code, out = cli("check", str(tmp_path / "m.cdl"))
    assert code == 0, out
    assert "m.cdl:10:5: warning: never fires: exception 'Quick' (line 9)" in out


def test_check_warns_when_a_states_avoidance_cannot_pass_the_door_on_any_route(tmp_path):
    w = world(tmp_path, lo=2.55, hi=3.45)  # a 0.9 m door: a centre-measured margin over 0.45 m cannot pass
    (w / "m.cdl").write_text(MISSION.replace("GoTo(GOAL)", "GoTo(GOAL, safety_margin = 0.5 m)").replace("GOAL", "east"))
    code, out = cli("check", str(w / "m.cdl"), "--map", str(w / "map.yaml"))
    assert code == 0, out
    assert "m.cdl:5:5: warning: state 'Go': its avoidance (safety margin 0.5 m from the robot's centre) cannot " \
           "pass the door of room 'east_room' (0.90 m wide) on any route to its goal" in out
    assert "the largest margin that fits is 0.44 m" in out or "the largest margin that fits is 0.45 m" in out
    (w / "m.cdl").write_text(MISSION.replace("GoTo(GOAL)", "GoTo(GOAL, safety_margin = 0.4 m)").replace("GOAL", "east"))
    code, out = cli("check", str(w / "m.cdl"), "--map", str(w / "map.yaml"))
    assert code == 0 and "warning" not in out
