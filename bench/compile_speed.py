"""Compile speed: the fax mission, a generated 5,000-line mission, its timeline, and `missionctl --help`.

Targets (issue 2): fax mission < 30 ms (median of 50, in process), 5,000 lines
< 1 s, `missionctl --help` < 0.25 s wall. Each figure is printed with a
baseline measured in the same run: parsing and import resolution alone for
the compiles, a bare `python -c pass` for the command's start-up.

`python bench/compile_speed.py --against REV` measures what a change costs:
the same compiles (CPU time) with this tree's library and with revision REV's
(exported with `git archive`), in alternating processes, so both see the same
machine load; it prints the medians side by side.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

from missionctl.compiler import compile_file
from missionctl.compiler.timeline import timeline
from missionctl.deliberative.loaders import load_map
from missionctl.deliberative.preview import planned_legs
from missionctl.diagnostics import BadInput
from missionctl.language.imports import load_program
from missionctl.resources import data_dir

FAX = data_dir("missions") / "fax_delivery.cdl"


def median_ms(fn: Callable[[], object], runs: int, clock: Callable[[], float] = time.perf_counter) -> float:
    """Median time of ``runs`` calls; ``clock=time.process_time`` is CPU time, steady on a busy machine."""
    times = []
    for _ in range(runs):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return statistics.median(times) * 1e3


def generated_mission(lines: int) -> str:
    """A mission of about ``lines`` lines: motivations, processes, states in a ring, transitions."""
    n = max(2, lines // 7)
    out = ['import "standard.cdl";', "motivation curiosity = 0.5;", "motivation boredom = 0.2 range 0 .. 2;",
           "process Drift every 10 s { curiosity += 0.045; boredom -= 0.01; }", "mission Big {"]
    for i in range(n):
        head = "start state" if i == 0 else "state"
        out += [f"    {head} S{i}: GoTo(({i % 40} m, {i % 12} m), noise_gain = 0.1 + 0.1 * curiosity) {{",
                f'        on enter {{ say "state {i}"; boredom += 0.01; }}',
                f"        every {5 + i % 7} s {{ curiosity -= 0.001; }}", "    }"]
    for i in range(n):
        out += [f"    S{i} -> S{(i + 1) % n} when AtGoal(({i % 40} m, {i % 12} m)) or time_in_state > {i % 50 + 1} s;",
                f"    S{i} -> S{(i + 7) % n} when DetectSoundMotivated and boredom > 1.5 {{ boredom = 0; }}",
                f"    S{i} -> S{(i + 3) % n} when button(skip_{i % 9}) and distance_to(home) > 2 m;"]
    out += ["    exception Lost when no_progress(30 s) -> recover localize;", "}"]
    return "\n".join(out) + "\n"


def typical_mission(lines: int) -> str:
    """A mission of about ``lines`` lines written the way the shipped ones are.

    The fax mission's mix, repeated with renamed states: comments and blank
    lines, states with enter actions and timed blocks, transitions, a reaction
    per block. ``generated_mission`` is the dense variant (every line code).
    """
    out = ['// A long patrol, generated: the fax mission\'s density, repeated.', 'import "standard.cdl";', "",
           "motivation curiosity = 0.5;", "motivation boredom = 0.2 range 0 .. 2;",
           "process Drift every 10 s { curiosity += 0.045; boredom -= 0.01; }", "",
           "mission Big {", "    start state Idle: Stop();", "    Idle -> S0 when request(patrol);", ""]
    i = 0
    while len(out) < lines - 2:
        nxt = f"S{i + 1}"
        out += [f"    // Leg {i}: out to the far office and back, asking for company on the way.",
                f"    state S{i}: GoTo(({i % 40} m, {i % 12} m)) {{",
                f'        on enter {{ say "Heading out on leg {i}."; }}',
                f"        every {5 + i % 7} s {{ boredom += 0.01; }}",
                "    }",
                f"    state W{i}: Stop() {{",
                f'        on enter {{ say "Waiting on leg {i}."; }}',
                '        on person_near(2 m) { say "Hello there."; curiosity -= 0.01; }',
                "    }",
                f"    S{i} -> W{i} when AtGoal(({i % 40} m, {i % 12} m));",
                f"    W{i} -> {nxt} when time_in_state > 10 s or boredom > 1.5 {{ boredom = 0; }}",
                f"    S{i}, W{i} -> Idle when button(stop_patrol);",
                ""]
        i += 1
    out += [f"    state S{i}: Stop();", "}"]
    return "\n".join(out) + "\n"


def with_syntax_errors(text: str, errors: int) -> str:
    """``text`` with ``errors`` of its state lines, evenly spaced, missing their state's name."""
    lines = text.splitlines()
    states = [i for i, line in enumerate(lines) if line.startswith("    state S")]
    for i in states[:: max(1, len(states) // errors)][:errors]:
        lines[i] = lines[i].replace("state S", "state : S", 1)
    return "\n".join(lines) + "\n"


def reported(path: Path) -> int:
    """How many syntax errors compiling ``path`` reports."""
    try:
        compile_file(path)
    except BadInput as e:
        return len(e.diagnostics)
    raise AssertionError(f"{path} compiled")


def cpu_figures() -> dict[str, float]:
    """CPU ms of the three compiles (fax, typical and dense 5,000 lines), for ``--against``."""
    compile_file(FAX)
    out = {"fax mission": median_ms(lambda: compile_file(FAX), 50, time.process_time)}
    with tempfile.TemporaryDirectory() as tmp:
        for label, make in (("typical", typical_mission), ("dense", generated_mission)):
            big = Path(tmp) / f"{label}.cdl"
            big.write_text(make(5000), encoding="utf-8")
            compile_file(big)
            out[f"5,000-line {label}"] = median_ms(partial(compile_file, big), 5, time.process_time)
    return out


def against(rev: str, rounds: int = 6) -> None:
    """This tree's compiles against revision ``rev``'s, alternating processes; medians of ``rounds`` each."""
    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(root), "archive", rev], capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        trees = {rev: tmp, "this tree": str(root)}
        got: dict[str, list[dict[str, float]]] = {name: [] for name in trees}
        for _ in range(rounds):
            for name, tree in trees.items():
                env = {**os.environ, "PYTHONPATH": tree}
                out = subprocess.run([sys.executable, __file__, "--cpu-figures"], env=env, capture_output=True,
                                     text=True, check=True).stdout
                got[name].append(json.loads(out))
    for figure in got[rev][0]:
        before = statistics.median(r[figure] for r in got[rev])
        after = statistics.median(r[figure] for r in got["this tree"])
        print(f"{figure} compile, CPU: {rev} {before:.2f} ms, this tree {after:.2f} ms "
              f"({100 * (after - before) / before:+.1f} %), medians of {rounds} alternating processes")


def main() -> None:
    if sys.argv[1:2] == ["--cpu-figures"]:
        print(json.dumps(cpu_figures()))
        return
    if sys.argv[1:2] == ["--against"]:
        against(sys.argv[2])
        return
    compile_file(FAX)  # warm: the grammar is analysed once per process
    fax = median_ms(lambda: compile_file(FAX), 50)
    fax_parse = median_ms(lambda: load_program(FAX), 50)
    fax_cpu = median_ms(lambda: compile_file(FAX), 50, time.process_time)
    print(f"fax mission compile: {fax:.2f} ms median of 50 (target < 30 ms), {fax_cpu:.2f} ms CPU; "
          f"baseline parse+imports only: {fax_parse:.2f} ms")

    with tempfile.TemporaryDirectory() as tmp:
        for label, make in (("typical", typical_mission), ("dense", generated_mission)):
            big = Path(tmp) / f"{label}.cdl"
            text = make(5000)
            big.write_text(text, encoding="utf-8")
            count = text.count("\n")
            fsa = compile_file(big)
            big_ms = median_ms(partial(compile_file, big), 5)
            big_cpu = median_ms(partial(compile_file, big), 5, time.process_time)
            big_parse = median_ms(partial(load_program, big), 5)
            if label == "typical":
                big_parse_typical = big_parse
            print(f"{count}-line {label} mission ({len(text) // 1024} KB, {len(fsa.states)} states, "
                  f"{len(fsa.transitions)} transitions): {big_ms:.0f} ms median of 5 (target < 1000 ms), "
                  f"{big_cpu:.0f} ms CPU; baseline parse+imports only: {big_parse:.0f} ms")

        broken = Path(tmp) / "broken.cdl"
        broken.write_text(with_syntax_errors(typical_mission(5000), 10), encoding="utf-8")
        errors_ms = median_ms(partial(reported, broken), 5)
        print(f"5,000-line typical mission with 10 syntax errors, all reported: {errors_ms:.0f} ms median of 5; "
              f"baseline the same mission parsed without them: {big_parse_typical:.0f} ms")

    office = load_map(data_dir("maps") / "office.yaml")  # check --timeline --map office, in process
    with_map = median_ms(lambda: compile_file(FAX, floor_map=office), 5)
    mission = compile_file(FAX, floor_map=office)
    legs, heading = planned_legs(mission, office), office.places["home"].pose[2]
    predicted = median_ms(lambda: timeline(mission, legs, heading), 5)
    print(f"fax mission timeline on the office: {predicted:.0f} ms median of 5; "
          f"baseline its compile with the map: {with_map:.1f} ms")

    exe = Path(sys.executable).with_name("missionctl")
    cmd = [str(exe), "--help"] if exe.exists() else [sys.executable, "-m", "missionctl.cli", "--help"]
    help_ms = median_ms(lambda: subprocess.run(cmd, capture_output=True, check=True), 7)
    bare = median_ms(lambda: subprocess.run([sys.executable, "-c", "pass"], check=True), 7)
    print(f"missionctl --help: {help_ms:.0f} ms wall, median of 7 (target < 250 ms); "
          f"baseline python -c pass: {bare:.0f} ms")


if __name__ == "__main__":
    main()
