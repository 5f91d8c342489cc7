"""The Nomad driver against the software robot on a real pseudo-terminal pair and TCP loopback."""

from __future__ import annotations

import io
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path
from typing import Iterator

import pytest

from missionctl.diagnostics import BadInput, RobotFailure
from missionctl.robots.nomad.driver import NomadConfig, connect
from missionctl.robots.nomad.operator import ScriptedEvents, TerminalInput, parse_command
from missionctl.robots.nomad.server import GREETING as server_greeting
from missionctl.robots.nomad.server import (FaultPlan, KinematicBody, NomadServer, PtyChannel, listen,
                                            serve_tcp)

FAST = NomadConfig(reply_timeout=0.3)


class WallBody(KinematicBody):
    """An empty world with a wall across x = ``wall``: sonar 0 sees it, the bumpers feel it."""

    def __init__(self, wall: float, log: list[tuple[str, str]]):
        super().__init__()
        self.wall, self.log = wall, log

    def step(self, dt: float) -> None:
        super().step(dt)
        x, y, th = self.pose
        self.pose = (min(x, self.wall - 0.23), y, th)

    def sonar(self) -> tuple[float, ...]:
        return (self.wall - self.pose[0] - 0.23,) + (math.inf,) * 15

    def bumpers(self) -> int:
        touching = self.pose[0] >= self.wall - 0.23 - 1e-6
        if touching and ("contact", "") not in self.log:
            self.log.append(("contact", ""))
        return 0b100 if touching else 0


class Robot:
    """A software robot served from a thread; ``events`` is what it saw and did."""

    def __init__(self, body: KinematicBody | None = None, faults: FaultPlan | None = None, **kw: object):
        self.events: list[tuple[str, str]] = []
        self.body = body or KinematicBody()
        self.server = NomadServer(self.body, faults=faults, on_event=self._note, **kw)  # type: ignore[arg-type]
        self.channel = PtyChannel()
        self.path = self.channel.path
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.server.serve, args=(self.channel, self.stop), daemon=True)
        self.thread.start()

    def _note(self, kind: str, detail: str) -> None:
        self.events.append((kind, detail))

    def commands(self) -> list[str]:
        return [d for k, d in self.events if k == "command"]

    def close(self) -> None:
        self.stop.set()
        self.thread.join(2)
        self.channel.close()


@pytest.fixture
def sim() -> Iterator[Robot]:
    r = Robot()
    yield r
    r.close()


def test_setup_sequence_and_units(sim: Robot) -> None:
    with connect(sim.path, 38400, (2.0, 6.0, math.pi / 2), config=FAST) as robot:
        p = robot.sense()
        assert p.pose == pytest.approx((2.0, 6.0, math.pi / 2))
        assert p.true_pose is None and len(p.sonar) == 16 and all(r == math.inf for r in p.sonar)
        robot.drive(0.0, 0.3)  # straight ahead in the map: +y
        assert sim.commands()[:6] == ["conf_tm(2)", "ac(200, 300, 300)", "sp(200, 450, 450)",
                                      "conf_sn(15, " + repr(tuple(range(16))) + ")",
                                      "conf_ir(5, " + repr(tuple(range(16))) + ")", "ct(255, 255, 255, 255, 15, 0, 0)"]
        assert sim.commands()[-1] == "vm(118, 0, 0)"  # 0.3 m/s = 11.8 in/s
        for _ in range(10):
            robot.advance()
            robot.sense()
            robot.drive(0.0, 0.3)
        last = robot.sense()
        x, y, th = last.pose
        assert last.sonar_pose == last.pose  # the readings came in the reply that carried the registers
    assert sim.commands()[-1] == "st"
    # believed pose: the registers' motion, turned into the map frame from the start pose
    bx, by, bth = sim.body.pose
    assert (x, y) == pytest.approx((2.0 - by, 6.0 + bx), abs=0.003)
    assert 0.25 < y - 6.0 < 0.4


def test_set_pose_reanchors_the_belief_and_the_nomad_sees_no_objects(sim: Robot) -> None:
    """MissionLab's Localize on the real robot: the odometry is re-anchored in software; no camera, no objects."""
    with connect(sim.path, 38400, (2.0, 6.0, math.pi / 2), config=FAST) as robot:
        p = robot.sense()
        assert p.objects == () and robot.max_speed == FAST.max_speed
        robot.set_pose((15.0, 12.0, math.pi))
        assert robot.sense().pose == pytest.approx((15.0, 12.0, math.pi))
        for _ in range(10):
            robot.drive(-0.3, 0.0)  # along the believed -x: straight ahead, facing "180 deg"
            robot.advance()
            robot.sense()
        x, y, th = robot.sense().pose
    assert 14.55 < x < 14.8 and y == pytest.approx(12.0, abs=0.01) and th == pytest.approx(math.pi, abs=0.01)
    bx, by, _ = sim.body.pose  # the body went straight ahead in its own frame, as far
    assert math.hypot(bx, by) == pytest.approx(15.0 - x, abs=0.01)


def test_advance_keeps_ten_hertz_by_the_wall_clock(sim: Robot) -> None:
    with connect(sim.path, 38400, (0.0, 0.0, 0.0), config=FAST) as robot:
        t0 = robot.now()
        for _ in range(10):
            robot.sense()
            robot.drive(0.1, 0.0)
            t = robot.advance()
        assert 0.9 < t - t0 < 1.5


def test_zr_that_answers_only_when_done_is_waited_for() -> None:
    sim = Robot(zr_duration=0.6, zr_reply_when_done=True)
    try:
        t0 = time.monotonic()
        with connect(sim.path, 38400, (0.0, 0.0, 0.0), config=NomadConfig(zero_axes=True, reply_timeout=0.3)):
            assert time.monotonic() - t0 >= 0.6
        assert "zr" in sim.commands()
    finally:
        sim.close()


def test_speech_goes_through_tk(sim: Robot) -> None:
    with connect(sim.path, 38400, (0.0, 0.0, 0.0), config=FAST) as robot:
        robot.say("please load the fax " * 20)
    said = [d for k, d in sim.events if k == "say"]
    assert " ".join(said) == ("please load the fax " * 20).strip() and len(said) == 2


def test_bumper_contact_stops_the_robot_within_one_cycle() -> None:
    sim = Robot(WallBody(0.8, log=[]))
    sim.body.log = sim.events  # type: ignore[attr-defined]
    try:
        with connect(sim.path, 38400, (0.0, 0.0, 0.0), config=FAST) as robot:
            bumped = False
            for _ in range(40):
                p = robot.sense()
                if p.bumped:
                    bumped = True
                    break
                robot.drive(0.5, 0.0)
                robot.advance()
            assert bumped
            assert min(p.sonar) == pytest.approx(0.0, abs=0.03)
            assert p.pose[0] + 0.23 + p.sonar[0] == pytest.approx(0.8, abs=0.03)  # the front echo is the wall
        i = sim.events.index(("contact", ""))
        after = [d for k, d in sim.events[i:] if k == "command"]
        assert after[0] == "st", "the reply that showed the contact was followed by st at once"
        assert sim.server.velocity == (0, 0, 0)
    finally:
        sim.close()


def test_corrupt_dropped_noisy_and_refused_replies_are_faults_and_the_loop_goes_on() -> None:
    sim = Robot(faults=FaultPlan(drop=0.03, corrupt=0.06, nak=0.03, noise=0.1, seed=3))
    faults: list[tuple[str, str]] = []
    try:
        with connect(sim.path, 38400, (0.0, 0.0, 0.0), config=FAST,
                     on_fault=lambda kind, detail: faults.append((kind, detail))) as robot:
            for _ in range(60):
                robot.sense()
                robot.drive(0.2, 0.0)
        kinds = {k for k, _ in faults}
        assert {"timeout", "nak", "stray"} <= kinds and kinds & {"checksum", "framing"}
        assert sim.body.pose[0] > 0.1, "the robot kept moving"
    finally:
        sim.close()


def test_robot_that_dies_mid_run_is_a_robot_failure_within_3_s() -> None:
    sim = Robot(faults=FaultPlan(die_after=0.5))
    faults: list[tuple[str, str]] = []
    try:
        robot = connect(sim.path, 38400, (0.0, 0.0, 0.0), on_fault=lambda k, d: faults.append((k, d)))
        with pytest.raises(RobotFailure, match="lost the link") as failure:
            with robot:
                while True:
                    robot.sense()
                    robot.drive(0.2, 0.0)
                    robot.advance()
                    died_by = time.monotonic()
        assert time.monotonic() - died_by < 3.0
        assert faults and faults[-1][0] == "link", "the fault was reported before the failure was raised"
        assert "st" in str(failure.value)
    finally:
        sim.close()


def test_robot_that_falls_silent_trips_the_host_watchdog() -> None:
    sim = Robot(faults=FaultPlan(hang_after=0.3))
    faults: list[tuple[str, str]] = []
    try:
        robot = connect(sim.path, 38400, (0.0, 0.0, 0.0), on_fault=lambda k, d: faults.append((k, d)),
                        config=NomadConfig(reply_timeout=0.5))
        t0 = time.monotonic()
        with pytest.raises(RobotFailure, match=r"no valid reply .* 3 requests in a row \(0.5 s each\)"):
            with robot:
                while time.monotonic() - t0 < 10:
                    robot.sense()
                    robot.drive(0.2, 0.0)
                    robot.advance()
        assert time.monotonic() - t0 < 4.0  # 0.3 s, 3 misses of 0.5 s, then st
        assert [k for k, _ in faults][-4:] == ["timeout", "timeout", "timeout", "watchdog"]
    finally:
        sim.close()


def test_robot_watchdog_stops_a_robot_whose_host_went_quiet(sim: Robot) -> None:
    robot = connect(sim.path, 38400, (0.0, 0.0, 0.0), config=NomadConfig(robot_timeout=1))
    robot.drive(0.3, 0.0)
    robot.link.close()  # the host vanishes without a word (no st)
    time.sleep(1.4)
    assert ("watchdog", "no command for 1 s: motion aborted") in sim.events
    assert sim.server.velocity == (0, 0, 0)


def test_close_sends_st_once_and_an_exception_still_stops_the_robot(sim: Robot) -> None:
    robot = connect(sim.path, 38400, (0.0, 0.0, 0.0), config=FAST)
    with pytest.raises(ZeroDivisionError):
        with robot:
            robot.drive(0.3, 0.0)
            1 / 0
    robot.close()
    assert sim.commands()[-1] == "st" and sim.commands().count("st") == 1
    assert sim.server.velocity == (0, 0, 0)


def test_tcp_link_with_the_daemon_greeting() -> None:
    body = KinematicBody()
    server = NomadServer(body)
    stop = threading.Event()
    listener = listen("127.0.0.1", 0)
    url = "socket://127.0.0.1:%d" % listener.getsockname()[1]
    thread = threading.Thread(target=serve_tcp, args=(server, listener, stop), daemon=True)
    thread.start()
    try:
        with connect(url, 38400, (0.0, 0.0, 0.0), config=FAST) as robot:
            assert robot.link.greeting in (b"", server_greeting)  # pyserial may have flushed it
            for _ in range(5):
                robot.sense()
                robot.drive(0.2, 0.0)
                robot.advance()
        assert body.pose[0] > 0.05 and server.velocity == (0, 0, 0)
    finally:
        stop.set()
        thread.join(2)


def test_unusable_port_is_bad_input() -> None:
    with pytest.raises(BadInput, match="cannot open the robot's port"):
        connect("/dev/no-such-tty", 38400, (0.0, 0.0, 0.0))


_DRIVER = textwrap.dedent("""
    import sys
    from missionctl.robots.nomad.driver import connect, sigterm_exits
    with sigterm_exits(), connect(sys.argv[1], 38400, (0.0, 0.0, 0.0)) as robot:
        print("ready", flush=True)
        while True:
            robot.sense()
            robot.drive(0.3, 0.0)
            robot.advance()
""")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_and_sigterm_send_st(sim: Robot, sig: signal.Signals) -> None:
    proc = subprocess.Popen([sys.executable, "-c", _DRIVER, sim.path], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
        time.sleep(0.3)
        assert sim.server.velocity != (0, 0, 0)
        proc.send_signal(sig)
        proc.wait(5)
    finally:
        proc.kill()
    assert sim.commands()[-1] == "st"
    assert sim.server.velocity == (0, 0, 0)
    assert "Traceback" not in proc.stderr.read() or sig == signal.SIGINT


# --- operator input ---------------------------------------------------------

PLACES = {"office_12": (10.0, 2.0), "fax_room": (31.0, 10.0)}


def test_operator_commands() -> None:
    e = parse_command("request fax_delivery from office_12", 4.0, PLACES.__getitem__)
    assert (e.kind, e.name, e.t, e.place) == ("request", "fax_delivery", 4.0, (10.0, 2.0))
    assert parse_command("press fax_loaded", 1.0).kind == "button"
    assert parse_command("request fax_delivery from 3,4.5", 1.0).place == (3.0, 4.5)
    with pytest.raises(ValueError, match="did you mean 'press'"):
        parse_command("pres fax_loaded", 0.0)
    with pytest.raises(ValueError, match="unknown place 'office_13'"):
        parse_command("request fax_delivery from office_13", 0.0, PLACES.__getitem__)


def test_typed_commands_arrive_in_the_percepts(sim: Robot) -> None:
    read_fd, write_fd = os.pipe()
    errors: list[str] = []
    with open(read_fd) as stream, open(write_fd, "w") as typed:
        terminal = TerminalInput(stream, PLACES.__getitem__, errors.append)
        with connect(sim.path, 38400, (0.0, 0.0, 0.0), config=FAST, operator=terminal) as robot:
            typed.write("request fax_delivery from office_12\nhello\npress fax_loaded\n")
            typed.flush()
            events = []
            for _ in range(10):
                events += robot.sense().events
                robot.drive(0.0, 0.0)
                if len(events) == 2:
                    break
                robot.advance()
    assert [(e.kind, e.name, e.place) for e in events] == [("request", "fax_delivery", (10.0, 2.0)),
                                                          ("button", "fax_loaded", None)]
    assert errors and "unknown command 'hello'" in errors[0]


def test_scripted_events_file(tmp_path: Path) -> None:
    f = tmp_path / "session.events"
    f.write_text("# a rehearsal\n5 s request fax_delivery from office_12\n\n1.5 min press fax_taken\n"
                 "12 press fax_loaded   # bare number: seconds\n")
    script = ScriptedEvents.from_file(f, PLACES.__getitem__)
    assert script.poll(4.9) == []
    assert [(e.name, e.t) for e in script.poll(20.0)] == [("fax_delivery", 5.0), ("fax_loaded", 12.0)]
    assert [(e.kind, e.t) for e in script.poll(1000.0)] == [("button", 90.0)]


def test_bad_events_file_names_line_and_column(tmp_path: Path) -> None:
    f = tmp_path / "bad.events"
    f.write_text("5 s request fax_delivery from office_13\nsoon press fax_loaded\n3 s pres fax_loaded\n")
    with pytest.raises(BadInput) as e:
        ScriptedEvents.from_file(f, PLACES.__getitem__)
    rendered = [d.render() for d in e.value.diagnostics]
    assert len(rendered) == 3
    assert rendered[0].startswith(f"{f}:1:5: error: unknown place 'office_13'")
    assert rendered[1].startswith(f"{f}:2:1: error: expected a time and a command")
    assert "did you mean 'press'" in rendered[2]


def test_terminal_end_of_input_is_no_error() -> None:
    errors: list[str] = []
    terminal = TerminalInput(io.StringIO("press fax_loaded\n"), on_error=errors.append)
    time.sleep(0.1)
    assert [e.name for e in terminal.poll(1.0)] == ["fax_loaded"] and terminal.poll(2.0) == [] and not errors
