"""A software Nomad 200: answers Ndirect on a pseudo-terminal or TCP, with faults on demand.

It is the robot's side of ndirect-protocol.md, so a deployment can be
rehearsed (and the driver tested) without the hardware: it keeps the mask,
speed limits and ``conf_tm`` watchdog a robot keeps, moves a ``Body`` by its
clock (real time, a rehearsal's faster time, or in lockstep with the host's
``vm`` commands), and answers each command with the state reply. ``FaultPlan``
breaks the link the ways real links break: lost, corrupted, refused,
noisy, late or paced replies, a robot that falls silent or disconnects.
Not simulated: position moves (pr, pa, mv modes other than velocity and
limp) stop the robot; the compass, laser and their GET_* commands are
refused with a NAK.
"""

from __future__ import annotations

import math
import os
import random
import socket
import threading
import tty
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from missionctl.diagnostics import BadInput
from missionctl.robots.base import OperatorEvent, Pose, Robot
from missionctl.robots.clock import Clock, WallClock
from missionctl.robots.nomad.codec import (
    IR_NO_RETURN,
    SONAR_NO_ECHO,
    STATE_REPLY_OPS,
    Command,
    Frame,
    FrameError,
    FrameReader,
    Op,
    PositionData,
    State,
    StateMask,
    decode_command,
    encode_frame,
    encode_position,
    encode_s16,
    encode_state,
    encode_u32,
)
from missionctl.robots.nomad.odometry import INCH, TENTH_DEG, TENTH_INCH, compose, relative, to_tenth_deg, to_tenth_inch

EventHandler = Callable[[str, str], None]
#: the bytes the Nomad 200's daemon sends a TCP client first (masks, compass, laser, 3 ignored)
GREETING = bytes((0xFF, 0xFF, 0xFF, 0xFF, 0x1F, 0, 0, 0, 0, 0))
#: a partial frame older than this is abandoned (the host has given up on it too)
_STALE = 0.3
#: the body is stepped at most this long at a time
_MAX_STEP = 0.05
_MOTION_OPS = frozenset({Op.VM, Op.MV, Op.PR, Op.PA, Op.ST, Op.LP})
_REFUSED = frozenset({Op.CONF_CP, Op.GET_IR, Op.GET_RA, Op.GET_CP, Op.GET_LS, Op.SETUP_LS})


class Body(Protocol):
    """What the software robot moves: a synchro-drive body in some world."""

    def set_velocity(self, trans: float, turn: float) -> None:
        """Commanded translation (m/s) and steering rate (rad/s); the body applies its own limits."""

    def step(self, dt: float) -> None:
        """Let ``dt`` seconds pass."""

    def sonar(self) -> Sequence[float]:
        """16 ranges from the transducers, m; inf for no echo."""

    def infrared(self) -> Sequence[float]:
        """16 infrared ranges from the rim, m, at the sonars' bearings; inf for no return (beyond 14 in)."""

    def bumpers(self) -> int:
        """Bit i set while bumper i is in contact."""

    def odometry(self) -> Pose:
        """The robot's own dead-reckoned pose (m, rad), in whatever frame it started in."""

    def hear(self, text: str) -> None:
        """The robot said ``text`` (people nearby may answer)."""

    def operator_events(self) -> list[OperatorEvent]:
        """Requests and presses made since the last call: the operator's part on a real robot."""


class KinematicBody:
    """A perfect synchro-drive in an empty world: no echoes, nothing to bump into."""

    def __init__(self, pose: Pose = (0.0, 0.0, 0.0)):
        self.pose = pose
        self.trans = self.turn = 0.0

    def set_velocity(self, trans: float, turn: float) -> None:
        self.trans, self.turn = trans, turn

    def step(self, dt: float) -> None:
        x, y, th = self.pose
        self.pose = (x + self.trans * dt * math.cos(th), y + self.trans * dt * math.sin(th), th + self.turn * dt)

    def sonar(self) -> Sequence[float]:
        return (math.inf,) * 16

    def infrared(self) -> Sequence[float]:
        return (math.inf,) * 16

    def bumpers(self) -> int:
        return 0

    def odometry(self) -> Pose:
        return self.pose

    def hear(self, text: str) -> None:
        """Nobody is there to hear it."""

    def operator_events(self) -> list[OperatorEvent]:
        return []


class WorldBody:
    """The simulator's world as the body: its walls, people, sonar and infrared models and odometry noise."""

    def __init__(self, world: Any):
        self.world = world
        self._command = (0.0, 0.0)

    def set_velocity(self, trans: float, turn: float) -> None:
        self._command = (trans, turn)

    def step(self, dt: float) -> None:
        self.world.step(dt, *self._command)

    def sonar(self) -> Sequence[float]:
        return tuple(self.world.sonar())

    def infrared(self) -> Sequence[float]:
        return tuple(self.world.infrared())

    def bumpers(self) -> int:
        return sum(1 << i for i, touching in enumerate(self.world.bumpers()) if touching)

    def odometry(self) -> Pose:
        return self.world.odometry_pose

    def hear(self, text: str) -> None:
        self.world.hear(text)

    def operator_events(self) -> list[OperatorEvent]:
        return self.world.pop_events()


def scenario_body(name: str) -> Body:
    """The body of a scenario's simulated robot (BadInput if the scenario cannot be used)."""
    from missionctl.robots.sim.scenario import build_robot, load_scenario

    return WorldBody(build_robot(load_scenario(name)).world)


@dataclass(frozen=True)
class FaultPlan:
    """How the software robot misbehaves; probabilities are per reply, times in seconds."""

    drop: float = 0.0  # no reply at all
    corrupt: float = 0.0  # one bit of the reply flipped
    nak: float = 0.0  # a NAK instead of the reply
    noise: float = 0.0  # a few stray bytes before the reply
    delay: float = 0.0  # every reply this much late
    die_after: float | None = None  # disconnect this long after the first command
    hang_after: float | None = None  # fall silent (link open) this long after the first command
    baud: int | None = None  # pace the line: each exchange takes (request + reply) * 10 / baud
    seed: int = 0


class NomadServer:
    """The robot's state and its answer to each command."""

    def __init__(self, body: Body, *, faults: FaultPlan | None = None, bumper_msb_first: bool = True,
                 zr_duration: float = 0.0, zr_reply_when_done: bool = False, watchdog_resets: str = "motion",
                 on_event: EventHandler | None = None, clock: Clock | None = None, lockstep: bool = False):
        """``clock`` moves the body and times the replies (the wall clock unless told); in ``lockstep`` (on
        a SteppedClock) robot time moves on one control tick with each ``vm``, the host's cycle, and not
        otherwise."""
        self.body = body
        self.faults = faults or FaultPlan()
        self.bumper_msb_first = bumper_msb_first
        self.zr_duration = zr_duration
        self.zr_reply_when_done = zr_reply_when_done
        self.watchdog_any = watchdog_resets == "any"
        self.mask = StateMask()
        self.speeds = (200, 450, 450)
        self.timeout = 0  # conf_tm seconds, 0 = none
        self.velocity = (0, 0, 0)  # commanded, 1/10 in/s and 1/10 deg/s
        self._on_event = on_event or (lambda kind, detail: None)
        self.clock = clock or WallClock()
        self.lockstep = lockstep
        self._rng = random.Random(self.faults.seed)
        self._boot = self._stepped = self._last_command = self.clock.now()
        self._zeroing_until = 0.0
        self._odo_ref: Pose = body.odometry()
        self._reg_ref: Pose = (0.0, 0.0, 0.0)

    # --- the robot's physics and registers ------------------------------

    def advance(self, now: float) -> None:
        """Move the body up to ``now``, stopping it where the conf_tm watchdog expired."""
        if any(self.velocity) and self.timeout and now > self._last_command + self.timeout:
            expiry = max(self._stepped, self._last_command + self.timeout)
            self._step(expiry - self._stepped)
            self._stepped = expiry
            self._set_velocity(0, 0, 0)
            self._on_event("watchdog", f"no command for {self.timeout} s: motion aborted")
        self._step(now - self._stepped)
        self._stepped = max(self._stepped, now)
        for e in self.body.operator_events():
            self._on_event("operator", operator_line(e))

    def _step(self, dt: float) -> None:
        while dt > 1e-9:
            h = min(dt, _MAX_STEP)
            self.body.step(h)
            dt -= h

    def _set_velocity(self, trans: int, steer: int, turret: int) -> None:
        lt, ls, lr = self.speeds
        self.velocity = (max(-lt, min(lt, trans)), max(-ls, min(ls, steer)), max(-lr, min(lr, turret)))
        self.body.set_velocity(self.velocity[0] * TENTH_INCH, self.velocity[1] * TENTH_DEG)

    def registers(self) -> Pose:
        return compose(self._reg_ref, relative(self._odo_ref, self.body.odometry()))

    def _define(self, pose: Pose) -> None:
        self._odo_ref, self._reg_ref = self.body.odometry(), pose

    def state(self, now: float) -> State:
        x, y, th = self.registers()
        steer = to_tenth_deg(th) % 3600
        sonar = {i: SONAR_NO_ECHO if not math.isfinite(r) else min(SONAR_NO_ECHO - 1, round(r / INCH))
                 for i, r in enumerate(self.body.sonar())}
        infrared = {i: IR_NO_RETURN if not math.isfinite(r) else min(IR_NO_RETURN, round(r / INCH))
                    for i, r in enumerate(self.body.infrared())}
        motors = (self.velocity[0] != 0) | (self.velocity[1] != 0) << 1 | (self.velocity[2] != 0) << 2
        if now < self._zeroing_until:
            motors |= 0b110
        time_ms = int((now - self._boot) * 1000) & 0x7FFFFFFF
        here = PositionData(to_tenth_inch(x), to_tenth_inch(y), steer, steer, *self.velocity, time_ms, time_ms)
        return State(infrared=infrared, sonar=sonar, bumpers=self.body.bumpers(), x=_s16(to_tenth_inch(x)),
                     y=_s16(to_tenth_inch(y)), steer=steer, turret=steer, v_trans=self.velocity[0],
                     v_steer=self.velocity[1], v_turret=self.velocity[2], compass=steer,
                     pos_infrared=here, pos_sonar=here, pos_bumper=here, pos_compass=here, pos_laser=here,
                     motor_status=motors, time_ms=time_ms, cpu_voltage_raw=230, motor_voltage_raw=225)

    # --- commands -------------------------------------------------------

    def handle(self, frame: Frame, now: float) -> tuple[bytes, float]:
        """The reply to one frame and how long it takes the robot to give it."""
        try:
            cmd = decode_command(frame)
        except FrameError as e:
            self._on_event("refused", str(e))
            return encode_frame(Op.NAK), 0.0
        self._on_event("command", _describe(cmd))
        self.advance(now)
        if self.watchdog_any or cmd.op in _MOTION_OPS:
            self._last_command = now
        if cmd.op in _REFUSED:
            self._on_event("refused", f"{cmd.op.name} is not simulated")
            return encode_frame(Op.NAK), 0.0
        wait = self._apply(cmd, now)
        if cmd.op in STATE_REPLY_OPS:
            payload = encode_state(self.state(now), self.mask, bumper_msb_first=self.bumper_msb_first)
        else:
            payload = self._get_reply(cmd.op, now)
        return encode_frame(cmd.op, payload), wait

    def _apply(self, cmd: Command, now: float) -> float:
        op, a = cmd.op, cmd.args
        if op == Op.VM:
            self._set_velocity(*a)
        elif op in (Op.ST, Op.LP, Op.WS):
            self._set_velocity(0, 0, 0)
        elif op in (Op.PR, Op.PA):
            self._on_event("refused", f"{op.name} (position moves) is not simulated: the robot stops")
            self._set_velocity(0, 0, 0)
        elif op == Op.MV:
            v = list(self.velocity)
            for axis in range(3):
                mode, value = a[2 * axis], a[2 * axis + 1]
                if mode == 1:
                    v[axis] = value
                elif mode != 0:
                    v[axis] = 0
            self._set_velocity(*v)
        elif op == Op.SP:
            self.speeds = a
            self._set_velocity(*self.velocity)
        elif op == Op.CT:
            self.mask = StateMask.decode(a)
        elif op == Op.CONF_TM:
            self.timeout = a[0]
        elif op == Op.TK:
            self._on_event("say", a[0])
            self.body.hear(a[0])
        elif op == Op.DP:
            self._define((a[0] * TENTH_INCH, a[1] * TENTH_INCH, self.registers()[2]))
        elif op == Op.DA:
            x, y, _ = self.registers()
            self._define((x, y, a[0] * TENTH_DEG))
        elif op == Op.ZR:
            self._set_velocity(0, 0, 0)
            self._define((0.0, 0.0, 0.0))
            self._zeroing_until = now + self.zr_duration
            return self.zr_duration if self.zr_reply_when_done else 0.0
        return 0.0

    def _get_reply(self, op: Op, now: float) -> bytes:
        s = self.state(now)
        time_part = encode_u32(s.time_ms)
        if op == Op.GET_RC:
            return b"".join(encode_s16(v) for v in (s.x, s.y, s.steer, s.turret))  # type: ignore[arg-type]
        if op == Op.GET_RV:
            return b"".join(encode_s16(v) for v in self.velocity)
        pos = encode_position(s.pos_sonar)
        if op == Op.GET_SN:
            return bytes(s.sonar[i] for i in range(16)) + (pos if self.mask.pos_sonar else b"") + time_part
        # GET_BP
        raw = (s.bumpers or 0).to_bytes(3, "big" if self.bumper_msb_first else "little")
        return raw + (pos if self.mask.pos_bumper else b"") + time_part

    # --- serving a link -------------------------------------------------

    def session(self, channel: Channel) -> Session:
        """One host's connection on ``channel``, to be served step by step (``serve`` does)."""
        return Session(self, channel)

    def serve(self, channel: Channel, stop: threading.Event | None = None) -> str:
        """Answer commands on ``channel`` until ``stop``, the client leaves or the plan kills the link.

        Returns why it ended: ``stopped``, ``client left``, ``died``. Waits by
        the server's clock, until the host writes or the next reply is due.
        """
        stop = stop or threading.Event()
        session = self.session(channel)
        clock = self.clock
        while not stop.is_set():
            if session.expire():
                return "died"
            due = session.due()
            if clock.wait(channel, None if due is None else due - clock.now()):
                data = channel.recv(4096)
                if not data:
                    return "client left"
                session.receive(data)
            session.send_due()
        return "stopped"

    def _inject(self, reply: bytes) -> bytes | None:
        f, rng = self.faults, self._rng
        if f.drop and rng.random() < f.drop:
            self._on_event("fault", "reply dropped")
            return None
        if f.nak and rng.random() < f.nak:
            self._on_event("fault", "NAK sent instead of the reply")
            reply = encode_frame(Op.NAK)
        if f.corrupt and rng.random() < f.corrupt:
            i = rng.randrange(len(reply))
            reply = reply[:i] + bytes((reply[i] ^ 1 << rng.randrange(8),)) + reply[i + 1:]
            self._on_event("fault", f"reply corrupted at byte {i}")
        if f.noise and rng.random() < f.noise:
            junk = bytes(rng.choice([b for b in range(256) if b != 0x01]) for _ in range(rng.randint(1, 4)))
            reply = junk + reply
            self._on_event("fault", f"{len(junk)} stray byte(s) before the reply")
        return reply


class Session:
    """One host's connection as the robot serves it: frames in, replies out when due, the plan's hang and death.

    ``serve`` runs it against the server's clock; a test can run it in its own
    thread, stepping the clock itself (``due`` says when a reply is owed).
    """

    def __init__(self, server: NomadServer, channel: Channel):
        self.server, self.channel = server, channel
        self.reader = FrameReader(lambda kind, detail: server._on_event("bad frame", f"{kind}: {detail}"))
        self.outbox: list[tuple[float, bytes]] = []
        self.first: float | None = None  # when the first command came
        self.line_free = self.last_rx = 0.0
        self.hung = self.dead = False

    def expire(self) -> bool:
        """Apply the plan's ``die_after`` (hang up: True) and ``hang_after`` (fall silent) as their time comes."""
        f, now, say = self.server.faults, self.server.clock.now(), self.server._on_event
        if self.dead or self.first is None:
            return self.dead
        if f.die_after is not None and now - self.first >= f.die_after:
            say("fault", f"disconnecting ({f.die_after:g} s after the first command)")
            self.channel.close()
            self.dead = True
        elif f.hang_after is not None and now - self.first >= f.hang_after and not self.hung:
            self.hung = True
            self.outbox.clear()
            say("fault", f"falling silent ({f.hang_after:g} s after the first command)")
        return self.dead

    def receive(self, data: bytes) -> None:
        """Bytes from the host: each whole command is handled and its reply queued for when it is due."""
        server, f = self.server, self.server.faults
        self.last_rx = server.clock.now()
        for frame in ([] if self.hung else self.reader.feed(data)):
            if server.lockstep and frame.op == Op.VM:
                server.clock.sleep(Robot.tick)  # the host's control cycle: one tick of robot time
            now = server.clock.now()
            self.first = now if self.first is None else self.first
            answer, busy = server.handle(frame, now)
            reply = server._inject(answer)
            if reply is None:
                continue
            due = now + busy + f.delay
            if f.baud:
                due = max(due, self.line_free) + (len(frame.payload) + 6 + len(reply)) * 10 / f.baud
                self.line_free = due
            self.outbox.append((due, reply))

    def due(self) -> float | None:
        """When the next queued reply is due (None: nothing is owed)."""
        return self.outbox[0][0] if self.outbox else None

    def send_due(self) -> None:
        """Move the body up to now and send every reply that is due; drop a partial frame gone stale."""
        now = self.server.clock.now()
        if self.reader.pending and now - self.last_rx > _STALE:
            self.reader.discard()
        self.server.advance(now)
        while self.outbox and self.outbox[0][0] <= now:
            self.channel.sendall(self.outbox.pop(0)[1])


def operator_line(e: OperatorEvent) -> str:
    """An operator event as the command a person would type at the host (operator.py's syntax)."""
    if e.kind == "button":
        return f"press {e.name}"
    return f"request {e.name}" + (f" from {e.place[0]:.2f},{e.place[1]:.2f}" if e.place else "")


def _s16(v: int) -> int:
    return max(-0x7FFF, min(0x7FFF, v))


def _describe(cmd: Command) -> str:
    return cmd.op.name.lower() + (f"({', '.join(map(repr, cmd.args))})" if cmd.args else "")


# --- transports -------------------------------------------------------------

class Channel(Protocol):
    """A byte stream to one host (a socket, or the master side of a pty)."""

    def fileno(self) -> int: ...

    def recv(self, n: int) -> bytes: ...

    def sendall(self, data: bytes) -> None: ...

    def close(self) -> None: ...


class PtyChannel:
    """A pseudo-terminal pair in raw mode; the host opens ``path`` like a serial port.

    The slave side stays open here too, so hosts may come and go; closing
    the channel hangs the line up, as a robot that dies does.
    """

    def __init__(self) -> None:
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        self.path = os.ttyname(self._slave)
        self._closed = False

    def fileno(self) -> int:
        return self._master

    def recv(self, n: int) -> bytes:
        try:
            return os.read(self._master, n)
        except OSError:
            return b""

    def sendall(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            view = view[os.write(self._master, view):]

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            os.close(self._master)
            os.close(self._slave)


def listen(host: str, port: int) -> socket.socket:
    """A listening TCP socket (port 0 picks a free one)."""
    sock = socket.create_server((host, port))
    sock.settimeout(0.2)
    return sock


def serve_tcp(server: NomadServer, listener: socket.socket, stop: threading.Event | None = None) -> None:
    """Serve one host after another, greeting each like the Nomad 200's daemon, until stopped or dead."""
    stop = stop or threading.Event()
    try:
        while not stop.is_set():
            try:
                conn, _ = listener.accept()
            except TimeoutError:
                continue
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            with conn:
                conn.sendall(GREETING)
                if server.serve(conn, stop) == "died":
                    return
    finally:
        listener.close()


def serve_forever(server: NomadServer, listen_at: str | None, announce: Callable[[str], None],
                  stop: threading.Event | None = None) -> None:
    """Serve on a new pty (``listen_at`` None) or on ``HOST:PORT``; ``announce`` gets what hosts open.

    That is the pty's device path, or a ``socket://HOST:PORT`` URL with the
    port actually bound (so ``HOST:0`` works).
    """
    if listen_at is None:
        channel = PtyChannel()
        announce(channel.path)
        try:
            server.serve(channel, stop)
        finally:
            channel.close()
        return
    host, _, port = listen_at.rpartition(":")
    if not host or not port.isdigit() or int(port) > 65535:
        raise BadInput.at(f"--listen expects HOST:PORT such as 127.0.0.1:65001, got {listen_at!r}")
    try:
        listener = listen(host, int(port))
    except OSError as e:
        raise BadInput.at(f"cannot listen on {listen_at}: {e.strerror or e}") from None
    bound_host, bound_port = listener.getsockname()[:2]
    announce(f"socket://{bound_host}:{bound_port}")
    serve_tcp(server, listener, stop)
