"""Trials: many seeded runs of a scenario, and what they say together.

The paper's result is a table of ten trials (7 successes: 4 deliveries with
help and 3 returns home; 3 failures from dead reckoning). Here run ``i`` of a
batch with seed ``S`` uses a seed derived from ``(S, i)`` alone, so a table is
the same whether it ran on one core, on several, or on a Dask cluster.
"""

from __future__ import annotations

import gc
import math
import queue
import signal
import sys
import threading
from collections import Counter
from collections.abc import Callable, Collection, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any

from missionctl.events import TIMEOUT
from missionctl.report.summary import RunSummary

#: a failure's cause when the run shows the robot lost to its odometry (docs/trials.md)
DEAD_RECKONING = "dead reckoning"


def run_seed(base: int, i: int) -> int:
    """The seed of run ``i`` of a batch seeded with ``base``."""
    import numpy as np

    return int(np.random.SeedSequence([base & 0xFFFFFFFF, i]).generate_state(1)[0] & 0x7FFFFFFF)


def endings(mission: Any) -> tuple[str, ...]:
    """The outcomes a mission names (``outcome NAME;``), or, for one that names none, its terminal states (a run
    that enters one having named no outcome ends with the state's name)."""
    return tuple(mission.outcomes) or tuple(s.name for s in mission.states if s.terminal)


def success_of(prepared: Any) -> tuple[str, ...]:
    """The outcomes that count as success: the scenario's ``success`` list, checked against the mission, or by
    default the mission's ``endings``."""
    from missionctl.diagnostics import BadInput, Diagnostic, did_you_mean
    from missionctl.language.ast import Outcome

    mission = prepared.mission
    known = endings(mission)
    # a terminal state that says an outcome as it is entered never ends a run with its own name
    says = {s.name: a.name for s in mission.states if s.terminal for a in s.on_enter if isinstance(a, Outcome)}
    anywhere = (*dict.fromkeys([*known, *(s.name for s in mission.states if s.terminal and s.name not in says)]),
                TIMEOUT)
    listed = prepared.scenario.success
    if listed is None:
        return known
    errors = [Diagnostic(f"success: a run never ends as '{name}': entering it says `outcome {says[name]};`", span,
                         hint=f"did you mean '{says[name]}'?") if name in says else
              Diagnostic(f"success: '{name}' is not an outcome of mission {mission.name}", span,
                         hint=did_you_mean(name, anywhere) or f"its outcomes: {', '.join(anywhere)}")
              for name, span in listed if name not in anywhere]
    if errors:
        raise BadInput(errors)
    return tuple(name for name, _ in listed)


def prepare_variants(variants: Sequence[tuple[str, str]]) -> None:
    """Prepare each (scenario, overrides) a command will run, before any runs: a bad second variant of
    ``--compare`` is refused at once, with the first's errors, not after the first's whole batch. An override's
    errors say which variant they are in (``override B:1:5``)."""
    from missionctl.diagnostics import BadInput, Diagnostic
    from missionctl.yamldoc import OVERRIDE

    errors: list[Diagnostic] = []
    for label, (scenario, overrides) in zip("AB", variants):
        try:
            _prepared(scenario, overrides)
        except BadInput as e:
            for d in e.diagnostics:
                if d.span is not None and d.span.path == OVERRIDE:
                    d = replace(d, span=replace(d.span, path=f"{OVERRIDE} {label}"),
                                source_line=d.source_line or overrides)
                if d not in errors:  # two variants of one scenario file share its errors
                    errors.append(d)
    if errors:
        raise BadInput(errors)


#: each thread's prepared scenarios: a Dask worker runs its tasks on several threads, and a prepared scenario's
#: map and planner hold GEOS prepared geometries, which are not thread-safe (libgeos/geos#825): two runs
#: planning on one map at once crashed the worker (SIGSEGV in shapely.covers)
_PREPARED = threading.local()


def _prepared(scenario: str, overrides: str) -> tuple[Any, tuple[str, ...]]:
    """The scenario prepared once per thread of a worker process, with its success outcomes."""
    from missionctl.app import prepare

    cache: dict[tuple[str, str], tuple[Any, tuple[str, ...]]] = _PREPARED.__dict__.setdefault("scenarios", {})
    key = (scenario, overrides)
    if key not in cache:
        prepared = prepare(scenario, overrides=overrides)
        cache[key] = prepared, success_of(prepared)
    return cache[key]


def run_one(scenario: str, seed: int, overrides: str = "") -> dict[str, Any]:
    """One run, as a row of the table. Scenario preparation is cached per worker process."""
    from missionctl.app import simulate

    prepared, success = _prepared(scenario, overrides)
    s = simulate(prepared, seed)
    return {"seed": seed, "outcome": s.outcome, "sim_time": s.sim_time, "pose_error": s.pose_error,
            **judge(s, success)}


def missed(goal: dict[str, Any]) -> bool:
    """Whether a goal believed reached was truly missed by dead reckoning: the robot truly outside the goal's
    tolerance, its belief off by more than that tolerance (so not a near miss at the tolerance's edge)."""
    return goal["distance"] > goal["tolerance"] and goal["error"] > goal["tolerance"]


def judge(summary: RunSummary, success: Collection[str]) -> dict[str, Any]:
    """Success or the cause of failure of a run, from its own summary (docs/trials.md, "Outcomes").

    A success outcome fails as dead reckoning when the goal believed reached as it was named was truly
    missed (``returned_home`` named at home, but the robot is elsewhere). A timeout is dead reckoning when a
    goal believed reached on the way was missed, or when at the end the belief is off by more than the
    tolerance of every goal the robot still pursued: it could not arrive. ``lost`` is that goal, the evidence.
    """
    arrivals, outcome = summary.arrivals, summary.outcome
    if outcome in success:
        lost = next((a for a in arrivals if a["t"] == summary.outcome_t and missed(a)), None)
        return {"success": lost is None, "failure": None if lost is None else DEAD_RECKONING, "lost": lost}
    if outcome == TIMEOUT:
        pursued = summary.pursued
        lost = next((a for a in arrivals if missed(a)), None)
        if lost is None and pursued and all(g["error"] > g["tolerance"] for g in pursued):
            lost = {"t": summary.sim_time, **max(pursued, key=lambda g: g["tolerance"])}
        if lost is not None:
            return {"success": False, "failure": DEAD_RECKONING, "lost": lost}
    return {"success": False, "failure": outcome, "lost": None}


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % by default)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass(frozen=True)
class Table:
    """The outcome of a batch: its rows, judged (``judge``), and the outcomes that counted as success."""

    scenario: str
    seed: int
    rows: tuple[dict[str, Any], ...]
    success: tuple[str, ...] = ()

    @property
    def outcomes(self) -> dict[str, int]:
        return dict(sorted(Counter(r["outcome"] for r in self.rows).items()))

    @property
    def successes(self) -> int:
        return sum(r["success"] for r in self.rows)

    @property
    def success_rate(self) -> float:
        return self.successes / len(self.rows) if self.rows else 0.0

    @property
    def won(self) -> dict[str, int]:
        """Successful runs by outcome: every success outcome, those no run had too."""
        got = Counter(r["outcome"] for r in self.rows if r["success"])
        return {name: got.get(name, 0) for name in dict.fromkeys([*self.success, *sorted(got)])}

    @property
    def failures(self) -> dict[str, int]:
        """Failed runs by cause: dead reckoning, the timeout, or the outcome the mission named."""
        return dict(sorted(Counter(r["failure"] for r in self.rows if not r["success"]).items()))

    def json(self) -> dict[str, Any]:
        lo, hi = wilson(self.successes, len(self.rows))
        return {"scenario": self.scenario, "seed": self.seed, "runs": len(self.rows), "outcomes": self.outcomes,
                "success": list(self.success), "successes": self.won, "success_rate": round(self.success_rate, 4),
                "ci95": [round(lo, 4), round(hi, 4)], "failures": self.failures, "per_run": list(self.rows)}


def run_batch(scenario: str, runs: int, seed: int = 0, *, workers: int | None = None, dask: str | None = None,
              overrides: str = "", progress: Callable[[dict[str, Any]], None] | None = None) -> Table:
    """``runs`` seeded runs of ``scenario``: in process, on local processes, or on a Dask cluster."""
    # bad input fails here, once, with a clear message; in-process runs (1 worker, Dask threads) reuse it
    _, success = _prepared(scenario, overrides)
    seeds = [run_seed(seed, i) for i in range(runs)]
    order = {s: i for i, s in enumerate(seeds)}
    rows = sorted(_execute(scenario, seeds, workers, dask, overrides, progress), key=lambda r: order[r["seed"]])
    return Table(scenario, seed, tuple(rows), success)


def _execute(scenario: str, seeds: list[int], workers: int | None, dask: str | None, overrides: str,
             progress: Callable[[dict[str, Any]], None] | None) -> Iterable[dict[str, Any]]:
    def report(row: dict[str, Any]) -> dict[str, Any]:
        if progress:
            progress(row)
        return row

    if dask:
        rows = _on_dask(dask, scenario, seeds, overrides)
    elif workers == 1 or len(seeds) == 1:
        rows = (run_one(scenario, s, overrides) for s in seeds)
    else:
        rows = _on_processes(workers, scenario, seeds, overrides)
    for row in rows:
        yield report(row)


#: how long to wait for a Dask scheduler to answer before saying it cannot be reached; Dask's configuration
#: key ``missionctl.dask-connect`` overrides it (DASK_MISSIONCTL__DASK_CONNECT=30s, or a dask config file)
DASK_CONNECT = "5s"


def _on_dask(address: str, scenario: str, seeds: list[int], overrides: str) -> Iterator[dict[str, Any]]:
    """The runs on a Dask cluster; an address that is wrong or answers nothing is bad input."""
    from missionctl.diagnostics import BadInput

    try:
        import dask.config
        from distributed import Client
    except ImportError:
        raise BadInput.at("--dask needs the dask extra: pip install 'missionctl[dask]'") from None
    failure = None
    try:
        client = Client(address, timeout=dask.config.get("missionctl.dask-connect", default=DASK_CONNECT))
    except Exception as e:  # unreachable (OSError, TimeoutError), malformed (ValueError); and, seen on a loaded
        # machine, an AssertionError from inside distributed's connect: whatever it is, no scheduler answered
        failure = str(e) or type(e).__name__
    if failure is not None:
        # The half-made Client's __del__ stops its event loop under distributed's class-wide LoopRunner lock.
        # Left to the collector, it ran inside the next Client's start, which holds that lock: a process that
        # tried again hung for good. Collected here (the exception that held it is gone), nothing holds it.
        gc.collect()
        raise BadInput.at(f"--dask {address}: no Dask scheduler there ({failure})",
                          hint="give the scheduler's address, such as tcp://host:8786")
    with client:
        futures = client.map(run_one, [scenario] * len(seeds), seeds, [overrides] * len(seeds), pure=False)
        try:
            yield from _results(_when_done(futures), len(futures))
        finally:
            client.cancel(futures)  # interrupted: the queued runs are dropped, not left to the cluster


def _on_processes(workers: int | None, scenario: str, seeds: list[int], overrides: str) -> Iterator[dict[str, Any]]:
    """The runs on local worker processes; however this ends (done, Ctrl-C, SIGTERM, an error), no worker
    outlives it and no queued run starts after it."""
    import multiprocessing
    from multiprocessing import resource_tracker

    with _signals_held():  # it ignores Ctrl-C and SIGTERM, not a hang-up, and its successor would
        resource_tracker.ensure_running()  # complain of every semaphore: it too is born with the signals held
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(_START),
                               initializer=_worker_start)
    try:
        with _signals_held():  # submitting starts the workers: they are born with the signals held
            futures = [pool.submit(run_one, scenario, s, overrides) for s in seeds]
        yield from _results(_when_done(futures), len(futures))
    except BaseException:
        _terminate(pool)
        raise
    pool.shutdown()


#: How workers start. Forked where that is safe (Linux): a worker is the batch process as it stands, with its
#: modules and its prepared scenario (``_prepared``, made in ``run_batch``), so it starts at once; spawned, each
#: one imported missionctl and prepared the scenario again, 0.7 s of CPU a worker. The batch forks them before
#: it starts any thread (ProcessPoolExecutor launches all forked workers before its own manager thread), and
#: with numpy's BLAS on one thread (``cli.main``). Spawned elsewhere: macOS's system libraries do not survive a
#: fork.
_START = "fork" if sys.platform.startswith("linux") else "spawn"


def _when_done(futures: list[Any]) -> queue.SimpleQueue[Any]:
    """A queue each future (a local pool's or a Dask cluster's) is put on as it finishes, by its done-callback.

    The callbacks are added with the signals held: adding one takes the future's lock, and a signal's
    exception raised as the lock is taken left it held, so the pool's manager thread, cancelling the queued
    runs at the end, waited on it for ever (3 of 25 batches Ctrl-C'd as their workers started hung so)."""
    done: queue.SimpleQueue[Any] = queue.SimpleQueue()
    with _signals_held():
        for f in futures:
            f.add_done_callback(done.put)  # called at once for a run already done
    return done


def _results(done: queue.SimpleQueue[Any], n: int) -> Iterator[dict[str, Any]]:
    """The ``n`` runs' rows as they finish, from ``_when_done``'s queue.

    Not with ``as_completed``: a signal's exception can land anywhere in this thread, and one inside
    as_completed's acquiring of every future's lock left some held, with the same hang (distributed's
    as_completed has locks of its own)."""
    for _ in range(n):
        yield done.get().result()


def _terminate(pool: ProcessPoolExecutor) -> None:
    """End a pool's workers now, mid-run, and drop the queued runs (Python 3.14's ``terminate_workers``)."""
    stop = getattr(pool, "terminate_workers", None)
    if stop is not None:
        stop()
        return
    for process in list(getattr(pool, "_processes", {}).values()):
        process.terminate()
    pool.shutdown(wait=True, cancel_futures=True)


#: what a terminal sends a whole process group (Ctrl-C, the session hanging up): the batch's to handle, not
#: the workers', which the batch then ends (SIGTERM stays theirs: it is how a pool ends its workers)
_TERMINAL_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGHUP") if hasattr(signal, name))
#: the signals that end a batch, held while it starts its workers
_HELD = (*_TERMINAL_SIGNALS, signal.SIGTERM)


@contextmanager
def _signals_held() -> Iterator[None]:
    """Hold back the signals that end a batch while workers are started; the first that came is acted on when
    the block ends.

    Two holds. A child inherits this thread's mask, so it is born with them blocked until ``_worker_start``:
    one arriving in between would kill it mid-import, with a traceback. And this process's handlers wait:
    blocking them in this thread is not enough, since another thread (numpy's BLAS pool) takes the signal
    and Python runs the handler here, in the middle of a start, leaving the child its half-written start
    (EOFError in the worker: 5 of 15 batches Ctrl-C'd at the first worker's birth before this, 0 of 30 after).
    """
    caught: list[int] = []
    handlers: dict[int, Any] = {}
    if threading.current_thread() is threading.main_thread():
        handlers = {s: signal.signal(s, lambda signum, frame: caught.append(signum)) for s in _HELD}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD) if hasattr(signal, "pthread_sigmask") else None
    try:
        yield
    finally:
        if old is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)  # those pending now come to ``caught`` too
        for s, handler in handlers.items():
            signal.signal(s, handler)
        if caught:
            signal.raise_signal(caught[0])  # to its own handler, now


def _worker_start() -> None:
    """In each worker: the terminal's signals are the batch's to handle, and a worker whose batch process died
    (even by SIGKILL) exits rather than run on as an orphan."""
    import multiprocessing

    for s in _TERMINAL_SIGNALS:
        signal.signal(s, signal.SIG_IGN)  # one held since the worker was born is dropped with it
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # a forked worker was born with the batch's own handler
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _HELD)  # a SIGTERM held since its birth ends it now
    parent = multiprocessing.parent_process()
    if parent is not None and parent.sentinel is not None:
        threading.Thread(target=_exit_with, args=(parent.sentinel,), name="parent-watch", daemon=True).start()


def _exit_with(sentinel: int) -> None:
    """Block until the parent process has gone, then leave at once."""
    import os
    from multiprocessing.connection import wait

    wait([sentinel])
    os._exit(1)


@dataclass(frozen=True)
class Comparison:
    """Two batches, and whether their success rates differ by more than chance."""

    a: Table
    b: Table

    @property
    def difference(self) -> float:
        return self.b.success_rate - self.a.success_rate

    @property
    def p_value(self) -> float:
        """Two-sided two-proportion z-test."""
        n1, n2 = len(self.a.rows), len(self.b.rows)
        x1, x2 = self.a.successes, self.b.successes
        pooled = (x1 + x2) / (n1 + n2)
        se = math.sqrt(pooled * (1 - pooled) * (1 / n1 + 1 / n2))
        if se == 0:
            return 1.0
        z = abs(x2 / n2 - x1 / n1) / se
        return math.erfc(z / math.sqrt(2))

    @property
    def significant(self) -> bool:
        return self.p_value < 0.05

    def json(self) -> dict[str, Any]:
        return {"a": self.a.json(), "b": self.b.json(), "difference": round(self.difference, 4),
                "p_value": round(self.p_value, 6), "significant": self.significant}
