"""`missionctl nomad-sim` as a user runs it: a separate process on a pty or a TCP port."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from click.testing import CliRunner

from missionctl.cli import main
from missionctl.diagnostics import RobotFailure
from missionctl.resources import scenario_path
from missionctl.robots.clock import SteppedClock
from missionctl.robots.nomad.driver import NomadConfig, connect

MISSIONCTL = str(Path(sys.executable).with_name("missionctl"))


@pytest.fixture
def nomad_sim() -> Iterator:
    procs: list[subprocess.Popen] = []

    def start(*args: str) -> tuple[subprocess.Popen, str]:
        proc = subprocess.Popen([MISSIONCTL, "nomad-sim", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True)
        procs.append(proc)
        assert proc.stdout is not None
        return proc, proc.stdout.readline().strip()

    yield start
    for p in procs:
        p.kill()
        p.wait(5)


def _log_faults(path: Path):  # type: ignore[no-untyped-def]
    """A JSONL fault log written line by line, as the executive's log is."""
    f = path.open("a", encoding="utf-8")

    def on_fault(kind: str, detail: str) -> None:
        f.write(json.dumps({"type": "fault", "kind": kind, "detail": detail}) + "\n")
        f.flush()

    return on_fault


def test_killed_robot_is_a_failure_at_the_next_exchange_and_the_log_is_intact(nomad_sim, tmp_path: Path) -> None:
    proc, port = nomad_sim("--pty", "--empty", "--lockstep")
    assert port.startswith("/dev/")
    log = tmp_path / "run.jsonl"
    robot = connect(port, 38400, (0.0, 0.0, 0.0), on_fault=_log_faults(log), clock=SteppedClock())
    with pytest.raises(RobotFailure, match="lost the link"):
        with robot:
            for i in range(1000):
                robot.sense()
                robot.drive(0.2, 0.0)
                robot.advance()
                if i == 5:
                    proc.kill()
                    proc.wait()
    assert robot.now() == pytest.approx(0.6)  # the cycle after the kill
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    assert [x["kind"] for x in lines] == ["link"], "noticed at once, not by the host watchdog"


def test_faulty_tcp_link_keeps_the_mission_going_and_logs_faults(nomad_sim, tmp_path: Path) -> None:
    proc, url = nomad_sim("--listen", "127.0.0.1:0", "--empty", "--corrupt", "0.08", "--noise", "0.1",
                          "--seed", "2", "--trace")
    assert url.startswith("socket://127.0.0.1:")
    log = tmp_path / "run.jsonl"
    with connect(url, 38400, (0.0, 0.0, 0.0), on_fault=_log_faults(log),
                 config=NomadConfig(reply_timeout=0.3)) as robot:
        for _ in range(40):
            robot.sense()
            robot.drive(0.2, 0.0)
        assert 0.05 < robot.pose[0] < 0.9 * 0.2  # nine ticks of 0.2 m/s, less its acceleration
    proc.terminate()
    _, err = proc.communicate(timeout=5)
    kinds = {json.loads(line)["kind"] for line in log.read_text().splitlines()}
    assert "stray" in kinds and kinds & {"checksum", "framing"}
    received = [line for line in err.splitlines() if line.startswith("nomad-sim: command: ")]
    assert "nomad-sim: command: vm(79, 0, 0)" in received and received[-1] == "nomad-sim: command: st"
    assert "nomad-sim: fault: reply corrupted" in err


def test_die_after_disconnects_the_robot(nomad_sim) -> None:
    proc, port = nomad_sim("--empty", "--lockstep", "--die-after", "0.5")
    with pytest.raises(RobotFailure, match="lost the link"):
        with connect(port, 38400, (0.0, 0.0, 0.0), clock=SteppedClock()) as robot:
            for _ in range(100):
                robot.sense()
                robot.drive(0.1, 0.0)
                robot.advance()
    assert 0.4 - 1e-9 <= robot.now() <= 0.5 + 1e-9  # the robot's 0.5 s: its fifth vm
    assert proc.wait(5) == 0


@pytest.mark.parametrize("args, code, message", [
    (["--listen", "nonsense"], 1, "--listen expects HOST:PORT"),
    (["--corrupt", "2"], 2, "--corrupt"),
    (["--pty", "--listen", "127.0.0.1:0"], 2, "not both"),
    (["--lockstep", "--delay", "0.5", "--baud", "9600"], 2, "--lockstep cannot be combined with --delay, --baud"),
], ids=["bad listen", "bad probability", "pty and listen", "lockstep and timing"])
def test_bad_options_are_clear_errors(args: list[str], code: int, message: str) -> None:
    r = CliRunner().invoke(main, ["nomad-sim", "--empty", *args])
    assert r.exit_code == code and message in r.stderr and "Traceback" not in r.output


def test_unknown_scenario_is_bad_input() -> None:
    r = CliRunner().invoke(main, ["nomad-sim", "--scenario", "no_such_scenario"])
    assert r.exit_code == 1 and "no_such_scenario" in r.stderr and "Traceback" not in r.output


@pytest.mark.skipif(not scenario_path("helpers").exists(), reason="the helpers scenario is not shipped yet")
def test_scenario_world_is_the_body(nomad_sim) -> None:
    proc, port = nomad_sim("--scenario", "helpers", "--lockstep")
    with connect(port, 38400, (0.0, 0.0, 0.0), clock=SteppedClock()) as robot:
        for _ in range(10):
            p = robot.sense()
            robot.drive(0.2, 0.0)
            robot.advance()
        assert any(r < 6.5 for r in p.sonar), "the walls echo"
        assert 0.05 < robot.pose[0] < 0.9 * 0.2  # nine ticks of 0.2 m/s, less its acceleration
