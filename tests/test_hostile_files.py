"""Hostile but fair map files, scenario files and overrides (issue 15): exit 1 at file:line:col, at once.

Each case goes the CLI's way (``missionctl map``, ``sim``, ``batch --compare``)
under a time and a memory limit that fail the test, not the suite; the hang
cases of the issue also run as real processes with their address space
capped. docs/reliability.md has the table of these cases.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from limits import memory_limit, subprocess_limits, time_limit

from missionctl.cli import main

ROOT = Path(__file__).resolve().parents[1]
EXEC = ROOT / "tests" / "data" / "exec"
MAP = (EXEC / "two_rooms.yaml").read_text()
SCENARIO = (EXEC / "scenario.yaml").read_text()
BOMB = "\n".join(['lol0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]'] + [
    f"lol{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]) + "\n"


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    for name in ("two_rooms.yaml", "go_east.cdl"):
        shutil.copy(EXEC / name, tmp_path / name)
    (tmp_path / "nohome.yaml").write_text((EXEC / "two_rooms.yaml").read_text().replace("home:", "den:"))
    return tmp_path


def cli(*args: str, seconds: float = 20, memory_mb: int = 800) -> tuple[int, str]:
    with time_limit(seconds), memory_limit(memory_mb):
        result = CliRunner().invoke(main, list(args))
    assert "Traceback" not in result.output and "internal error" not in result.output, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), repr(result.exception)
    return result.exit_code, result.output


def refused(output: str, where: str, message: str) -> str:
    """The error is at ``where`` (``file:line:col``), says ``message``, and shows the line with a caret: the line."""
    lines = output.splitlines()
    at = [i for i, ln in enumerate(lines) if ln.startswith(f"{where}: error: ")]
    assert at and message in lines[at[0]], f"expected {where}: error: ...{message}\ngot:\n{output}"
    assert lines[at[0] + 2].strip().startswith("^"), output
    return lines[at[0] + 1]


# -- map files --------------------------------------------------------------------------------------------------

MAP_CASES = {
    "alias bomb": (BOMB, "1:7", "anchors (&a0) are not read here"),
    "recursive alias": ("walls: &w [*w]\n", "1:8", "anchors (&w) are not read here"),
    "merge key": (MAP.replace("rooms:\n", "base: &b {thickness: 1}\nrooms:\n"), "8:7", "anchors (&b)"),
    "merge key without anchor": (MAP.replace("thickness: 0.15}", "<<: {thickness: 1}}", 1), "5:58", "merge keys"),
    "python tag": ("name: !!python/object/apply:os.system ['true']\n", "1:7", "the tag !!python/object/apply"),
    "duplicate key": (MAP + "places: {}\n", "16:1", "the key 'places' is given twice (first at line 10)"),
    "400-digit number": (MAP.replace("[1.5, 1.5, 0]", "[1" + "0" * 400 + ", 1.5, 0]"), "11:10", "401 digits"),
    "1e308 thickness": (MAP.replace("thickness: 0.15}", "thickness: 1e308}", 1), "5:69",
                        "the thickness of wall 1 must be at most 1000 m, got 1e+308"),
    "1e308 coordinate": (MAP.replace("[12, 0]", "[1.0e+308, 0]", 1), "5:23",
                         "a point of wall 1 is 1e+308 m from the origin"),
    "nan coordinate": (MAP.replace("[3, 4]", "[.nan, 4]"), "12:10", "'.nan' is not a finite number"),
    "inf coordinate": (MAP.replace("[3, 4]", "[3, -.inf]"), "12:13", "'-.inf' is not a finite number"),
    "long string": (MAP.replace("name: two_rooms", "name: " + "x" * 100_000), "2:7", "a value of 100000 characters"),
    "nesting": ("walls: " + "[" * 100 + "]" * 100 + "\n", "1:40", "nested more than 32 levels deep"),
    "door of no width": (MAP.replace("[[6, 2.5], [6, 3.5]]", "[[6, 3], [6, 3]]"), "9:66",
                         "the door of room 'east_room' has no width"),
    "door wider than its gap": (MAP.replace("[[6, 2.5], [6, 3.5]]", "[[6, 1], [6, 5]]"), "9:66",
                                "the door of room 'east_room' is 4 m wide, but walls or obstacles cover all but 1 m"),
    "room outline of one point": (MAP.replace("[[6, 0], [12, 0], [12, 6], [6, 6]]", "[[6, 0], [6, 0], [6, 0]]"),
                                  "9:24", "the outline of room 'east_room' needs at least 3 distinct points, got 1"),
    "place outside the bounds": (MAP.replace("units: m\n", "units: m\nbounds: [0, 0, 12, 6]\n")
                                 .replace("doorway: [6, 3]", "doorway: [6, 30]"), "16:12",
                                 "place 'doorway' at (6, 30) is outside the map: its bounds [0, 0, 12, 6]"),
    "CR-only line endings": (MAP.replace("places:", "place:").replace("\n", "\r"), "10:1",
                             "unknown key 'place' in the map"),
}


@pytest.mark.parametrize("case", MAP_CASES, ids=list(MAP_CASES))
def test_a_hostile_map_file_is_refused_where_it_is_wrong(folder: Path, case: str) -> None:
    text, where, message = MAP_CASES[case]
    path = folder / "hostile.yaml"
    path.write_text(text, newline="")
    code, output = cli("map", str(path))
    assert code == 1, output
    refused(output, f"{path}:{where}", message)


def test_a_10_mb_map_file_is_refused_by_its_size(folder: Path) -> None:
    path = folder / "big.yaml"
    path.write_text("name: '" + "x" * (10 * 2**20) + "'\n")
    code, output = cli("map", str(path), seconds=5, memory_mb=300)
    assert code == 1 and "more than any map needs" in output


@pytest.mark.parametrize("name", ["x" * 300, "missing", "a" * 5000 + ".yaml"])
def test_a_map_name_that_is_no_file_is_a_clear_error(name: str) -> None:
    code, output = cli("map", name)
    assert code == 1 and "cannot read map file" in output and "shipped maps: marc3f, office" in output


@pytest.mark.parametrize("name, first, args", [
    ("latin1.yaml", "name: x", ["map"]),
    ("latin1.ovl", "MISSION-AREA 10 10", ["map"]),
    ("latin1.yaml", "map: two_rooms.yaml", ["sim", "--quiet", "--scenario"]),
    ("latin1.cdl", "mission Idle {", ["import", "-o", "out", "--"]),
])
def test_a_file_not_in_utf8_is_refused_at_its_first_bad_byte(folder: Path, name: str, first: str,
                                                              args: list[str]) -> None:
    path = folder / name
    path.write_bytes(first.encode() + b"\r\n# caf\xc3\xa9 cr\xe8me\n")  # UTF-8's e-acute, then Latin-1's e-grave
    code, output = cli(*(str(folder / a) if a == "out" else a for a in args), str(path))
    assert code == 1, output
    shown = refused(output, f"{path}:2:10", "is not UTF-8 text (byte 0xe8)")
    assert shown.strip() == "# caf\u00e9 cr\ufffdme" and "save it as UTF-8" in output


# -- scenario files ---------------------------------------------------------------------------------------------

SCENARIO_CASES = {
    "alias bomb": (BOMB, "1:7", "anchors (&a0) are not read here"),
    "merge key": (SCENARIO.replace("robot:\n", "robot:\n  <<: {sonar_period: 1 s}\n"), "9:3", "merge keys"),
    "duplicate key": (SCENARIO + "seed: 8\n", "14:1", "the key 'seed' is given twice (first at line 4)"),
    "tick 1e-300 s": (SCENARIO.replace("tick: 0.1 s", "tick: 1.0e-300 s"), "5:7",
                      "tick must be at least 0.001 s, got '1.0e-300 s'"),
    "sonar_period 1e-300 s": (SCENARIO.replace("robot:\n", "robot:\n  sonar_period: 1.0e-300 s\n"), "9:17",
                              "sonar_period must be 0 (every tick) or at least 1 ms"),
    "negative sonar_period": (SCENARIO.replace("robot:\n", "robot:\n  sonar_period: -1 s\n"), "9:17",
                              "sonar_period must not be negative, got '-1 s'"),
    "negative localization_delay": (SCENARIO + "localization_delay: -2 s\n", "14:21",
                                    "localization_delay must not be negative"),
    "tick against duration": (SCENARIO.replace("tick: 0.1 s", "tick: 1 ms").replace("120 s", "20 min"), "5:7",
                              "makes 1,200,000 ticks: a run has at most 1,000,000"),
    "infinite duration": (SCENARIO.replace("120 s", ".inf"), "6:11", "'.inf' is not a finite number"),
    "nan duration": (SCENARIO.replace("120 s", "nan s"), "6:11", "duration: expected a duration"),
    "huge duration": (SCENARIO.replace("120 s", "1e400 s"), "6:11", "duration must be a finite duration"),
    "start outside the map": (SCENARIO.replace("start: home", "start: [500, 500]"), "9:10",
                              "the robot cannot start at (500.00, 500.00): it is outside the map"),
    "start in a wall": (SCENARIO.replace("start: home", "start: [6, 1, 0]"), "9:10",
                        "the robot cannot start at (6.00, 1.00): it would overlap a wall or an obstacle"),
    "start nan": (SCENARIO.replace("start: home", "start: [.nan, 1, 0]"), "9:11", "'.nan' is not a finite number"),
    "start 1e400": (SCENARIO.replace("start: home", "start: [1e400, 1, 0]"), "9:11", "'1e400' is not a finite"),
    "person outside the map": (SCENARIO + "people:\n  - {name: p, at: [500, 500]}\n", "15:19",
                               "person 'p' cannot stand at (500.00, 500.00): it is outside the map"),
    "person in a wall": (SCENARIO + "people:\n  - {name: p, route: [west, [6, 5]]}\n", "15:29",
                         "person 'p' cannot stand at (6.00, 5.00): it would overlap a wall"),
    "request from outside the map": (SCENARIO.replace("from: east", "from: [-20, 3]"), "12:34",
                                     "event 1: (-20.00, 3.00) cannot be reached: it is outside the map"),
    "request from inside a wall": (SCENARIO.replace("from: east", "from: [6, 1]"), "12:34",
                                   "event 1: (6.00, 1.00) cannot be reached: it is in a wall or an obstacle"),
    "sound outside the map": (SCENARIO + "sounds:\n  - {at: [1e6, 0], level: 4}\n", "15:10",
                              "sound 1: (1000000.00, 0.00) cannot be heard: it is outside the map"),
    "long map name": (SCENARIO.replace("two_rooms.yaml", "x" * 300), "2:6", "the map file xxxxxxxx"),
    "python tag": (SCENARIO.replace("seed: 7", "seed: !!python/object/new:int [7]"), "4:7", "the tag"),
    "the default tick against a short duration": (SCENARIO.replace("tick: 0.1 s\n", "").replace("120 s", "1 ms"),
                                                  "5:11", "tick 0.1 s is longer than the duration, 0.001 s"),
    "a person on the robot's start": (SCENARIO + "people:\n  - {name: p, at: home}\n", "15:19",
                                      "person 'p' at (1.50, 1.50) stands on the robot's start (1.50, 1.50)"),
    "a walker starting on the robot": (SCENARIO + "people:\n  - {name: p, route: [[1.7, 1.5], east]}\n", "15:23",
                                       "person 'p' at (1.70, 1.50) stands on the robot's start"),
    "no start on a map without home": (SCENARIO.replace("  start: home\n", "").replace("two_rooms.yaml",
                                       "nohome.yaml"), "2:6", "the scenario has no robot start and map"),
}


@pytest.mark.parametrize("case", SCENARIO_CASES, ids=list(SCENARIO_CASES))
def test_a_hostile_scenario_file_is_refused_where_it_is_wrong(folder: Path, case: str) -> None:
    text, where, message = SCENARIO_CASES[case]
    path = folder / "hostile.yaml"
    path.write_text(text)
    code, output = cli("sim", "--scenario", str(path), "--quiet")
    assert code == 1, output
    refused(output, f"{path}:{where}", message)


def test_a_scenario_names_a_shipped_map_as_map_does(folder: Path) -> None:
    path = folder / "office.yaml"
    path.write_text("map: office\nmission: go_east.cdl\nduration: 1 s\nevents:\n  - {at: 0.5 s, request: go, "
                    "from: fax_room}\n")
    code, output = cli("sim", "--scenario", str(path), "--quiet", "--json")
    assert code == 0, output
    assert json.loads(output)["outcome"] == "timeout"
    path.write_text("map: ofice\nmission: go_east.cdl\n")
    code, output = cli("sim", "--scenario", str(path), "--quiet")
    assert code == 1 and "the map file ofice does not exist" in output and "did you mean 'office'?" in output


# -- overrides --------------------------------------------------------------------------------------------------

OVERRIDE_CASES = {
    "start=foo": ("1:1", "unknown key 'start' in the scenario", "did you mean 'robot.start'?"),
    "robot.start=foo": ("1:13", "robot start: 'foo' is not a place of map 'two_rooms'", None),
    "robot.start=[500, 500]": ("1:13", "the robot cannot start at (500.00, 500.00): it is outside the map", None),
    "people=x": ("1:8", "people must be a list, got 'x'", None),
    "tick=nan": ("1:6", "tick: expected a duration such as '10 s', got 'nan'", None),
    "tick=0": ("1:6", "tick must be at least 0.001 s, got 0", None),
    "tick=1e-300 s": ("1:6", "tick must be at least 0.001 s", None),
    "duration=inf": ("1:10", "duration: expected a duration such as '10 s', got 'inf'", None),
    "duration=.inf": ("1:10", "'.inf' is not a finite number", None),
    "duration=nan": ("1:10", "duration: expected a duration such as '10 s', got 'nan'", None),
    "duration=-5": ("1:10", "duration must be positive, got -5", None),
    "localization=bogus": ("1:14", "unknown localization 'bogus'", "expected one of: none, operator, map"),
    "robot.sonar_period=-1 s": ("1:20", "sonar_period must not be negative", None),
    "localization_delay=-1": ("1:20", "localization_delay must not be negative", None),
    "localisation=map": ("1:1", "unknown key 'localisation' in the scenario", "did you mean 'localization'?"),
    "seed=x": ("1:6", "seed must be a whole number", None),
}


@pytest.mark.parametrize("override", OVERRIDE_CASES, ids=list(OVERRIDE_CASES))
def test_a_bad_override_is_refused_like_the_same_value_in_the_file(override: str) -> None:
    where, message, hint = OVERRIDE_CASES[override]
    code, output = cli("batch", "--scenario", str(EXEC / "scenario.yaml"), "--runs", "1", "--workers", "1",
                       "--compare", override, "duration=1 min")
    assert code == 1, output
    assert refused(output, f"override A:{where}", message) == f"    {override}"
    if hint:
        assert hint in output


def test_an_override_with_units_works_as_the_file_does() -> None:
    code, output = cli("batch", "--scenario", str(EXEC / "scenario.yaml"), "--runs", "2", "--workers", "1",
                       "--json", "--compare", "duration=1 min,robot.start=[1.5, 1.5, 0]", "duration=60")
    assert code == 0, output
    out = json.loads(output)
    assert out["a"]["per_run"] == out["b"]["per_run"]
    assert out["a"]["outcomes"] == {"arrived": 2}


# -- the hang cases as real processes ---------------------------------------------------------------------------


@pytest.mark.parametrize("args", [
    ["sim", "--scenario", "{bomb}", "--quiet"],
    ["map", "{bomb}"],
    ["batch", "--scenario", str(EXEC / "scenario.yaml"), "--runs", "1", "--workers", "1", "--compare", "tick=0",
     "duration=inf"],
    ["batch", "--scenario", str(EXEC / "scenario.yaml"), "--runs", "1", "--workers", "1", "--compare",
     "robot.sonar_period=1e-300 s", "tick=1e-300 s"],
], ids=["scenario alias bomb", "map alias bomb", "tick=0 duration=inf", "periods of 1e-300 s"])
def test_the_hang_cases_end_at_once_in_a_real_process(tmp_path: Path, args: list[str]) -> None:
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(BOMB)
    argv = [a.replace("{bomb}", str(bomb)) for a in args]
    proc = subprocess.run([sys.executable, "-m", "missionctl", *argv], capture_output=True, text=True, timeout=60,
                          preexec_fn=lambda: subprocess_limits(2000), cwd=ROOT)
    assert proc.returncode == 1, proc.stderr
    assert ": error: " in proc.stderr and "Traceback" not in proc.stderr
