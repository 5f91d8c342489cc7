"""Milliseconds to read a run's log with ``read_log``, against parsing its JSON alone.

The log is the 230 s run of ``no_helpers`` (360 lines). "read_log": the whole
reader (UTF-8, the JSON of each line, each line's model, the checks across
lines); "first read": the same in a fresh process's first call, which also
builds the models' validator (a tool reads one log a process, or two for
``diff``; pydantic's import is most of it). Baseline, measured in the same run:
``json.loads`` of each line.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from missionctl.report.log import read_log

REPEATS = 50
FIRST = """
import time; t = time.process_time()
from missionctl.report.log import read_log
read_log({path!r})
print((time.process_time() - t) * 1000)
"""


def best_ms(fn: Callable[[], Any]) -> float:
    """The best of REPEATS runs, in ms of process time."""
    best = float("inf")
    for _ in range(REPEATS):
        start = time.process_time()
        fn()
        best = min(best, time.process_time() - start)
    return best * 1000


def main() -> None:
    log = Path(tempfile.mkdtemp()) / "no_helpers.jsonl"
    subprocess.run([sys.executable, "-m", "missionctl", "sim", "--scenario", "no_helpers", "--quiet", "--log",
                    str(log)], check=True, stdout=subprocess.DEVNULL)
    first = min(float(subprocess.run([sys.executable, "-c", FIRST.format(path=str(log))], check=True,
                                     capture_output=True, text=True).stdout) for _ in range(5))
    print(f"{'read_log ms':>12} {'json ms':>8} {'first read ms (import, validator, read)':>40}")
    print(f"{best_ms(lambda: read_log(log)):12.2f} "
          f"{best_ms(lambda: [json.loads(x) for x in log.read_text(encoding='utf-8').splitlines()]):8.2f} "
          f"{first:40.1f}")


if __name__ == "__main__":
    main()
