"""A fuzzer over map and scenario files: whatever the file, exit 0 or 1, in bounded time and memory.

Mutants of real files (tokens replaced by huge, negative or non-finite
numbers, anchors, aliases, merge keys, tags, brackets; lines dropped,
duplicated, swapped) and documents generated from the files' keys go through
the reader in-process: a map through ``load_map`` and ``map_text``, a scenario
through ``load_scenario`` and ``build_robot`` and the robot's first sensing.
The property: it works, or it is a ``BadInput`` whose every diagnostic
renders; never another exception, never past the time or memory limit. A
few mutants also go through the CLI.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from pathlib import Path

import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from limits import memory_limit, time_limit
from mutation import mutate

from missionctl.cli import main
from missionctl.deliberative.loaders import load_map
from missionctl.deliberative.mapview import map_text
from missionctl.diagnostics import BadInput
from missionctl.resources import data_dir
from missionctl.robots.sim.scenario import build_robot, load_scenario

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
WORK = Path(tempfile.mkdtemp(prefix="missionctl-fuzz-"))
for source in (DATA / "exec" / "two_rooms.yaml", DATA / "exec" / "go_east.cdl", DATA / "sim_room.yaml"):
    shutil.copy(source, WORK / source.name)
(WORK / "idle.cdl").write_text('import "standard.cdl";\nmission Idle { start state A: Stop(); }\n')

MAPS = [(DATA / "exec" / "two_rooms.yaml").read_text(), (DATA / "sim_room.yaml").read_text(),
        (data_dir("maps") / "office.yaml").read_text()]
SCENARIOS = [(DATA / "exec" / "scenario.yaml").read_text(),
             (DATA / "sim_scenario.yaml").read_text().replace("sim_empty.cdl", "idle.cdl"),
             (data_dir("missions") / "scenarios" / "fax_trials.yaml").read_text()
             .replace("../../maps/office.yaml", "office").replace("../fax_delivery.cdl", "idle.cdl")]
MAP_KEYS = ["name", "units", "site", "scenario", "bounds", "walls", "obstacles", "rooms", "places", "aliases",
            "points", "thickness", "polygon", "circle", "radius", "class", "door", "place", "room"]
SCENARIO_KEYS = ["name", "map", "mission", "seed", "tick", "duration", "clock", "robot", "people", "sounds", "events",
                 "localization", "localization_delay", "start", "odometry", "sonar_period", "at", "route", "speed",
                 "helps", "source", "level", "every", "count", "length", "request", "from", "button"]
#: what a mutation puts in place of a token: extremes of every kind a value can have
HOSTILE = ["1e308", "-1e308", "1.0e+400", "1" + "0" * 400, "-5", "0", ".nan", ".inf", "-.inf", "nan", "1e-300 s",
           "1e-300", "10 min", "&a", "*a", "&a [*a, *a]", "<<:", "!!python/object:os.system", "!!binary", "[", "]",
           "{", "}", ":", "-", ",", "'", '"', "~", "null", "true", "home", "office", "two_rooms.yaml", "[500, 500]",
           "x" * 300, "\t", "\r", "? ", "|", ">", "%YAML 1.1", "---", "..."]
TOKEN = re.compile(r"[-+]?\d[\w.+-]*|\w+|\S")


@st.composite
def mutant(draw: st.DrawFn, sources: list[str]) -> str:
    text = draw(st.sampled_from(sources))
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["token", "token", "token", "lines", "alias"]))
        if kind == "token":
            tokens = list(TOKEN.finditer(text))
            m = tokens[draw(st.integers(0, len(tokens) - 1))]
            text = text[:m.start()] + draw(st.sampled_from(HOSTILE)) + text[m.end():]
        elif kind == "lines":  # a line dropped, duplicated or swapped: keys lost or given twice
            text = "\n".join(mutate(draw, text.split("\n"), 1))
        else:  # an anchor on one value, an alias to it in another place
            tokens = [m for m in TOKEN.finditer(text) if m.group(0)[0].isalnum()]
            a, b = sorted(draw(st.lists(st.integers(0, len(tokens) - 1), min_size=2, max_size=2)))
            ma, mb = tokens[a], tokens[b]
            text = text[:ma.start()] + "&x " + text[ma.start():mb.start()] + "*x" + text[mb.end():]
    return text


def values(keys: list[str]) -> st.SearchStrategy:
    """Any YAML value, its mappings keyed by the files' own keys or any text."""
    leaves = (st.none() | st.booleans() | st.integers(-10**30, 10**30) | st.floats() | st.sampled_from(HOSTILE)
              | st.text(max_size=12))

    def nest(inner: st.SearchStrategy) -> st.SearchStrategy:
        return st.lists(inner, max_size=4) | st.dictionaries(st.sampled_from(keys) | st.text(max_size=6), inner,
                                                             max_size=4)

    return st.recursive(leaves, nest, max_leaves=20)


@st.composite
def generated(draw: st.DrawFn, keys: list[str], sources: list[str]) -> str:
    """A real file with some of its keys dropped and others given any value, as YAML."""
    doc = yaml.safe_load(draw(st.sampled_from(sources)))
    anything = values(keys)
    for key in draw(st.lists(st.sampled_from(keys), max_size=4)):
        if draw(st.booleans()) and key in doc:
            del doc[key]
        else:
            doc[key] = draw(anything)
    return yaml.safe_dump(doc, allow_unicode=True)


def holds(run: object) -> None:
    """``run()`` returns or raises a BadInput whose diagnostics render, within 5 s and 800 MB more."""
    with time_limit(5), memory_limit(800):
        try:
            run()  # type: ignore[operator]
        except BadInput as e:
            assert e.diagnostics and all(d.render() for d in e.diagnostics)


def load_and_show(path: Path) -> None:
    map_text(load_map(path))


def load_and_build(path: Path) -> None:
    build_robot(load_scenario(str(path))).sense()


SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow],
                    derandomize=True)


@SETTINGS
@given(text=mutant(MAPS) | generated(MAP_KEYS, MAPS))
def test_any_map_file_is_read_or_refused_in_bounded_time_and_memory(text: str) -> None:
    path = WORK / "fuzz_map.yaml"
    path.write_text(text, encoding="utf-8")
    holds(lambda: load_and_show(path))


@SETTINGS
@given(text=mutant(SCENARIOS) | generated(SCENARIO_KEYS, SCENARIOS))
def test_any_scenario_file_is_read_or_refused_in_bounded_time_and_memory(text: str) -> None:
    path = WORK / "fuzz_scenario.yaml"
    path.write_text(text, encoding="utf-8")
    holds(lambda: load_and_build(path))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(text=mutant(MAPS[:2]), scenario=mutant(SCENARIOS[:1]))
def test_mutants_through_the_cli_exit_0_or_1(text: str, scenario: str) -> None:
    (WORK / "cli_map.yaml").write_text(text, encoding="utf-8")
    (WORK / "cli_scenario.yaml").write_text(scenario, encoding="utf-8")
    for args in (["map", str(WORK / "cli_map.yaml")],
                 ["batch", "--scenario", str(WORK / "cli_scenario.yaml"), "--runs", "1", "--workers", "1",
                  "--compare", "duration=2 s", "duration=1 s"]):
        with time_limit(20), memory_limit(800):
            result = CliRunner().invoke(main, args)
        assert result.exit_code in (0, 1), result.output
        assert "Traceback" not in result.output and "internal error" not in result.output, result.output
        if result.exit_code == 1:
            assert ": error: " in result.output or result.output.startswith("error: "), result.output
