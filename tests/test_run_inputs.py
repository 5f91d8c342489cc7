"""Bad input to `missionctl run` never moves the robot, and its log is always JSON (issue 15)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import interrupt

from missionctl.app import prepare, simulate
from missionctl.cli import main
from missionctl.events import Event, Sample
from missionctl.report.log import JsonlLog

ROOT = Path(__file__).resolve().parents[1]
TWO_ROOMS = Path(__file__).parent / "data" / "exec" / "two_rooms.yaml"
MISSIONCTL = [sys.executable, "-m", "missionctl"]

GO_EAST = """
import "standard.cdl";
mission GoEast {
    start state Go: GoTo(east);
    terminal state There: Stop() { on enter { outcome arrived; } }
    Go -> There when AtGoal(east);
}
"""


class Traced:
    """`nomad-sim --trace` in lockstep on a pty; ``commands()`` is every command it received."""

    def __init__(self, *args: str):
        self.proc = subprocess.Popen([*MISSIONCTL, "nomad-sim", "--pty", "--empty", "--lockstep", "--trace", *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
        self.port = self.proc.stdout.readline().strip()
        self._commands: list[str] = []
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        for line in self.proc.stderr:
            if line.startswith("nomad-sim: command: "):
                self._commands.append(line.split(": ", 2)[2].strip())

    def commands(self) -> list[str]:
        interrupt(self.proc, 5.0)
        self._thread.join(10)
        return self._commands


@pytest.mark.parametrize("start, message", [
    pytest.param("nan,1,0", "must be finite numbers", id="nan"),
    pytest.param("1e400,1,0", "must be finite numbers", id="1e400"),
    pytest.param("1,1,inf", "must be finite numbers", id="infinite heading"),
    pytest.param("500,500", "start (500.00, 500.00) is outside map 'two_rooms'", id="outside the map"),
    pytest.param("6,1", "start (6.00, 1.00) is inside a wall", id="in a wall"),
    pytest.param("0.1,0.1", "has no room for the robot", id="no room"),
    pytest.param("hme", "did you mean 'home'", id="misspelt place"),
])
def test_a_bad_start_is_refused_before_the_port_is_opened(tmp_path: Path, start: str, message: str) -> None:
    (tmp_path / "m.cdl").write_text(GO_EAST)
    r = CliRunner().invoke(main, ["run", "--robot", "nomad", "--port", "/dev/no-such-robot", "--map", str(TWO_ROOMS),
                                  "--start", start, str(tmp_path / "m.cdl")])
    assert r.exit_code == 1 and "--start" in r.output and message in r.output, r.output
    assert "port" not in r.output and "Traceback" not in r.output  # the robot's port was never opened


def test_the_robot_hears_nothing_from_a_run_with_a_bad_start(tmp_path: Path) -> None:
    robot = Traced()
    (tmp_path / "m.cdl").write_text(GO_EAST)
    try:
        for start in ("nan,1,0", "500,500"):
            r = CliRunner().invoke(main, ["run", "--robot", "nomad", "--port", robot.port, "--map", str(TWO_ROOMS),
                                          "--start", start, "--lockstep", str(tmp_path / "m.cdl")])
            assert r.exit_code == 1 and "--start" in r.output, r.output
    finally:
        commands = robot.commands()
    assert commands == []


NARROW = """
name: narrow
walls:
  - {points: [[0, 0], [12, 0], [12, 6], [0, 6], [0, 0]], thickness: 0.15}
  - {points: [[6, 0], [6, 2.7]], thickness: 0.15}
  - {points: [[6, 3.3], [6, 6]], thickness: 0.15}
rooms:
  east_room: {polygon: [[6, 0], [12, 0], [12, 6], [6, 6]], door: [[6, 2.7], [6, 3.3]]}
places:
  home: [1.5, 1.5, 0]
"""
FETCH = """
import "standard.cdl";
mission Fetch {
    start state Idle: Stop();
    state Go: GoTo(requester);
    terminal state There: Stop() { on enter { outcome arrived; } }
    terminal state GaveUp: Stop() { on enter { outcome gave_up; } }
    Idle -> Go when request(go);
    Go -> There when AtGoal(requester);
    Go -> GaveUp when time_in_state >= 3 s;
}
"""


def test_a_plan_that_fails_on_the_robot_sends_no_motion(tmp_path: Path) -> None:
    """The request comes from behind a door too narrow for the robot: the plan fails, and the robot holds still."""
    (tmp_path / "map.yaml").write_text(NARROW)
    (tmp_path / "m.cdl").write_text(FETCH)
    (tmp_path / "session.events").write_text("0.5 s request go from 9,3\n")
    log = tmp_path / "run.jsonl"
    robot = Traced()
    try:
        r = CliRunner().invoke(main, ["run", "--robot", "nomad", "--port", robot.port, "--map",
                                      str(tmp_path / "map.yaml"), "--lockstep", "--quiet", "--events",
                                      str(tmp_path / "session.events"), "--log", str(log), str(tmp_path / "m.cdl")])
    finally:
        commands = robot.commands()
    assert r.exit_code == 0, r.output
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    (fault,) = [x for x in lines if x["type"] == "fault"]
    assert fault["kind"] == "plan" and fault["state"] == "Go"
    assert [x["name"] for x in lines if x["type"] == "outcome"] == ["gave_up"]
    motion = [c for c in commands if c.startswith("vm(")]
    assert len(motion) > 30 and set(motion) == {"vm(0, 0, 0)"}, "the robot never moved"


def test_a_plan_that_fails_in_simulation_holds_the_robot_still(tmp_path: Path) -> None:
    (tmp_path / "map.yaml").write_text(NARROW)
    (tmp_path / "m.cdl").write_text(FETCH)
    (tmp_path / "s.yaml").write_text(textwrap.dedent("""\
        name: fetch
        map: map.yaml
        mission: m.cdl
        duration: 20 s
        events:
          - {at: 1 s, request: go, from: [9, 3]}
        """))
    seen: list[Event] = []
    summary = simulate(prepare(str(tmp_path / "s.yaml")), listeners=[seen.append])
    assert summary.outcome == "gave_up" and [f["kind"] for f in summary.faults] == ["plan"]
    poses = [e.pose for e in seen if e.type == "sample"]
    assert len(poses) > 3 and all(math.dist(p[:2], poses[0][:2]) < 0.01 for p in poses)


OBJECTS = """
import "standard.cdl";
mission Look {
    start state Go: GoTo(east);
    terminal state There: Stop() { on enter { outcome arrived; } }
    Go -> There when AtGoal(east) or object_distance(cup) < 1 m;
}
"""


def test_a_condition_reading_an_infinite_distance_logs_null_and_the_log_is_json(tmp_path: Path) -> None:
    (tmp_path / "m.cdl").write_text(OBJECTS)
    (tmp_path / "s.yaml").write_text(textwrap.dedent(f"""\
        name: look
        map: {TWO_ROOMS}
        mission: m.cdl
        duration: 120 s
        """))
    log = JsonlLog(tmp_path / "run.jsonl")
    try:
        simulate(prepare(str(tmp_path / "s.yaml")), listeners=[log])
    finally:
        log.close()
    text = (tmp_path / "run.jsonl").read_text()
    lines = [json.loads(x, parse_constant=lambda token: pytest.fail(f"{token} in the log")) for x in text.splitlines()]
    (trigger,) = [x for x in lines if x["type"] == "trigger"]
    assert trigger["values"] == {"at_goal(east, 0.5 m)": True, "object_distance(cup)": None}  # no cup: infinitely far


def test_the_log_writes_a_number_that_is_not_finite_as_null_so_every_line_is_json(tmp_path: Path) -> None:
    log = JsonlLog(tmp_path / "run.jsonl")
    try:
        log(Sample(0.0, state="Idle", pose=(0.0, 0.0, 0.0), belief=(0.0, 0.0, 0.0)))
        log(Sample(0.1, state="Idle", pose=(math.nan, 0.0, 0.0), belief=(math.inf, 1.23456, 0.0)))
    finally:
        log.close()

    def refuse(token: str) -> None:
        raise ValueError(token)

    lines = [json.loads(line, parse_constant=refuse) for line in (tmp_path / "run.jsonl").read_text().splitlines()]
    assert lines[1]["pose"] == [None, 0.0, 0.0] and lines[1]["belief"] == [None, 1.235, 0.0]


def test_lockstep_and_a_speed_are_not_both_given(tmp_path: Path) -> None:
    (tmp_path / "m.cdl").write_text(GO_EAST)
    r = CliRunner().invoke(main, ["run", "--robot", "nomad", "--port", "/dev/no-such-robot", "--map", str(TWO_ROOMS),
                                  "--lockstep", "--speed", "10", str(tmp_path / "m.cdl")])
    assert r.exit_code == 2 and "give --speed or --lockstep, not both" in r.output
