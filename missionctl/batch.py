"""Trials: many seeded runs of a scenario, and what they say together.

The paper's result is a table of ten trials (7 successes: 4 deliveries with
help and 3 returns home; 3 failures from dead reckoning). Here run ``i`` of a
batch with seed ``S`` uses a seed derived from ``(S, i)`` alone, so a table is
the same whether it ran on one core, on several, or on a Dask cluster.
"""

from __future__ import annotations

import math
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable, Iterable

#: outcomes that count as the mission succeeding (the paper counts returning home after giving up)
SUCCESS = ("delivered", "returned_home")
#: a run that timed out this far (m) from where it believed it was was lost to dead reckoning: more than the
#: clearance of the office's 0.9 m doors for the robot's 0.46 m (0.22 m a side), so it aimed at a door jamb
LOST_POSE_ERROR = 0.2
#: a run that "returned home" this far (m) from where it believed it was stopped outside the 3.5 x 4 m charging
#: room (in 200 fax_trials runs such errors fall in two clusters: up to 1.34 m, and from 2.28 m)
ARRIVED_ELSEWHERE = 1.5


def run_seed(base: int, i: int) -> int:
    """The seed of run ``i`` of a batch seeded with ``base``."""
    import numpy as np

    return int(np.random.SeedSequence([base & 0xFFFFFFFF, i]).generate_state(1)[0] & 0x7FFFFFFF)


_PREPARED: dict[tuple[str, str], Any] = {}


def run_one(scenario: str, seed: int, overrides: str = "") -> dict[str, Any]:
    """One run, as a row of the table. Scenario preparation is cached per worker process."""
    from missionctl.executive.runner import prepare, simulate

    key = (scenario, overrides)
    if key not in _PREPARED:
        _PREPARED[key] = prepare(scenario, overrides=overrides)
    s = simulate(_PREPARED[key], seed)
    return {"seed": seed, "outcome": s["outcome"], "sim_time": s["sim_time"], "pose_error": s["pose_error"]}


def succeeded(row: dict[str, Any]) -> bool:
    """Whether a run is one of the paper's successes: a delivery (the requester took the fax), or home for real."""
    if row["outcome"] == "returned_home":
        return (row["pose_error"] or 0.0) <= ARRIVED_ELSEWHERE
    return row["outcome"] in SUCCESS


def failure_cause(row: dict[str, Any]) -> str:
    """Why a failed run failed, in the paper's terms where possible.

    Dead reckoning shows two ways: stuck at a door it cannot find (a timeout with the belief off by more than a
    door's clearance), or "home" somewhere else.
    """
    error = row["pose_error"] or 0.0
    if (row["outcome"] == "timeout" and error > LOST_POSE_ERROR) or row["outcome"] == "returned_home":
        return "dead reckoning"
    return row["outcome"]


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
    """The outcome of a batch."""

    scenario: str
    seed: int
    rows: tuple[dict[str, Any], ...]

    @property
    def outcomes(self) -> dict[str, int]:
        return dict(sorted(Counter(r["outcome"] for r in self.rows).items()))

    @property
    def successes(self) -> int:
        return sum(succeeded(r) for r in self.rows)

    @property
    def success_rate(self) -> float:
        return self.successes / len(self.rows) if self.rows else 0.0

    @property
    def failures(self) -> dict[str, int]:
        return dict(sorted(Counter(failure_cause(r) for r in self.rows if not succeeded(r)).items()))

    def json(self) -> dict[str, Any]:
        lo, hi = wilson(self.successes, len(self.rows))
        return {"scenario": self.scenario, "seed": self.seed, "runs": len(self.rows), "outcomes": self.outcomes,
                "success_rate": round(self.success_rate, 4), "ci95": [round(lo, 4), round(hi, 4)],
                "failures": self.failures, "per_run": list(self.rows)}


def run_batch(scenario: str, runs: int, seed: int = 0, *, workers: int | None = None, dask: str | None = None,
              overrides: str = "", progress: Callable[[dict[str, Any]], None] | None = None) -> Table:
    """``runs`` seeded runs of ``scenario``: in process, on local processes, or on a Dask cluster."""
    from missionctl.executive.runner import prepare

    # bad input fails here, once, with a clear message; in-process runs (1 worker, Dask threads) reuse it
    _PREPARED[(scenario, overrides)] = prepare(scenario, overrides=overrides)
    seeds = [run_seed(seed, i) for i in range(runs)]
    order = {s: i for i, s in enumerate(seeds)}
    rows = sorted(_execute(scenario, seeds, workers, dask, overrides, progress), key=lambda r: order[r["seed"]])
    return Table(scenario, seed, tuple(rows))


def _execute(scenario: str, seeds: list[int], workers: int | None, dask: str | None, overrides: str,
             progress: Callable[[dict[str, Any]], None] | None) -> Iterable[dict[str, Any]]:
    def report(row: dict[str, Any]) -> dict[str, Any]:
        if progress:
            progress(row)
        return row

    if dask:
        from distributed import Client, as_completed

        with Client(dask, timeout="10s") as client:
            futures = client.map(run_one, [scenario] * len(seeds), seeds, [overrides] * len(seeds), pure=False)
            for f in as_completed(futures):
                yield report(f.result())
        return
    if workers == 1 or len(seeds) == 1:
        for s in seeds:
            yield report(run_one(scenario, s, overrides))
        return
    from concurrent.futures import as_completed as done
    import multiprocessing

    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(run_one, scenario, s, overrides) for s in seeds]
        for f in done(futures):
            yield report(f.result())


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
