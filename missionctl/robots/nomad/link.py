"""The host end of the Ndirect link: one request, one reply, and the host watchdog.

Like the reference hosts it flushes pending input before each command and
waits up to 1 s for the reply, never retransmitting; a reply that arrives
with a bad checksum is a miss at once (the robot sends one reply a command,
so nothing better is coming). Unlike them it treats
silence as a hazard: three requests in a row without a valid reply (or a
link that breaks) make it try to send ``st`` and raise ``RobotFailure``.
Every irregularity is reported through ``on_fault(kind, detail)``:
``stray``, ``checksum``, ``framing`` (from the codec), ``nak``, ``timeout``,
``late``, ``unexpected``, ``link``, ``watchdog``.

Its deadlines are kept by a ``Clock`` (the wall clock unless told): each
read blocks at most until the deadline, so on a ``SteppedClock`` and a port
that lets it pass while the host waits, a test times the link out exactly.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import serial

from missionctl.diagnostics import BadInput, RobotFailure
from missionctl.events import LinkFaultKind
from missionctl.robots.clock import Clock, WallClock
from missionctl.robots.nomad.codec import FaultHandler, Frame, FrameError, FrameReader, Op, encode_command, frame_size

#: the Nomad 200's on-board daemon greets each TCP client with 10 bytes
GREETING_LEN = 10
T = TypeVar("T")
#: how long to wait for the greeting that pyserial may already have discarded
_GREETING_WAIT = 0.3
#: how long one read may block, so the deadline is kept to within this
_SLICE = 0.05


class NdirectLink:
    """A serial (or TCP) link to a Nomad speaking Ndirect."""

    def __init__(self, port: serial.Serial, *, on_fault: FaultHandler | None = None,
                 reply_timeout: float = 1.0, misses_allowed: int = 3, name: str = "", clock: Clock | None = None):
        self.port = port
        self.clock = clock or WallClock()
        self.name = name or str(port.port)
        self.reply_timeout = reply_timeout
        self.misses_allowed = misses_allowed
        self.misses = 0
        self.greeting = b""
        self.closed = False
        self._on_fault = on_fault or (lambda kind, detail: None)
        self._reader = FrameReader(self._framing_fault)
        self._damaged = False  # a frame with a bad checksum arrived while awaiting a reply
        self.port.timeout = _SLICE

    @classmethod
    def open(cls, url: str, baud: int = 38400, **kw: object) -> NdirectLink:
        """Open a pyserial URL (``/dev/ttyUSB0``, ``socket://host:65001``, ``loop://``)."""
        try:
            port = serial.serial_for_url(url, baudrate=baud, bytesize=8, parity="N", stopbits=1,
                                         timeout=_SLICE, xonxoff=False, rtscts=False)
        except (serial.SerialException, ValueError, OSError) as e:
            raise BadInput.at(f"cannot open the robot's port {url!r}: {e}",
                              hint="give a serial device (/dev/ttyUSB0), socket://HOST:65001 or loop://") from None
        link = cls(port, name=url, **kw)  # type: ignore[arg-type]
        if url.startswith("socket://"):
            link._read_greeting()
        return link

    def transact(self, op: Op, *args: object, timeout: float | None = None, reply_len: int | None = None,
                 decode: Callable[[Frame], T] | None = None) -> T | Frame | None:
        """Send one command and return its decoded reply, or None after a miss (already reported).

        ``reply_len`` (the payload length expected back) lets a read wait for
        the whole reply at once instead of byte by byte; a reply ``decode``
        rejects with FrameError is a miss like a lost one.

        Raises RobotFailure, after trying to stop the robot, when the link
        breaks or the host watchdog fires.
        """
        if self.closed:
            raise RobotFailure(f"the link to the robot on {self.name} is closed")
        request = encode_command(op, *args)
        try:
            self._flush()
            self.port.write(request)
            frame = self._await(op, self.reply_timeout if timeout is None else timeout, reply_len)
            reply = None if frame is None else self._decode(frame, decode)
        except (serial.SerialException, OSError) as e:
            self._on_fault("link", f"{e}")
            self.send_stop()
            raise RobotFailure(f"lost the link to the robot on {self.name} ({e}); it was sent st") from None
        if reply is not None:
            self.misses = 0
            return reply
        self.misses += 1
        if self.misses >= self.misses_allowed:
            detail = (f"no valid reply from the robot on {self.name} for {self.misses} requests in a row "
                      f"({self.reply_timeout:g} s each)")
            self._on_fault("watchdog", detail)
            stopped = self.send_stop()
            raise RobotFailure(detail + ("; it acknowledged st" if stopped else "; st was sent, unacknowledged"))
        return None

    def _decode(self, frame: Frame, decode: Callable[[Frame], T] | None) -> T | Frame | None:
        try:
            return frame if decode is None else decode(frame)
        except FrameError as e:
            self._on_fault("framing", f"reply to opcode {frame.op}: {e}")
            return None

    def send_stop(self) -> bool:
        """Best effort ``st``: never raises; True if the robot acknowledged it."""
        if self.closed:
            return False
        try:
            self._flush()
            self.port.write(encode_command(Op.ST))
            return self._await(Op.ST, min(self.reply_timeout, 0.5), report_timeout=False) is not None
        except (serial.SerialException, OSError, ValueError):
            return False

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            try:
                self.port.close()
            except (serial.SerialException, OSError):
                pass

    def _flush(self) -> None:
        while self.port.in_waiting:
            for late in self._reader.feed(self.port.read(self.port.in_waiting)):
                self._on_fault("late", f"a reply of opcode {late.op} arrived after its timeout")
        self._reader.discard()

    def _await(self, op: Op, timeout: float, reply_len: int | None = None,
               report_timeout: bool = True) -> Frame | None:
        deadline = self.clock.now() + timeout
        whole = frame_size(reply_len) if reply_len is not None else 0
        self._damaged = False
        while True:
            self._until(deadline)
            data = self.port.read(max(1, whole - self._reader.pending, self.port.in_waiting))
            for f in self._reader.feed(data):
                if f.op == op:
                    return f
                if f.op == Op.NAK:
                    self._on_fault("nak", f"the robot refused {op.name} (NAK {f.payload.hex(' ') or 'empty'})")
                    return None
                self._on_fault("unexpected", f"a reply of opcode {f.op} while waiting for {op.name}")
            if self._damaged:
                return None
            if self.clock.now() >= deadline:
                if report_timeout:
                    self._on_fault("timeout", f"no reply to {op.name} within {timeout:g} s")
                return None

    def _framing_fault(self, kind: LinkFaultKind, detail: str) -> None:
        self._damaged |= kind == "checksum"
        self._on_fault(kind, detail)

    def _read_greeting(self) -> None:
        """Take the daemon's 10 greeting bytes off the stream before the first frame.

        pyserial's socket:// flushes its input once connected, so a quick
        daemon's greeting may already be gone: a short wait, then go on.
        """
        deadline = self.clock.now() + _GREETING_WAIT
        buf = b""
        try:
            while len(buf) < GREETING_LEN and self.clock.now() < deadline:
                self._until(deadline)
                buf += self.port.read(GREETING_LEN - len(buf))
        except (serial.SerialException, OSError) as e:
            self.close()
            raise RobotFailure(f"the robot's daemon on {self.name} closed the connection ({e})") from None
        self.greeting = buf

    def _until(self, deadline: float) -> None:
        """Let the next read block for a slice at most, and not past ``deadline``."""
        timeout = max(0.0, min(_SLICE, deadline - self.clock.now()))
        if self.port.timeout != timeout:
            self.port.timeout = timeout
