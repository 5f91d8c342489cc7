"""Trials per minute: 100 runs of ``fax_trials`` on 2 worker processes, against the same 100 runs on 1.

Wall time from the call to the table, so it includes starting the workers
(forked on Linux from the batch, which has prepared the scenario; spawned
elsewhere, each importing missionctl and preparing it again) and collecting
the rows. Baseline, measured in the same run: the same seeds run in this
process, one after the other. Target: 100 runs in under 60 s on 2 workers.
Also prints the CPU a run costs, what two processes of plain Python loops
gain over one on this machine now (on shared or virtual cores far less than
2x): the ceiling the speed-up is to be read against; and the start-up alone,
forked workers against spawned ones, each in a fresh process.
``python bench/batch_speed.py [RUNS]``.
"""

from __future__ import annotations

import multiprocessing
import os
import resource
import statistics
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor

from missionctl.batch import Table, run_batch

SCENARIO = "fax_trials"
SEED = 2004


def timed(runs: int, workers: int) -> tuple[Table, float, float]:
    """The table, its wall time (s), and the CPU time (s) of this process."""
    wall, cpu = time.perf_counter(), time.process_time()
    table = run_batch(SCENARIO, runs, SEED, workers=workers)
    return table, time.perf_counter() - wall, time.process_time() - cpu


def start_up(method: str, rounds: int = 3) -> tuple[float, float]:
    """A batch of 2 short runs on 2 workers started by ``method`` ("fork", "spawn"): its median wall time and
    the median CPU of the batch and its workers (s), in a fresh process each round, so imports count."""
    code = (f"import missionctl.batch as b; b._START = {method!r}; "
            f"b.run_batch({SCENARIO!r}, 2, {SEED}, workers=2, overrides='duration=20')")
    walls, cpus = [], []
    for _ in range(rounds):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        wall = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})
        walls.append(time.perf_counter() - wall)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
    return statistics.median(walls), statistics.median(cpus)


def spin(n: int) -> int:
    """Plain interpreter work, no numpy: what two cores give two processes."""
    x = 0
    for i in range(n):
        x += i
    return x


def parallel_ceiling(n: int = 10_000_000) -> float:
    """Throughput of 2 processes over 1 on the same loops, each in its own spawned worker."""
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        list(pool.map(spin, [n // 5, n // 5]))  # both workers started before timing
        start = time.perf_counter()
        pool.submit(spin, n).result()
        one = time.perf_counter() - start
        start = time.perf_counter()
        list(pool.map(spin, [n, n]))
        two = time.perf_counter() - start
    return 2 * one / two


def main() -> None:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    two, wall2, _ = timed(runs, 2)
    one, wall1, cpu1 = timed(runs, 1)
    assert one.rows == two.rows, "1 and 2 workers disagree"
    sim = sum(r["sim_time"] for r in one.rows)
    print(f"{SCENARIO}: {runs} runs, seed {SEED}: {one.outcomes}")
    print(f"2 workers: {wall2:6.1f} s wall, {60 * runs / wall2:6.1f} runs/min   (target: {runs} runs < 60 s: "
          f"{'met' if wall2 < 60 else 'MISSED'})")
    print(f"1 worker : {wall1:6.1f} s wall, {60 * runs / wall1:6.1f} runs/min   (baseline, same seeds)")
    print(f"speed-up : {wall1 / wall2:.2f}x on 2 workers   (this machine's ceiling now: {parallel_ceiling():.2f}x "
          "for two plain loops)")
    print(f"per run  : {cpu1 / runs:.2f} s CPU for {sim / runs:.0f} s simulated ({sim / cpu1:.0f}x real time)")
    if sys.platform.startswith("linux"):
        (fork_wall, fork_cpu), (spawn_wall, spawn_cpu) = start_up("fork"), start_up("spawn")
        print(f"start-up : 2 runs of 20 s on 2 workers, a fresh process: forked workers {fork_wall:.2f} s wall, "
              f"{fork_cpu:.2f} s CPU; spawned (baseline) {spawn_wall:.2f} s wall, {spawn_cpu:.2f} s CPU")


if __name__ == "__main__":
    main()
