"""Milliseconds to read and validate map and scenario files, against parsing their YAML alone.

"load": the whole of ``load_map`` / ``load_scenario`` (the one reader,
missionctl/yamldoc.py, builds the document with every value's position; the
typed models check it; the map's geometry and its checks). "read": the reader
alone. Baseline, measured in the same run: PyYAML's C ``safe_load`` of the same
text, the parse without positions or checks.

Then a run's log (the 230 s of ``no_helpers``, 360 lines): ``read_log`` whole
(UTF-8, each line's JSON, each line's model, the checks across lines) against
``json.loads`` of each line, in the same run; and a fresh process's first read,
which also imports pydantic and builds the models' validator (a tool reads one
log a process, two for ``diff``).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import yaml

from missionctl.deliberative.generate import office_data
from missionctl.deliberative.loaders import load_map
from missionctl.deliberative.maps import dump_map
from missionctl.report.log import read_log
from missionctl.resources import data_dir
from missionctl.robots.sim.scenario import load_scenario
from missionctl.yamldoc import read

REPEATS = 20
FIRST_READ = """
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
    big = Path("/tmp/missionctl-bench-160.yaml")
    big.write_text(dump_map(office_data(160, pillars=True)))
    print(f"{'file':36} {'load ms':>9} {'read ms':>9} {'safe_load ms':>13}")
    for path in (data_dir("maps") / "office.yaml", data_dir("maps") / "marc3f.yaml", big):
        text = path.read_text()
        print(f"{path.name:36} {best_ms(partial(load_map, path)):9.1f} {best_ms(partial(read, text, str(path))):9.1f} "
              f"{best_ms(partial(yaml.load, text, Loader=yaml.CSafeLoader)):13.1f}")
    path = data_dir("missions") / "scenarios" / "no_helpers.yaml"
    text = path.read_text()
    print(f"{'no_helpers (and its map)':36} {best_ms(lambda: load_scenario('no_helpers')):9.1f} "
          f"{best_ms(lambda: read(text, str(path))):9.1f} "
          f"{best_ms(lambda: yaml.load(text, Loader=yaml.CSafeLoader)):13.1f}")

    log = Path(tempfile.mkdtemp()) / "no_helpers.jsonl"
    subprocess.run([sys.executable, "-m", "missionctl", "sim", "--scenario", "no_helpers", "--quiet", "--log",
                    str(log)], check=True, stdout=subprocess.DEVNULL)
    first = min(float(subprocess.run([sys.executable, "-c", FIRST_READ.format(path=str(log))], check=True,
                                     capture_output=True, text=True).stdout) for _ in range(5))
    print(f"\n{'log':36} {'read_log ms':>12} {'json.loads ms':>14} {'first read ms':>14}")
    print(f"{'no_helpers.jsonl':36} {best_ms(lambda: read_log(log)):12.2f} "
          f"{best_ms(lambda: [json.loads(x) for x in log.read_text(encoding='utf-8').splitlines()]):14.2f} "
          f"{first:14.1f}")


if __name__ == "__main__":
    main()
