"""The Nomad driver and the software robot on a socket pair, in one thread, on one stepped clock.

``HostPort`` gives the host's end of a ``socket.socketpair`` the part of
pyserial's port interface the link uses (``read`` within ``timeout``,
``write``, ``in_waiting``) and serves the robot's end itself: a read first
lets the robot take what the host wrote and send what is due; while nothing
has come, the clock moves on to the robot's next reply, or to the end of the
read's timeout, as the wall clock would while a host waits. The bytes go
through the kernel as on a line, the driver and the robot are the real ones,
and no test waits or reads the wall clock.
"""

from __future__ import annotations

import select
import socket
from typing import Any

import serial

from missionctl.robots.base import Pose
from missionctl.robots.clock import SteppedClock
from missionctl.robots.nomad.codec import FaultHandler
from missionctl.robots.nomad.driver import NomadConfig, NomadRobot
from missionctl.robots.nomad.link import NdirectLink
from missionctl.robots.nomad.server import Body, FaultPlan, KinematicBody, NomadServer, Session


class HostPort:
    """The host's end of the pair, as pyserial's port; ``session`` (None: the test plays the robot) is served."""

    def __init__(self, host: socket.socket, clock: SteppedClock, session: Session | None = None):
        self.sock, self.clock, self.session = host, clock, session
        self.sock.setblocking(False)
        self.port = "socketpair"
        self.timeout: float | None = 0.05
        self._robot_left = False

    def serve(self) -> None:
        """Let the robot take what the host wrote, and answer what is due by now."""
        s = self.session
        if s is None or s.expire():
            return
        robot_end = s.channel
        while not self._robot_left and select.select([robot_end], [], [], 0)[0]:
            data = robot_end.recv(4096)
            if not data:
                self._robot_left = True
                break
            s.receive(data)
        try:
            s.send_due()
        except OSError:  # the host has gone: the robot only lets time pass
            pass

    @property
    def in_waiting(self) -> int:
        self.serve()
        try:
            return len(self.sock.recv(65536, socket.MSG_PEEK))
        except BlockingIOError:
            return 0

    def read(self, n: int = 1) -> bytes:
        until = self.clock.now() + (self.timeout or 0.0)
        while True:
            self.serve()
            data = self._take(n)
            due = self.session.due() if self.session is not None else None
            if data or due is None or due > until:
                if not data:
                    self.clock.sleep(until - self.clock.now())
                    self.serve()
                    data = self._take(n)
                return data
            self.clock.sleep(due - self.clock.now())

    def _take(self, n: int) -> bytes:
        try:
            data = self.sock.recv(n)
        except BlockingIOError:
            return b""
        if not data:  # as pyserial says of a line whose other end has hung up
            raise serial.SerialException("device reports readiness to read but returned no data")
        return data

    def write(self, data: bytes) -> int:
        self.sock.sendall(data)
        return len(data)

    def close(self) -> None:
        self.sock.close()


class PairedRobot:
    """A software robot on the robot's end of a socket pair; ``connect`` sets up a driver on the host's end.

    ``events`` is what the robot saw and did, as ``(kind, detail)``.
    """

    def __init__(self, body: Body | None = None, faults: FaultPlan | None = None, **server: Any):
        self.clock = SteppedClock()
        self.events: list[tuple[str, str]] = []
        self.body = body or KinematicBody()
        self.server = NomadServer(self.body, faults=faults, on_event=self._note, clock=self.clock, **server)
        host, robot_end = socket.socketpair()
        self.port = HostPort(host, self.clock, self.server.session(robot_end))

    def _note(self, kind: str, detail: str) -> None:
        self.events.append((kind, detail))

    def commands(self) -> list[str]:
        return [d for k, d in self.events if k == "command"]

    def link(self, config: NomadConfig, on_fault: FaultHandler | None = None) -> NdirectLink:
        return NdirectLink(self.port, on_fault=on_fault, reply_timeout=config.reply_timeout,  # type: ignore[arg-type]
                           misses_allowed=config.misses_allowed, clock=self.clock, name="socketpair")

    def connect(self, start: Pose = (0.0, 0.0, 0.0), config: NomadConfig | None = None, *,
                on_fault: FaultHandler | None = None, **robot: Any) -> NomadRobot:
        config = config or NomadConfig()
        return NomadRobot.set_up(self.link(config, on_fault), start, config=config, clock=self.clock, time_of_day=0.0,
                                 **robot)

    def idle(self, seconds: float) -> None:
        """Let ``seconds`` pass with no word from the host."""
        self.clock.sleep(seconds)
        self.port.serve()

    def close(self) -> None:
        self.port.close()
        if self.port.session is not None:
            self.port.session.channel.close()
