"""Ending `batch` and `sim` with real signals: the workers end at once, no process is left behind, exit 130 on Ctrl-C.

Real processes (a local pool of 2 forked workers), real signals. Each wait has a time limit that fails the
test, and every process a test started is killed afterwards whatever happened.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TypeVar

import pytest
from click.testing import CliRunner

from missionctl.cli import main

ROOT = Path(__file__).resolve().parents[1]
#: far more runs than a test lets happen: a batch that ran its queue out would blow every time limit
RUNS = "400"
T = TypeVar("T")


def until(what: str, found: Callable[[], T], limit: float = 30.0, every: float = 0.05) -> T:
    """Poll ``found`` every ``every`` seconds until it gives something true; fail the test after ``limit``."""
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        value = found()
        if value:
            return value
        time.sleep(every)
    pytest.fail(f"no {what} after {limit:g} s")


def _stat(pid: int) -> list[str] | None:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def alive(pid: int) -> bool:
    """Whether ``pid`` is a process that still runs (a zombie has ended)."""
    fields = _stat(pid)
    return fields is not None and fields[0] != "Z"


def children(pid: int) -> list[int]:
    """The live processes whose parent is ``pid`` (each of its threads' children, as Linux lists them)."""
    found = []
    for task in Path(f"/proc/{pid}/task").glob("*/children"):
        try:
            found += [int(c) for c in task.read_text().split()]
        except OSError:
            pass
    return [c for c in found if alive(c)]


def workers_of(pid: int) -> list[int]:
    """The batch's worker processes (not multiprocessing's resource tracker): forked, they have its command line."""
    def command(p: int) -> bytes | None:
        try:
            return Path(f"/proc/{p}/cmdline").read_bytes()
        except OSError:
            return None

    batch = command(pid)
    return [c for c in children(pid) if batch is not None and command(c) == batch]


@contextmanager
def started(*args: str) -> Iterator[subprocess.Popen]:
    """``missionctl ARGS`` in a session of its own; it and everything it started are killed afterwards."""
    proc = subprocess.Popen([sys.executable, "-m", "missionctl", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        yield proc
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.communicate()


def ended(proc: subprocess.Popen, limit: float, after: str) -> str:
    """The process's stderr once it has ended and closed its output (so have its children); fail after ``limit``."""
    try:
        return proc.communicate(timeout=limit)[1]
    except subprocess.TimeoutExpired:
        pytest.fail(f"still running, or its output still held open, {limit:g} s after {after}")


BATCH = ("batch", "--scenario", "fax_trials", "--runs", RUNS, "--workers", "2", "--json")


def two_workers(proc: subprocess.Popen) -> list[int]:
    """The batch's two workers, once both are there."""
    def both() -> list[int] | None:
        found = workers_of(proc.pid)
        return found if len(found) == 2 else None

    return until("2 workers", both)


@pytest.mark.parametrize("how, code", [
    ("SIGINT to the batch process", 130),
    ("Ctrl-C in its terminal (SIGINT to the process group)", 130),
    ("SIGTERM to the batch process", 128 + signal.SIGTERM),
    ("SIGHUP to the batch process", 128 + signal.SIGHUP),
    ("SIGHUP to the process group (the ssh session dropped)", 128 + signal.SIGHUP),
])
def test_a_signal_to_batch_ends_its_workers_at_once_and_leaves_no_process(how, code):
    sig = {"SIGINT": signal.SIGINT, "Ctrl-C": signal.SIGINT, "SIGTERM": signal.SIGTERM,
           "SIGHUP": signal.SIGHUP}[how.split()[0]]
    with started(*BATCH) as proc:
        pool = two_workers(proc)
        everything = children(proc.pid)  # the workers and multiprocessing's resource tracker
        if "group" in how:
            os.killpg(proc.pid, sig)
        else:
            os.kill(proc.pid, sig)
        err = ended(proc, 15, f"{how}: the workers went on with the queued runs")
        assert proc.returncode == code, err
        assert "Traceback" not in err
        assert pool and not [p for p in pool if alive(p)]
        until("end of every process the batch started", lambda: not [p for p in everything if alive(p)], 10)
    if sig == signal.SIGINT:
        assert "interrupted" in err


def test_a_signal_while_the_first_worker_is_being_born_ends_the_batch_without_a_traceback():
    # the moment the first worker exists, the batch is still writing its start to it and starting the second;
    # a signal then used to cut that short (a third of the time: EOFError in the worker, or exit 70)
    for sig in (signal.SIGINT, signal.SIGTERM):  # KeyboardInterrupt, and the SystemExit SIGTERM and SIGHUP raise
        with started(*BATCH) as proc:
            until("a worker", lambda: workers_of(proc.pid), 30, every=0.001)
            os.kill(proc.pid, sig)
            err = ended(proc, 15, f"{sig.name} at the first worker's birth")
            assert proc.returncode == 128 + sig, err
            assert "Traceback" not in err and "internal error" not in err, err


def test_workers_of_a_killed_batch_do_not_run_on_as_orphans():
    with started(*BATCH) as proc:
        pool = two_workers(proc)
        os.kill(proc.pid, signal.SIGKILL)  # no handler runs: the workers must notice on their own
        ended(proc, 10, "SIGKILL: the workers run on, holding its output open")
        assert not [p for p in pool if alive(p)]


def test_ctrl_c_ends_sim_with_130_and_a_log_that_is_a_valid_prefix(tmp_path):
    log = tmp_path / "run.jsonl"
    with started("sim", "--scenario", "fax_trials", "--realtime", "--quiet", "--log", str(log)) as proc:
        until("first log line", lambda: log.exists() and log.read_text().count("\n") >= 2)
        os.kill(proc.pid, signal.SIGINT)
        err = ended(proc, 10, "Ctrl-C")
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err and "Aborted" not in err
    lines = log.read_text().splitlines()
    assert lines and all(json.loads(x)["type"] for x in lines)


@pytest.mark.parametrize("address", ["nowhere", "bogus://host:8786", "tcp://127.0.0.1:9"])
def test_a_bad_dask_address_is_a_clear_error(address):
    import dask.config

    # the wait a user can set (docs/trials.md): nothing listens on port 9, so the default would wait all 5 s
    with dask.config.set({"missionctl.dask-connect": "0.5s"}):
        result = CliRunner().invoke(main, ["batch", "--scenario", "fax_trials", "--runs", "2", "--dask", address])
    assert result.exit_code == 1, result.output
    assert f"--dask {address}: no Dask scheduler there" in result.output
    assert "internal error" not in result.output and "Traceback" not in result.output
    if address.startswith("tcp://"):
        assert "after 0.5 s" in result.output, result.output  # it waited the configured time, not its default
