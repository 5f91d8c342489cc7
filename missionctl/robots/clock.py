"""Time on the robot's side: the wall clock, a rehearsal's faster one, and a stepped one.

The Nomad driver paces its 10 Hz cycle and times out its link by a ``Clock``,
and the software robot moves its body and delays its replies by one; the wall
clock is the default everywhere. A rehearsal against ``nomad-sim`` may run
both ends ``speed`` times faster (``WallClock(speed)``), or in lockstep on a
``SteppedClock``: time then moves only when the driver lets a tick pass (and
the software robot when a ``vm`` comes in), so how busy the machine is changes
how long a run takes, never what happens in it. Tests step the same clock,
so none of them sleeps or reads the wall clock to pass.
"""

from __future__ import annotations

import select
import time
from typing import Protocol

#: the longest a wait for input blocks when it waits for nothing else (s of wall time)
POLL = 0.02


class Readable(Protocol):
    def fileno(self) -> int: ...


class Clock(Protocol):
    """Monotonic seconds, and waiting for them to pass."""

    def now(self) -> float:
        """Seconds since some fixed origin; never goes back."""

    def sleep(self, seconds: float) -> None:
        """Let ``seconds`` pass (nothing for zero or less)."""

    def wait(self, channel: Readable, seconds: float | None) -> bool:
        """Until ``channel`` has input or ``seconds`` have passed (None: a short poll); True if it has input."""


class WallClock:
    """The wall clock, ``speed`` times faster (a rehearsal against ``nomad-sim --speed``)."""

    def __init__(self, speed: float = 1.0) -> None:
        if not speed > 0:
            raise ValueError(f"a clock's speed must be positive, got {speed}")
        self.speed = speed

    def now(self) -> float:
        return time.monotonic() * self.speed

    def sleep(self, seconds: float) -> None:
        if seconds > 0:
            time.sleep(seconds / self.speed)

    def wait(self, channel: Readable, seconds: float | None) -> bool:
        timeout = POLL if seconds is None else min(POLL, max(0.0, seconds) / self.speed)
        return bool(select.select([channel], [], [], timeout)[0])


class SteppedClock:
    """Time that moves only when it is let pass: ``sleep`` jumps ahead at once.

    Waiting for time is the same jump (nothing else happens meanwhile), once
    the channel has shown it has no input; a wait for input alone blocks for a
    short poll of the wall clock and leaves the time as it is.
    """

    def __init__(self, start: float = 0.0) -> None:
        self.t = start

    def now(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        if seconds > 0:
            self.t += seconds

    def wait(self, channel: Readable, seconds: float | None) -> bool:
        if select.select([channel], [], [], POLL if seconds is None else 0.0)[0]:
            return True
        if seconds is not None:
            self.sleep(seconds)
        return False
