"""Ending when told to: a signal unwinds the command, so whatever it started is stopped on the way out.

Ctrl-C is Python's KeyboardInterrupt already; SIGTERM (``kill``, a service
manager) and SIGHUP (the ssh session dropped) would kill the process where it
stands, leaving a batch's worker processes running on as orphans. Within
``signals_unwind()`` they raise SystemExit(128 + signal), the exit status a
shell reports for a process a signal ended, and every ``finally`` runs. And
none is lost where Python drops the exception its handler raised
(``raise_if_ending``).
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


#: the signal ending the command, from its handler on. Its exception can be dropped where the handler happened
#: to run: Python ignores one raised in a weakref callback or a ``__del__`` (the garbage collector runs them
#: anywhere), and the start of a Cython module clears one. So a run raises it again at every tick
#: (``raise_if_ending``), and ``signals_unwind`` at its end: a Ctrl-C to a paced run with its console was
#: lost in 2 of 15 tries on a loaded machine, and a lost SIGTERM left the process ignoring any other.
_ending: int | None = None


def _exception(signum: int) -> BaseException:
    return KeyboardInterrupt() if signum == signal.SIGINT else SystemExit(128 + signum)


def raise_if_ending() -> None:
    """Raise the exception of the signal ending the command, if one came (its first raise may have been lost)."""
    if _ending is not None:
        raise _exception(_ending)


@contextmanager
def signals_unwind() -> Iterator[None]:
    """Within the block, Ctrl-C raises KeyboardInterrupt, SIGTERM and SIGHUP SystemExit(128 + signal), and no
    signal's exception is lost; the old handlers come back after.

    Only the main thread receives signals; elsewhere this does nothing.
    """
    global _ending
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def end(signum: int, frame: object) -> None:
        global _ending
        if _ending is None:
            _ending = signum
        if signum != signal.SIGINT:  # a second must not cut the unwinding short (Ctrl-C again may, as ever)
            for s in ENDING:
                signal.signal(s, signal.SIG_IGN)
        raise _exception(signum)

    previous = {s: signal.signal(s, end) for s in (signal.SIGINT, *ENDING)}
    try:
        yield
        raise_if_ending()  # the block went on to its end as if nothing had come
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        _ending = None
