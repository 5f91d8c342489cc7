"""Ending when told to: a signal unwinds the command, so whatever it started is stopped on the way out.

Ctrl-C is Python's KeyboardInterrupt already; SIGTERM (``kill``, a service
manager) and SIGHUP (the ssh session dropped) would kill the process where it
stands, leaving a batch's worker processes running on as orphans. Within
``signals_unwind()`` they raise SystemExit(128 + signal), the exit status a
shell reports for a process a signal ended, and every ``finally`` runs.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

#: the exit status of a command interrupted by Ctrl-C (128 + SIGINT), as shells report it
INTERRUPTED = 128 + signal.SIGINT
#: the signals that end a command as SystemExit inside ``signals_unwind`` (SIGHUP where the platform has it)
ENDING = tuple(s for s in (getattr(signal, "SIGTERM", None), getattr(signal, "SIGHUP", None)) if s is not None)


@contextmanager
def signals_unwind() -> Iterator[None]:
    """Within the block, SIGTERM and SIGHUP raise SystemExit(128 + signal); the old handlers come back after.

    Only the main thread receives signals; elsewhere this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def end(signum: int, frame: object) -> None:
        for s in ENDING:  # a second signal must not cut the unwinding short
            signal.signal(s, signal.SIG_IGN)
        raise SystemExit(128 + signum)

    previous = {s: signal.signal(s, end) for s in ENDING}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
