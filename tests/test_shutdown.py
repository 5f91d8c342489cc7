"""A signal that ends a command is never lost, even where Python drops the exception its handler raised.

Python ignores an exception raised in a weakref callback or a ``__del__`` (the garbage collector runs them in
the middle of anything), and a Cython module's start clears one: a Ctrl-C to a paced run with its console was
lost so, now and then, and a lost SIGTERM left the process ignoring any other. Real signals, real drops: the
handler runs inside a finalizer, as when the collector happens to run one at that moment.
"""

from __future__ import annotations

import signal
import weakref

import pytest

from missionctl.app import prepare, simulate
from missionctl.events import Event, Transition
from missionctl.shutdown import raise_if_ending, signals_unwind

#: Python reports each dropped exception as "ignored" (pytest as a warning): here that is the point
pytestmark = pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
ENDINGS = [(signal.SIGINT, KeyboardInterrupt, None), (signal.SIGTERM, SystemExit, 128 + signal.SIGTERM),
           (signal.SIGHUP, SystemExit, 128 + signal.SIGHUP)]


class _Thing:
    """Something the collector finalizes."""


def dropped(sig: int) -> None:
    """Deliver ``sig`` inside a finalizer: its handler's exception is printed as ignored, and dropped."""
    thing = _Thing()
    weakref.finalize(thing, signal.raise_signal, sig)
    del thing


@pytest.mark.parametrize("sig, kind, code", ENDINGS)
def test_a_signal_whose_exception_was_dropped_is_raised_at_the_next_check(sig, kind, code):
    went_on = False
    with pytest.raises(kind) as raised:
        with signals_unwind():
            dropped(sig)
            went_on = True  # the drop: the handler ran and its exception went nowhere
            raise_if_ending()
    assert went_on
    assert code is None or raised.value.code == code


@pytest.mark.parametrize("sig, kind, code", ENDINGS)
def test_a_block_that_ran_to_its_end_after_a_dropped_signal_ends_with_it(sig, kind, code):
    with pytest.raises(kind):
        with signals_unwind():
            dropped(sig)
    raise_if_ending()  # outside the block: nothing is left over for the next command in this process


def test_a_run_whose_ctrl_c_was_dropped_ends_at_the_next_tick_not_at_its_end():
    prepared = prepare("no_helpers")
    seen: list[Event] = []

    def listener(e: Event) -> None:
        seen.append(e)
        if isinstance(e, Transition) and e.to == "GoToFaxRoom":  # 5 s into a 230 s run
            dropped(signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        with signals_unwind():
            simulate(prepared, None, [listener])
    ticks_after = [e for e in seen if e.t > 5.0 + 1e-9]
    assert seen and not [e for e in ticks_after if e.t > 5.2], "the run went on after Ctrl-C"
