"""Bounds for the "never hangs, never grows" tests: a case over its time or memory fails, the suite goes on.

``time_limit`` interrupts the code under test with ``OverTime`` (a
BaseException, so no ``except Exception`` in the code swallows it);
``memory_limit`` caps the process's address space for the duration of a case,
so a case that would grow to gigabytes gets a MemoryError instead of the
machine's memory. Both are guards, not measurements: no test passes by
reading the clock.
"""

from __future__ import annotations

import resource
import signal
from collections.abc import Iterator
from contextlib import contextmanager


class OverTime(BaseException):
    """A case ran past its time limit."""


@contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Raise OverTime in the code under test after ``seconds`` (wall clock; the main thread only)."""

    def expire(signum: int, frame: object) -> None:
        raise OverTime(f"over the time limit of {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _address_space() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmSize in /proc/self/status")


@contextmanager
def memory_limit(extra_mb: int) -> Iterator[None]:
    """At most ``extra_mb`` more address space than the process has now, while the block runs."""
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = _address_space() + extra_mb * 2**20
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def subprocess_limits(memory_mb: int) -> None:
    """For ``subprocess.run(preexec_fn=...)``: the child's address space capped at ``memory_mb``."""
    resource.setrlimit(resource.RLIMIT_AS, (memory_mb * 2**20, memory_mb * 2**20))
