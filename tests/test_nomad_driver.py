"""The Nomad driver against the software robot: on a socket pair in one thread on a stepped clock (no test
waits), on TCP loopback, and on a pty with the driver in a process of its own for the signals."""

from __future__ import annotations

import io
import math
import os
import signal
import socket
import subprocess
import sys
import textwrap
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from ndirect_pair import HostPort, PairedRobot

from missionctl.diagnostics import BadInput, RobotFailure
from missionctl.robots.clock import SteppedClock
from missionctl.robots.nomad.codec import Op
from missionctl.robots.nomad.driver import NomadConfig, connect
from missionctl.robots.nomad.link import NdirectLink
from missionctl.robots.nomad.operator import ScriptedEvents, TerminalInput, parse_command
from missionctl.robots.nomad.server import GREETING as server_greeting
from missionctl.robots.nomad.server import FaultPlan, KinematicBody, NomadServer, PtyChannel, listen, serve_tcp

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


@pytest.fixture
def pair() -> Iterator[PairedRobot]:
    r = PairedRobot()
    yield r
    r.close()


#: 0.3 m/s as the driver commands it: 118 tenths of an inch a second
V118 = 118 * 0.00254


def test_setup_sequence_and_units(pair: PairedRobot) -> None:
    with pair.connect((2.0, 6.0, math.pi / 2), FAST) as robot:
        p = robot.sense()
        assert p.pose == pytest.approx((2.0, 6.0, math.pi / 2))
        assert p.true_pose is None and len(p.sonar) == 16 and all(r == math.inf for r in p.sonar)
        robot.drive(0.0, 0.3)  # straight ahead in the map: +y
        assert pair.commands()[:6] == ["conf_tm(2)", "ac(200, 300, 300)", "sp(200, 450, 450)",
                                       "conf_sn(15, " + repr(tuple(range(16))) + ")",
                                       "conf_ir(5, " + repr(tuple(range(16))) + ")", "ct(255, 255, 255, 255, 15, 0, 0)"]
        assert pair.commands()[-1] == "vm(118, 0, 0)"  # 0.3 m/s = 11.8 in/s
        for _ in range(10):
            robot.advance()
            robot.sense()
            robot.drive(0.0, 0.3)
        last = robot.sense()
        x, y, th = last.pose
        assert last.sonar_pose == last.pose  # the readings came in the reply that carried the registers
    assert pair.commands()[-1] == "st"
    # believed pose: the registers' motion, turned into the map frame from the start pose
    bx, by, bth = pair.body.pose
    assert (x, y) == pytest.approx((2.0 - by, 6.0 + bx), abs=0.003)
    assert y - 6.0 == pytest.approx(1.0 * V118, abs=0.003)  # ten ticks at 11.8 in/s


def test_set_pose_reanchors_the_belief_and_the_nomad_sees_no_objects(pair: PairedRobot) -> None:
    """MissionLab's Localize on the real robot: the odometry is re-anchored in software; no camera, no objects."""
    with pair.connect((2.0, 6.0, math.pi / 2), FAST) as robot:
        p = robot.sense()
        assert p.objects == () and robot.max_speed == FAST.max_speed
        robot.set_pose((15.0, 12.0, math.pi))
        assert robot.sense().pose == pytest.approx((15.0, 12.0, math.pi))
        for _ in range(10):
            robot.drive(-0.3, 0.0)  # along the believed -x: straight ahead, facing "180 deg"
            robot.advance()
            robot.sense()
        x, y, th = robot.sense().pose
    assert (x, y, th) == pytest.approx((15.0 - V118, 12.0, math.pi), abs=0.003)
    bx, by, _ = pair.body.pose  # the body went straight ahead in its own frame, as far
    assert math.hypot(bx, by) == pytest.approx(15.0 - x, abs=0.003)


def test_advance_keeps_ten_hertz_and_a_late_cycle_skips_to_the_next_slot(pair: PairedRobot) -> None:
    with pair.connect(config=FAST) as robot:
        t0 = robot.now()
        for _ in range(10):
            robot.sense()
            robot.drive(0.1, 0.0)
            t = robot.advance()
        assert t - t0 == pytest.approx(1.0)
        pair.clock.sleep(0.25)  # a cycle that took two and a half ticks
        assert robot.advance() == pytest.approx(1.3)
        assert robot.advance() == pytest.approx(1.4)


def test_zr_that_answers_only_when_done_is_waited_for() -> None:
    pair = PairedRobot(zr_duration=0.6, zr_reply_when_done=True)
    try:
        with pair.connect(config=NomadConfig(zero_axes=True, reply_timeout=0.3)):
            assert pair.clock.now() == pytest.approx(0.6)
        assert "zr" in pair.commands()
    finally:
        pair.close()


def test_speech_goes_through_tk(pair: PairedRobot) -> None:
    with pair.connect(config=FAST) as robot:
        robot.say("please load the fax " * 20)
    said = [d for k, d in pair.events if k == "say"]
    assert " ".join(said) == ("please load the fax " * 20).strip() and len(said) == 2


def test_bumper_contact_stops_the_robot_within_one_cycle() -> None:
    pair = PairedRobot(WallBody(0.8, log=[]))
    pair.body.log = pair.events  # type: ignore[attr-defined]
    try:
        with pair.connect(config=FAST) as robot:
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
        i = pair.events.index(("contact", ""))
        after = [d for k, d in pair.events[i:] if k == "command"]
        assert after[0] == "st", "the reply that showed the contact was followed by st at once"
        assert pair.server.velocity == (0, 0, 0)
    finally:
        pair.close()


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_corrupt_dropped_noisy_and_refused_replies_are_faults_and_the_loop_goes_on(seed: int) -> None:
    pair = PairedRobot(faults=FaultPlan(drop=0.03, corrupt=0.06, nak=0.03, noise=0.1, seed=seed))
    faults: list[tuple[str, str]] = []
    try:
        with pair.connect(config=FAST, on_fault=lambda kind, detail: faults.append((kind, detail))) as robot:
            for _ in range(100):
                robot.sense()
                robot.drive(0.2, 0.0)
        kinds = {k for k, _ in faults}
        assert {"timeout", "nak", "stray"} <= kinds and kinds & {"checksum", "framing"}
        assert pair.body.pose[0] > 0.1, "the robot kept moving"
        dropped = sum(d == "reply dropped" for k, d in pair.events if k == "fault")
        waited = pair.clock.now()  # no cycle waits for a tick here: time passed only in timeouts
        assert waited <= dropped * FAST.reply_timeout + 0.3, "only a lost reply (or a cut frame) is waited out"
    finally:
        pair.close()


class Echo:
    """The test as the robot: each command comes back as its reply, through ``damage`` (None: no reply at all)."""

    def __init__(self, channel: socket.socket, damage: Callable[[bytearray], None] | None):
        self.channel, self.damage, self.pending = channel, damage, b""

    def expire(self) -> bool:
        return False

    def receive(self, data: bytes) -> None:
        if self.damage is not None:
            frame = bytearray(data)
            self.damage(frame)
            self.pending += bytes(frame)

    def due(self) -> float | None:
        return None

    def send_due(self) -> None:
        self.channel.sendall(self.pending)
        self.pending = b""


def _flip_checksum(frame: bytearray) -> None:
    frame[-2] ^= 0x01


@pytest.mark.parametrize("damage, kind, waited", [(_flip_checksum, "checksum", 0.0), (None, "timeout", 1.0)])
def test_a_reply_with_a_bad_checksum_is_a_miss_at_once_and_a_lost_one_is_waited_for(damage, kind, waited) -> None:
    host, robot_end = socket.socketpair()
    clock = SteppedClock()
    faults: list[str] = []
    port = HostPort(host, clock, Echo(robot_end, damage))  # type: ignore[arg-type]
    link = NdirectLink(port, reply_timeout=1.0, clock=clock, on_fault=lambda k, d: faults.append(k))  # type: ignore
    try:
        assert link.transact(Op.GS) is None
        assert faults == [kind] and clock.now() == pytest.approx(waited)
    finally:
        link.close()
        robot_end.close()


def test_robot_that_dies_mid_run_is_a_robot_failure_at_the_next_exchange() -> None:
    pair = PairedRobot(faults=FaultPlan(die_after=0.5))
    faults: list[tuple[str, str]] = []
    try:
        robot = pair.connect(on_fault=lambda k, d: faults.append((k, d)))
        with pytest.raises(RobotFailure, match="lost the link") as failure:
            with robot:
                while True:
                    robot.sense()
                    robot.drive(0.2, 0.0)
                    robot.advance()
        assert ("fault", "disconnecting (0.5 s after the first command)") in pair.events
        assert 0.5 <= pair.clock.now() <= 0.5 + robot.tick + 1e-9
        assert faults and faults[-1][0] == "link", "the fault was reported before the failure was raised"
        assert "st" in str(failure.value)
    finally:
        pair.close()


def test_robot_that_falls_silent_trips_the_host_watchdog() -> None:
    pair = PairedRobot(faults=FaultPlan(hang_after=0.3))
    faults: list[tuple[str, float]] = []
    try:
        robot = pair.connect(on_fault=lambda k, d: faults.append((k, pair.clock.now())),
                             config=NomadConfig(reply_timeout=0.5))
        with pytest.raises(RobotFailure, match=r"no valid reply .* 3 requests in a row \(0.5 s each\)"):
            with robot:
                for _ in range(100):
                    robot.sense()
                    robot.drive(0.2, 0.0)
                    robot.advance()
        # silent from the cycle at 0.3 s: three misses of 0.5 s, then the watchdog (and st, twice, unanswered)
        assert faults[-4:] == [("timeout", pytest.approx(0.3 + 0.5 * n)) for n in (1, 2, 3)] + \
            [("watchdog", pytest.approx(1.8))]
    finally:
        pair.close()


def test_robot_watchdog_stops_a_robot_whose_host_went_quiet(pair: PairedRobot) -> None:
    robot = pair.connect(config=NomadConfig(robot_timeout=1))
    robot.drive(0.3, 0.0)
    robot.link.close()  # the host vanishes without a word (no st)
    pair.idle(1.4)
    assert ("watchdog", "no command for 1 s: motion aborted") in pair.events
    assert pair.server.velocity == (0, 0, 0)
    assert pair.body.pose[0] == pytest.approx(1.0 * V118, abs=1e-6)  # it drove for the 1 s of conf_tm, no more


def test_close_sends_st_once_and_an_exception_still_stops_the_robot(pair: PairedRobot) -> None:
    robot = pair.connect(config=FAST)
    with pytest.raises(RuntimeError):
        with robot:
            robot.drive(0.3, 0.0)
            raise RuntimeError("the mission failed while the robot was driving")
    robot.close()
    assert pair.commands()[-1] == "st" and pair.commands().count("st") == 1
    assert pair.server.velocity == (0, 0, 0)


def test_tcp_link_with_the_daemon_greeting() -> None:
    """The robot served from a thread on TCP loopback; both ends step one clock, so the motion is exact."""
    clock = SteppedClock()
    body = KinematicBody()
    server = NomadServer(body, clock=clock)
    stop = threading.Event()
    listener = listen("127.0.0.1", 0)
    url = f"socket://127.0.0.1:{listener.getsockname()[1]}"
    thread = threading.Thread(target=serve_tcp, args=(server, listener, stop), daemon=True)
    thread.start()
    try:
        with connect(url, 38400, (0.0, 0.0, 0.0), config=FAST, clock=clock) as robot:
            assert robot.link.greeting in (b"", server_greeting)  # pyserial may have flushed it
            for _ in range(5):
                robot.sense()
                robot.drive(0.2, 0.0)
                robot.advance()
        assert body.pose[0] == pytest.approx(0.5 * 79 * 0.00254) and server.velocity == (0, 0, 0)
    finally:
        stop.set()
        thread.join(2)


def test_unusable_port_is_bad_input() -> None:
    with pytest.raises(BadInput, match="cannot open the robot's port"):
        connect("/dev/no-such-tty", 38400, (0.0, 0.0, 0.0))


_DRIVER = textwrap.dedent("""
    import sys
    from missionctl.robots.nomad.driver import connect
    from missionctl.shutdown import signals_unwind
    with signals_unwind(), connect(sys.argv[1], 38400, (0.0, 0.0, 0.0)) as robot:
        robot.sense()
        robot.drive(0.3, 0.0)
        print("driving", flush=True)
        while True:
            robot.advance()
            robot.sense()
            robot.drive(0.3, 0.0)
""")


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, -signal.SIGINT), (signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_ctrl_c_sigterm_and_sighup_send_st(sig: signal.Signals, code: int) -> None:
    """A driver in a process of its own, the robot served from a thread on a pty; SIGHUP is an ssh that drops."""
    events: list[tuple[str, str]] = []
    server = NomadServer(KinematicBody(), on_event=lambda kind, detail: events.append((kind, detail)))
    channel, stop = PtyChannel(), threading.Event()
    thread = threading.Thread(target=server.serve, args=(channel, stop), daemon=True)
    thread.start()
    proc = subprocess.Popen([sys.executable, "-c", _DRIVER, channel.path], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "driving"
        assert server.velocity != (0, 0, 0)
        proc.send_signal(sig)
        assert proc.wait(10) == code
    finally:
        proc.kill()
        stop.set()
        thread.join(2)
        channel.close()
    assert [d for k, d in events if k == "command"][-1] == "st"
    assert server.velocity == (0, 0, 0)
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
    with pytest.raises(ValueError, match="must be finite"):  # 400 digits are a float's infinity
        parse_command(f"request fax_delivery from {'9' * 400},1", 0.0)


def test_typed_commands_arrive_in_the_percepts(pair: PairedRobot) -> None:
    read_fd, write_fd = os.pipe()
    errors: list[str] = []
    with open(read_fd) as stream:
        terminal = TerminalInput(stream, PLACES.__getitem__, errors.append)
        with pair.connect(config=FAST, operator=terminal) as robot:
            assert robot.sense().events == []
            with open(write_fd, "w") as typed:
                typed.write("request fax_delivery from office_12\nhello\npress fax_loaded\n")
            terminal._thread.join(10)  # the operator has typed it all: the reader has met the end of the input
            robot.advance()
            p = robot.sense()
    assert [(e.kind, e.name, e.place, e.t) for e in p.events] == [("request", "fax_delivery", (10.0, 2.0), 0.1),
                                                                 ("button", "fax_loaded", None, 0.1)]
    assert errors and "unknown command 'hello'" in errors[0]


def test_scripted_events_file(tmp_path: Path) -> None:
    f = tmp_path / "session.events"
    f.write_text("# a rehearsal\n5 s request fax_delivery from office_12\n\n1.5 min press fax_taken\n"
                 "12 press fax_loaded   # bare number: seconds\n")
    script = ScriptedEvents.from_file(f, PLACES.__getitem__)
    assert script.poll(4.9) == []
    assert [(e.name, e.t) for e in script.poll(20.0)] == [("fax_delivery", 5.0), ("fax_loaded", 12.0)]
    assert [(e.kind, e.t) for e in script.poll(1000.0)] == [("button", 90.0)]


def test_an_events_file_not_in_utf8_is_refused_at_its_first_bad_byte(tmp_path: Path) -> None:
    f = tmp_path / "latin1.events"
    f.write_bytes(b"5 s press fax_loaded\n# caf\xe9\n")
    with pytest.raises(BadInput) as e:
        ScriptedEvents.from_file(f, PLACES.__getitem__)
    assert e.value.diagnostics[0].render().startswith(f"{f}:2:6: error: the events file is not UTF-8 text (byte 0xe9)")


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
    terminal._thread.join(10)
    assert [e.name for e in terminal.poll(1.0)] == ["fax_loaded"] and terminal.poll(2.0) == [] and not errors


def test_an_events_file_keeps_to_a_day_and_its_requests_to_free_places_of_the_map(tmp_path: Path) -> None:
    """As a scenario's events: `1e400 s` and `1e308 h` were accepted, and so was a request from inside a wall."""
    from missionctl.deliberative.loaders import load_map
    from missionctl.resources import map_path

    office = load_map(map_path("office"))
    f = tmp_path / "session.events"
    f.write_text("1e400 s press fax_loaded\n1e308 h press fax_loaded\n-1 s press fax_taken\n"
                 "5 s request fax_delivery from 0.05,5\n6 s request fax_delivery from 1e6,1e6\n"
                 "7 s request fax_delivery from office_12\n")
    with pytest.raises(BadInput) as e:
        ScriptedEvents.from_file(f, office.free_point)
    assert [(d.span.line, d.message) for d in e.value.diagnostics] == [
        (1, "a time in an events file is 0 to 24 h, got 1e400 s"),
        (2, "a time in an events file is 0 to 24 h, got 1e308 h"),
        (3, "a time in an events file is 0 to 24 h, got -1 s"),
        (4, "(0.05, 5.00) cannot be reached: it is in a wall or an obstacle"),
        (5, "(1000000.00, 1000000.00) cannot be reached: it is outside the map (x -0.125 to 30.125, y -0.125 to "
            "10.125)")]
