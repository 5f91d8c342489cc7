"""Simulated time held to K x the wall clock, with pause and step: ``sim --realtime``, ``--speed``, the console.

A ``Pace`` is called by the simulation's thread after every tick (``SimRobot``'s
``on_tick``) and sleeps there until the wall clock has caught up; other threads
(the console's web server) pause, resume, step and change the speed at any
time. The executive never knows: it sees ticks, as it does on the real robot,
whose driver paces the same way in ``advance()``.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

#: the longest single wait (s): a change of speed or a resume takes effect within it
_MAX_WAIT = 0.25


class Pace:
    """Holds mission time ``t`` to ``speed`` x the wall clock; thread-safe.

    ``clock`` (monotonic seconds) and ``wait(condition, timeout)`` are injectable so
    that the pacing can be tested without waiting. ``on_hold`` runs in the
    simulation's thread each time it stops at a pause (the console shows where).
    """

    def __init__(self, speed: float = 1.0, *, paused: bool = False, clock: Callable[[], float] = time.monotonic,
                 wait: Callable[[threading.Condition, float | None], object] | None = None,
                 on_hold: Callable[[], None] | None = None) -> None:
        if not speed > 0:
            raise ValueError(f"the speed must be positive, got {speed}")
        self._cond = threading.Condition()
        self._clock = clock
        self._wait = wait or (lambda cond, timeout: cond.wait(timeout))
        self.on_hold = on_hold
        self._speed = float(speed)
        self._paused = paused
        self._until: float | None = None  # a step: run to this mission time, then pause
        self._released = False
        self._anchor: tuple[float, float] | None = None  # (wall, mission) time pacing counts from
        self.t = 0.0

    # -- what other threads ask --------------------------------------------------------------------

    @property
    def speed(self) -> float:
        return self._speed

    @property
    def paused(self) -> bool:
        """Whether the simulation is held (or will be, at the end of a step)."""
        return self._paused

    def set_speed(self, speed: float) -> None:
        if not speed > 0:
            raise ValueError(f"the speed must be positive, got {speed}")
        with self._cond:
            self._speed = float(speed)
            self._anchor = None
            self._cond.notify_all()

    def pause(self) -> None:
        with self._cond:
            self._paused, self._until = True, None
            self._cond.notify_all()

    def resume(self) -> None:
        with self._cond:
            self._paused, self._until = False, None
            self._anchor = None
            self._cond.notify_all()

    def step(self, seconds: float) -> None:
        """From a pause, run ``seconds`` of mission time (at least one tick), then pause again."""
        with self._cond:
            self._paused = True
            self._until = self.t + max(seconds, 1e-6) - 1e-9
            self._anchor = None
            self._cond.notify_all()

    def release(self) -> None:
        """Stop holding the simulation back for good (the run is being torn down)."""
        with self._cond:
            self._released = True
            self._cond.notify_all()

    # -- the simulation's thread -------------------------------------------------------------------

    def __call__(self, t: float) -> None:
        """Called after the tick that reached mission time ``t``: return when the wall clock says so."""
        with self._cond:
            self.t = t
            if self._until is not None and t >= self._until:
                self._until = None
            while self._paused and self._until is None and not self._released:
                self._anchor = None
                if self.on_hold is not None:
                    self._cond.release()
                    try:
                        self.on_hold()
                    finally:
                        self._cond.acquire()
                if self._paused and self._until is None and not self._released:
                    self._wait(self._cond, None)
            while not self._released:
                now = self._clock()
                if self._anchor is None:
                    self._anchor = (now, t)
                due = self._anchor[0] + (t - self._anchor[1]) / self._speed
                if due <= now or (self._paused and self._until is None):
                    break
                self._wait(self._cond, min(due - now, _MAX_WAIT))
