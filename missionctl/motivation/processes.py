"""Motivational processes: time-dependent changes, circadian rhythms included.

A process with period P runs at t = P, 2P, 3P, ... of mission time, and only
while the current state is one of its ``during`` states (always, if none).
A firing missed because the robot was in another state is skipped, not
deferred: the process models time passing *in* those states. Several run in
one tick in file order. A rhythm over the time of day is simply a process
whose effect reads ``clock`` (``sleepiness = 0.5 - 0.5 * cos(2 * pi * clock / 24 h)``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from missionctl.compiler.fsa import Process

_EPS = 1e-9


@dataclass
class _Schedule:
    process: Process
    during: frozenset[str]
    next_due: float
    run: Callable[[], None]


class ProcessScheduler:
    """Runs the processes that are due, in file order."""

    def __init__(self, processes: tuple[Process, ...], make_runner: Callable[[Process], Callable[[], None]]):
        self._schedules = [_Schedule(p, frozenset(p.during), p.period, make_runner(p)) for p in processes]

    def run_due(self, t: float, state: str) -> list[Process]:
        """Run every process due at mission time ``t`` in ``state``; return those that ran."""
        ran: list[Process] = []
        for s in self._schedules:
            if t + _EPS < s.next_due:
                continue
            periods = int((t + _EPS) // s.process.period)  # catch up without running twice
            s.next_due = (periods + 1) * s.process.period
            if not s.during or state in s.during:
                s.run()
                ran.append(s.process)
        return ran
