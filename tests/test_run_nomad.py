"""`missionctl run --robot nomad` end to end against `missionctl nomad-sim` on a pseudo-terminal."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import interrupt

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


def test_the_helpers_mission_is_delivered_on_the_wire_as_in_simulation(tmp_path):
    sim, port = nomad_sim("--scenario", "helpers", "--speed", "10")
    log = tmp_path / "run.jsonl"
    try:
        run = subprocess.run(
            [*MISSIONCTL, "run", "--robot", "nomad", "--port", port, "--map", str(ROOT / "maps" / "office.yaml"),
             "--speed", "10", "--log", str(log), str(ROOT / "missions" / "fax_delivery.cdl")],
            stdin=sim.stdout, capture_output=True, text=True, timeout=150, cwd=ROOT)
    finally:
        stop(sim)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "outcome delivered" in run.stdout
    lines = [json.loads(x) for x in log.read_text().splitlines()]
    assert [x["name"] for x in lines if x["type"] == "outcome"] == ["delivered"]


def _patrol(tmp_path: Path, port: str, *extra: str) -> subprocess.Popen:
    (tmp_path / "patrol.cdl").write_text(WANDER)
    return subprocess.Popen(
        [*MISSIONCTL, "run", "--robot", "nomad", "--port", port, "--map", str(DATA / "two_rooms.yaml"),
         "--log", str(tmp_path / "run.jsonl"), *extra, str(tmp_path / "patrol.cdl")],
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)


def test_a_robot_that_dies_mid_run_stops_the_mission_with_exit_3_within_3_s_and_the_log_intact(tmp_path):
    import threading

    sim, port = nomad_sim("--empty", "--die-after", "2")
    died: list[float] = []

    def watch() -> None:  # when the software robot hangs up, by the wall clock
        for line in sim.stderr:
            if "disconnecting" in line:
                died.append(time.monotonic())

    threading.Thread(target=watch, daemon=True).start()
    try:
        run = _patrol(tmp_path, port)
        run.wait(timeout=20)
        ended = time.monotonic()
    finally:
        stop(sim)
    err = run.stderr.read()
    assert run.returncode == 3, err
    assert died and ended - died[0] < 3.0
    assert "robot failure" in err
    lines = [json.loads(x) for x in (tmp_path / "run.jsonl").read_text().splitlines()]
    assert lines and lines[0]["type"] == "start"
    assert any(x["type"] == "fault" for x in lines)


def _wait_until_driving(log: Path, run: subprocess.Popen, timeout: float = 30) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and run.poll() is None:
        if log.exists() and '"type":"sample"' in log.read_text():
            time.sleep(0.5)
            return
        time.sleep(0.1)
    raise AssertionError("the run never started driving")


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_sigterm_and_ctrl_c_stop_the_robot(tmp_path, sig):
    sim, port = nomad_sim("--empty", "--trace")
    try:
        run = _patrol(tmp_path, port)
        _wait_until_driving(tmp_path / "run.jsonl", run)
        run.send_signal(sig)
        run.wait(timeout=10)
    finally:
        trace = stop(sim)
    assert run.returncode != 0
    commands = [line for line in trace.splitlines() if "command" in line]
    assert commands, trace[-2000:]
    assert " st" in commands[-1] or commands[-1].rstrip().endswith("st"), commands[-3:]


GO_EAST = """
import "standard.cdl";
mission GoEast {
    start state Go: GoTo(east);
    terminal state There: Stop() { on enter { outcome arrived; } }
    Go -> There when AtGoal(east);
}
"""


def run_two_rooms(tmp_path: Path, mission: str, *sim_args: str, timeout: float = 120) -> list[dict]:
    """Run ``mission`` on the two-room map against an empty nomad-sim at 5x; the log's records."""
    sim, port = nomad_sim("--empty", "--speed", "5", *sim_args)
    (tmp_path / "mission.cdl").write_text(mission)
    log = tmp_path / "run.jsonl"
    try:
        run = subprocess.run(
            [*MISSIONCTL, "run", "--robot", "nomad", "--port", port, "--map", str(DATA / "two_rooms.yaml"),
             "--speed", "5", "--quiet", "--log", str(log), str(tmp_path / "mission.cdl")],
            stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    finally:
        stop(sim)
    assert run.returncode == 0, run.stderr[-2000:]
    return [json.loads(x) for x in log.read_text().splitlines()]


def test_dropped_and_corrupted_frames_are_logged_as_faults_and_the_mission_goes_on(tmp_path):
    lines = run_two_rooms(tmp_path, GO_EAST, "--drop", "0.05", "--corrupt", "0.05", "--seed", "3")
    faults = [x for x in lines if x["type"] == "fault"]
    assert faults, "injected faults must show in the log"
    assert {f["kind"] for f in faults} & {"timeout", "checksum", "framing", "stray", "late"}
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
    lines = run_two_rooms(tmp_path, BORED, timeout=60)
    log = tmp_path / "run.jsonl"
    writes = [x for x in lines if x["type"] == "write"]
    assert writes and all(w["by"] == "process Bored" and w["source"] == "mission.cdl:4:27" for w in writes)
    why = subprocess.run([*MISSIONCTL, "why", str(log), "--at", str(lines[-1]["t"]), "--json"],
                         capture_output=True, text=True, cwd=ROOT)
    explained = json.loads(why.stdout)
    assert explained["event"] == "transition Go -> There" and explained["condition"] == "boredom >= 0.5"
    assert [(w["by"], w["count"]) for w in explained["writes"]] == [("initial value", 0), ("process Bored", 5)]
    figures = subprocess.run([*MISSIONCTL, "plot", str(log), "--fig7", str(tmp_path / "fig7.png"),
                              "--trajectory", str(tmp_path / "fig3.png"), "--map", str(DATA / "two_rooms.yaml")],
                             capture_output=True, text=True, cwd=ROOT)
    assert figures.returncode == 0, figures.stderr
    for png in ("fig7.png", "fig3.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
