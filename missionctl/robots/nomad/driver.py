"""The Nomad 200 behind the Robot interface: set-up, the 10 Hz cycle, and safety.

One control cycle costs one exchange on the link: ``drive()`` sends ``vm``
and the state that answers it is what the next ``sense()`` returns (a
``gs`` is sent only when a tick had no other exchange). That keeps 10 Hz
within reach of a 9,600 baud line.

Safety, beyond the public drivers: the robot's own watchdog (``conf_tm``) is
set first; a new bumper contact sends ``st`` at once, from the same cycle,
and is latched into the next percepts; the link's host watchdog raises
RobotFailure after trying ``st``; ``close()`` always sends ``st``, with
Ctrl-C, SIGTERM and SIGHUP held off until it has.

Mission time is kept by a ``Clock``: the wall clock, a rehearsal's faster one,
or a ``SteppedClock`` on which ``advance()`` lets one tick pass at once
(lockstep with ``nomad-sim --lockstep``, and the tests).
"""

from __future__ import annotations

import datetime
import math
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace

from missionctl.diagnostics import RobotFailure
from missionctl.platform import MAX_SPEED, MAX_TURN, RADIUS
from missionctl.robots.base import OperatorInput, Percepts, Pose, Robot
from missionctl.robots.clock import Clock, WallClock
from missionctl.robots.nomad.codec import (
    IR_NO_RETURN,
    SONAR_NO_ECHO,
    STATE_REPLY_OPS,
    FaultHandler,
    Frame,
    Op,
    State,
    StateMask,
    decode_state,
)
from missionctl.robots.nomad.link import NdirectLink
from missionctl.robots.nomad.odometry import INCH, OdometryFrame, registers_pose, to_tenth_deg, to_tenth_inch
from missionctl.robots.synchro import steer_command
from missionctl.shutdown import ENDING

SONAR_BEARINGS = tuple(i * math.pi / 8 for i in range(16))
#: the longest text one ``tk`` frame carries comfortably
_SPEECH_CHUNK = 200


@dataclass(frozen=True)
class NomadConfig:
    """Settings of the set-up sequence, including the protocol's UNKNOWN points."""

    bumper_msb_first: bool = True  # UNKNOWN: byte order of the 3 bumper bytes
    robot_timeout: int = 2  # conf_tm seconds: the robot stops itself when the host goes quiet
    zero_axes: bool = False  # send zr at set-up
    zr_timeout: float = 120.0  # UNKNOWN: zr may answer only when zeroing ends
    accelerations: tuple[int, int, int] = (200, 300, 300)  # ac, 1/10 in/s^2 and 1/10 deg/s^2
    speeds: tuple[int, int, int] = (200, 450, 450)  # sp, 1/10 in/s and 1/10 deg/s: the hard limits
    sonar_rate: int = 15  # conf_sn, 4 ms units between firings
    sonar_order: tuple[int, ...] = tuple(range(16))
    use_infrared: bool = True  # merge the short-range infrared into the sonar ranges
    infrared_history: int = 5
    reply_timeout: float = 1.0
    misses_allowed: int = 3
    max_speed: float = MAX_SPEED  # m/s
    max_turn: float = MAX_TURN  # rad/s

    def mask(self) -> StateMask:
        """Only what the executive uses: sensors, bumpers and the x, y, steer registers."""
        return StateMask(infrared=0xFFFF if self.use_infrared else 0, sonar=0xFFFF, bumper=True,
                         config_x=True, config_y=True, config_steer=True, config_turret=False,
                         vel_trans=False, vel_steer=False, vel_turret=False, compass=False)


class NomadRobot(Robot):
    """A Nomad 200 on an Ndirect link; call ``setup()`` (``connect`` does) before the first cycle.

    ``clock`` keeps mission time (the wall clock unless told); ``time_of_day``
    is the percepts' ``clock`` at mission time 0 (now, unless told).
    """

    tick = 0.1
    radius = RADIUS
    sonar_bearings = SONAR_BEARINGS

    def __init__(self, link: NdirectLink, start_pose: Pose, *, config: NomadConfig | None = None,
                 operator: OperatorInput | None = None, clock: Clock | None = None,
                 time_of_day: float | None = None):
        self.link = link
        self.config = config or NomadConfig()
        self.max_speed = self.config.max_speed
        self.mask = self.config.mask()
        self.operator = operator
        self.start_pose = start_pose
        self.state: State | None = None
        self.pose: Pose = start_pose
        self.closed = False
        self._reply_len = self.mask.state_length()
        self._odometry: OdometryFrame | None = None
        self._fresh = False  # a state arrived since the last sense()
        self._contact = 0  # bumper bits in contact at the last reply
        self._bump_latched = False
        self._moving = False
        self.clock = clock or WallClock()
        self._t0 = self.clock.now()
        self._slot = 0
        self._clock0 = _seconds_since_midnight() if time_of_day is None else time_of_day

    # --- set-up ---------------------------------------------------------

    @classmethod
    def set_up(cls, link: NdirectLink, start_pose: Pose, **kw: object) -> NomadRobot:
        """A robot on an open ``link``, set up; if the set-up fails, it is stopped and the link closed."""
        robot = cls(link, start_pose, **kw)  # type: ignore[arg-type]
        try:
            robot.setup()
        except BaseException:
            robot.close()
            raise
        return robot

    def setup(self) -> None:
        """conf_tm, ac, sp, conf_sn, conf_ir, ct, [zr], then a first state: the odometry anchor."""
        c = self.config
        self._must(Op.CONF_TM, c.robot_timeout)
        self._must(Op.AC, *c.accelerations)
        self._must(Op.SP, *c.speeds)
        self._must(Op.CONF_SN, c.sonar_rate, c.sonar_order)
        self._must(Op.CONF_IR, c.infrared_history, tuple(range(16)) if c.use_infrared else ())
        self._must(Op.CT, *self.mask.encode())
        if c.zero_axes:
            self._zero_axes()
        while self._exchange(Op.GS) is None:
            pass
        self._t0 = self.clock.now()
        self._slot = 0

    def _must(self, op: Op, *args: object, timeout: float | None = None) -> Frame:
        """A set-up command that must be acknowledged (the link's watchdog ends the retries)."""
        while True:
            reply = self.link.transact(op, *args, timeout=timeout)
            if reply is not None:
                return reply

    def _zero_axes(self) -> None:
        """zr, whether it answers at once or when done: wait for the reply, then for the motors to idle."""
        deadline = self.clock.now() + self.config.zr_timeout
        self._must(Op.ZR, timeout=self.config.zr_timeout)
        while self.clock.now() < deadline:
            state = self._exchange(Op.GS)
            if state is not None and not state.motor_status:
                return
            self.clock.sleep(self.tick)
        raise RobotFailure(f"zr did not finish within {self.config.zr_timeout:g} s")

    # --- the Robot interface --------------------------------------------

    def sense(self) -> Percepts:
        if not self._fresh:
            while self._exchange(Op.GS) is None:
                pass
        self._fresh = False
        state = self.state
        assert state is not None
        bumped = self._bump_latched or bool(state.bumpers)
        self._bump_latched = False
        t = self.now()
        # the sonar bytes came in the same state reply as the x, y, steer registers: its pose is theirs
        return Percepts(t=t, clock=self._clock0 + t, pose=self.pose, sonar=self._ranges(state),
                        sonar_pose=self.pose, bumped=bumped, events=self.operator.poll(t) if self.operator else [])

    def drive(self, vx: float, vy: float, full_speed: float | None = None) -> None:
        trans, turn = steer_command(vx, vy, self.pose[2], self.config.max_speed, self.config.max_turn,
                                   full_speed=full_speed)
        tv = _clip(to_tenth_inch(trans), self.config.speeds[0])
        sv = _clip(to_tenth_deg(turn), self.config.speeds[1])
        self._moving = bool(tv or sv)
        self._exchange(Op.VM, tv, sv, sv)

    def say(self, text: str) -> None:
        words, chunk = text.split(), ""
        for w in words:
            if chunk and len(chunk) + 1 + len(w) > _SPEECH_CHUNK:
                self._exchange(Op.TK, chunk)
                chunk = ""
            chunk = f"{chunk} {w}" if chunk else w[:_SPEECH_CHUNK]
        if chunk:
            self._exchange(Op.TK, chunk)

    def set_pose(self, pose: Pose) -> None:
        """Re-anchor the odometry at ``pose`` in software: the x, y, steer registers are left as they are."""
        if self._odometry is not None and self.state is not None:
            here = registers_pose(self.state.x or 0, self.state.y or 0, self.state.steer or 0)
            self._odometry = OdometryFrame(pose, here)
        else:
            self.start_pose = pose
        self.pose = pose

    def stop(self) -> None:
        self._moving = False
        self._exchange(Op.ST)

    def advance(self) -> float:
        """Wait for the clock's next 10 Hz slot; a late cycle skips to the next one ahead."""
        elapsed = self.clock.now() - self._t0
        self._slot = max(self._slot + 1, math.ceil(elapsed / self.tick - 1e-6))
        self.clock.sleep(self._slot * self.tick - elapsed)
        return self.now()

    def now(self) -> float:
        """Mission time: seconds since the set-up finished."""
        return self.clock.now() - self._t0

    def close(self) -> None:
        """Send st and release the port; a Ctrl-C, SIGTERM or SIGHUP meanwhile waits until it is done."""
        if self.closed:
            return
        self.closed = True
        with _signals_deferred():
            self.link.send_stop()
            self.link.close()

    def __enter__(self) -> NomadRobot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- one exchange ---------------------------------------------------

    def _exchange(self, op: Op, *args: object) -> State | None:
        assert op in STATE_REPLY_OPS
        state = self.link.transact(op, *args, reply_len=self._reply_len, decode=self._decode)
        if state is None:
            return None
        assert isinstance(state, State)
        self.state, self._fresh = state, True
        reading = registers_pose(state.x or 0, state.y or 0, state.steer or 0)
        if self._odometry is None:
            self._odometry = OdometryFrame(self.start_pose, reading)
        self.pose = self._odometry.believe(reading)
        bumpers = state.bumpers or 0
        new_contact, self._contact = bumpers & ~self._contact, bumpers
        if new_contact:
            self._bump_latched = True
            if self._moving:
                self.stop()
        return state

    def _decode(self, frame: Frame) -> State:
        return decode_state(frame.payload, self.mask, bumper_msb_first=self.config.bumper_msb_first)

    def _ranges(self, state: State) -> tuple[float, ...]:
        out = []
        for i in range(16):
            s = state.sonar.get(i, SONAR_NO_ECHO)
            r = math.inf if s >= SONAR_NO_ECHO else s * INCH
            ir = state.infrared.get(i, IR_NO_RETURN)
            if ir < IR_NO_RETURN:
                r = min(r, ir * INCH)
            out.append(r)
        return tuple(out)


def connect(port: str, baud: int, start_pose: Pose, *, bumper_msb_first: bool = True,
            on_fault: FaultHandler | None = None, operator: OperatorInput | None = None,
            config: NomadConfig | None = None, clock: Clock | None = None,
            time_of_day: float | None = None) -> NomadRobot:
    """Open the link, run the set-up sequence and return a robot standing at ``start_pose``.

    ``clock`` keeps mission time (NomadRobot); the link's timeouts are the
    wall clock's, whatever the mission's clock. BadInput if the port cannot be
    opened; RobotFailure (after st) if the robot does not answer the set-up.
    """
    config = replace(config or NomadConfig(), bumper_msb_first=bumper_msb_first)
    link = NdirectLink.open(port, baud, on_fault=on_fault, reply_timeout=config.reply_timeout,
                            misses_allowed=config.misses_allowed)
    return NomadRobot.set_up(link, start_pose, config=config, operator=operator, clock=clock, time_of_day=time_of_day)


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold Ctrl-C, SIGTERM and SIGHUP back while the robot is being stopped, then deliver them."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {}
    for s in (signal.SIGINT, *ENDING):
        if signal.getsignal(s) is not None:
            previous[s] = signal.signal(s, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        if caught:
            signal.raise_signal(caught[0])


def _clip(value: int, limit: int) -> int:
    return max(-limit, min(limit, value))


def _seconds_since_midnight() -> float:
    now = datetime.datetime.now()
    return now.hour * 3600.0 + now.minute * 60.0 + now.second + now.microsecond / 1e6
