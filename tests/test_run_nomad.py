"""`missionctl run --robot nomad` end to end against `missionctl nomad-sim` on a pseudo-terminal."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import interrupt

from missionctl.cli import main

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data" / "exec"
MISSIONCTL = [sys.executable, "-m", "missionctl"]

WANDER = """
import "standard.cdl";
mission Patrol {
    start state Go: GoTo(east);
    state Back: GoTo(west);
    Go -> Back when AtGoal(east);
    Back -> Go when AtGoal(west);
}
"""


def nomad_sim(*args: str) -> tuple[subprocess.Popen, str]:
    sim = subprocess.Popen([*MISSIONCTL, "nomad-sim", "--pty", *args], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, cwd=ROOT)
    port = sim.stdout.readline().strip()
    assert port.startswith("/dev/"), sim.stderr.read()
    return sim, port


def stop(proc: subprocess.Popen) -> str:
    interrupt(proc, 5.0)
    return proc.stderr.read() if proc.stderr else ""


#: only against a program that hangs: a run in lockstep takes what the machine's speed makes it, and the
#: mission's own time limits fail it first
HANG = 600


@pytest.mark.slow
def test_the_helpers_mission_is_delivered_on_the_wire_as_in_simulation(tmp_path):
    """Both ends in lockstep (a tick of robot time per vm): what happens does not depend on how busy the machine is."""
    sim, port = nomad_sim("--scenario", "helpers", "--lockstep")
    log = tmp_path / "run.jsonl"
    try:
        run = subprocess.run(
            [*MISSIONCTL, "run", "--robot", "nomad", "--port", port, "--map", str(ROOT / "maps" / "office.yaml"),
             "--lockstep", "--log", str(log), str(ROOT / "missions" / "fax_delivery.cdl")],
            stdin=sim.stdout, capture_output=True, text=True, timeout=HANG, cwd=ROOT)
    finally:
        stop(sim)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "outcome delivered" in run.stdout
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    assert [x["name"] for x in lines if x["type"] == "outcome"] == ["delivered"]
    assert lines[-1]["type"] == "end" and lines[-1]["ticks"] == round(lines[-1]["sim_time"] / 0.1) + 1


def _patrol(tmp_path: Path, port: str, *extra: str) -> subprocess.Popen:
    (tmp_path / "patrol.cdl").write_text(WANDER)
    return subprocess.Popen(
        [*MISSIONCTL, "run", "--robot", "nomad", "--port", port, "--map", str(DATA / "two_rooms.yaml"),
         "--lockstep", "--quiet", "--log", str(tmp_path / "run.jsonl"), *extra, str(tmp_path / "patrol.cdl")],
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)


def test_a_robot_that_dies_mid_run_stops_the_mission_with_exit_3_at_once_and_the_log_intact(tmp_path):
    sim, port = nomad_sim("--empty", "--lockstep", "--die-after", "2")
    try:
        run = _patrol(tmp_path, port)
        run.wait(timeout=HANG)
    finally:
        stop(sim)
    err = run.stderr.read()
    assert run.returncode == 3, err
    assert "robot failure" in err and "lost the link" in err
    lines = [json.loads(x) for x in (tmp_path / "run.jsonl").read_text().splitlines()]
    assert lines and lines[0]["type"] == "start"
    link = [x for x in lines if x["type"] == "fault" and x["kind"] == "link"]
    # the robot hangs up at its 2.0 s, the 20th vm's reply (which the host may or may not get first)
    assert link and 1.9 - 1e-9 <= link[0]["t"] <= 2.0 + 1e-9, "noticed in the cycle the robot hung up in"
    assert lines[-1]["type"] == "fault" and lines[-1]["kind"] == "robot"


class Trace:
    """nomad-sim's --trace, read as it comes (so its pipe never fills): the commands, and the first motion."""

    def __init__(self, sim: subprocess.Popen):
        self.commands: list[str] = []
        self.moving = threading.Event()
        self._thread = threading.Thread(target=self._read, args=(sim.stderr,), daemon=True)
        self._thread.start()

    def _read(self, stream) -> None:
        for line in stream:
            if line.startswith("nomad-sim: command: "):
                command = line.split(": ", 2)[2].strip()
                self.commands.append(command)
                if command.startswith("vm(") and not command.startswith("vm(0, 0,"):
                    self.moving.set()

    def ended(self) -> list[str]:
        self._thread.join(10)
        return self.commands


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_sigterm_ctrl_c_and_sighup_stop_the_robot_and_keep_the_log(tmp_path, sig):
    sim = subprocess.Popen([*MISSIONCTL, "nomad-sim", "--pty", "--empty", "--lockstep", "--trace"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    port = sim.stdout.readline().strip()
    trace = Trace(sim)
    try:
        run = _patrol(tmp_path, port)
        assert trace.moving.wait(HANG), "the run never started driving"
        run.send_signal(sig)
        code = run.wait(timeout=HANG)
    finally:
        interrupt(sim, 5.0)
    commands = trace.ended()
    assert code == {signal.SIGINT: 130}.get(sig, 128 + sig), run.stderr.read()
    assert commands[-1] == "st", commands[-3:]
    lines = [json.loads(x) for x in (tmp_path / "run.jsonl").read_text().splitlines()]
    assert lines[0]["type"] == "start"  # and every line whole: the log is kept


GO_EAST = """
import "standard.cdl";
mission GoEast {
    start state Go: GoTo(east);
    terminal state There: Stop() { on enter { outcome arrived; } }
    Go -> There when AtGoal(east);
}
"""


def run_two_rooms(tmp_path: Path, mission: str, *sim_args: str) -> list[dict]:
    """Run ``mission`` on the two-room map against an empty nomad-sim, both in lockstep; the log's records."""
    sim, port = nomad_sim("--empty", "--lockstep", *sim_args)
    (tmp_path / "mission.cdl").write_text(mission)
    log = tmp_path / "run.jsonl"
    try:  # the host side in this process: the wire, and the robot's process at its other end, are real
        run = CliRunner().invoke(main, ["run", "--robot", "nomad", "--port", port, "--map",
                                        str(DATA / "two_rooms.yaml"), "--lockstep", "--quiet", "--log", str(log),
                                        str(tmp_path / "mission.cdl")])
    finally:
        stop(sim)
    assert run.exit_code == 0, run.output[-2000:]
    return [json.loads(x) for x in log.read_text().splitlines()]


@pytest.mark.slow
def test_dropped_and_corrupted_frames_are_logged_as_faults_and_the_mission_goes_on(tmp_path):
    # in lockstep the draws meet the same replies every run: this seed loses one (waited out, 1 s) and
    # damages eleven, never three in a row (which the host watchdog would rightly take for a dead robot)
    lines = run_two_rooms(tmp_path, GO_EAST, "--drop", "0.005", "--corrupt", "0.05", "--seed", "2")
    faults = [x for x in lines if x["type"] == "fault"]
    assert {"timeout", "checksum"} <= {f["kind"] for f in faults}, "the lost and the damaged replies show in the log"
    assert [x["name"] for x in lines if x["type"] == "outcome"] == ["arrived"]


BORED = """
import "standard.cdl";
motivation boredom = 0;
process Bored every 2 s { boredom += 0.1; }
mission Errand {
    start state Go: GoTo(east);
    terminal state There: Stop() { on enter { outcome arrived; } }
    Go -> There when AtGoal(east);
    any -> There when boredom >= 0.5 { outcome bored; }
}
"""


def test_a_run_on_the_wire_logs_its_writes_and_its_log_is_explained_and_plotted(tmp_path):
    """The same executive on a Nomad: write events, `why` and `plot` work on its log as on a simulated one."""
    lines = run_two_rooms(tmp_path, BORED)
    log = tmp_path / "run.jsonl"
    writes = [x for x in lines if x["type"] == "write"]
    assert writes and all(w["by"] == "process Bored" and w["source"] == "mission.cdl:4:27" for w in writes)
    # the log is read in this process: the run on the wire is what needs real processes
    why = CliRunner().invoke(main, ["why", str(log), "--at", str(lines[-1]["t"]), "--json"])
    explained = json.loads(why.stdout)
    assert explained["event"] == "transition Go -> There" and explained["condition"] == "boredom >= 0.5"
    assert [(w["by"], w["count"]) for w in explained["writes"]] == [("initial value", 0), ("process Bored", 5)]
    figures = CliRunner().invoke(main, ["plot", str(log), "--fig7", str(tmp_path / "fig7.png"), "--trajectory",
                                        str(tmp_path / "fig3.png"), "--map", str(DATA / "two_rooms.yaml")])
    assert figures.exit_code == 0, figures.output
    for png in ("fig7.png", "fig3.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
