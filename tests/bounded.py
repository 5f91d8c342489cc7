"""Time and memory bounds for the tests of inputs that once hung or ate gigabytes: a regression fails the test,
not the suite (nor the shared machine)."""

from __future__ import annotations

import contextlib
import resource
import signal
import subprocess
import sys
from pathlib import Path
from typing import Iterator

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_bounded(args: list[str], seconds: float = 30.0, megabytes: int = 1024) -> subprocess.CompletedProcess:
    """``python -m missionctl ARGS`` in a process of at most ``megabytes`` of memory; the test fails if it
    is not done in ``seconds``."""
    def limit() -> None:
        cap = megabytes * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    try:
        return subprocess.run([sys.executable, "-m", "missionctl", *args], capture_output=True, text=True,
                              timeout=seconds, cwd=ROOT, preexec_fn=limit)
    except subprocess.TimeoutExpired:
        pytest.fail(f"missionctl {' '.join(args)[:200]} was not done in {seconds} s")


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Fail the test if the block (Python code, in the main thread) is not done in ``seconds``."""
    def expired(signum: int, frame: object) -> None:
        pytest.fail(f"not done in {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
