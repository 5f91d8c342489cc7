"""MissionLab command files -> scenarios (`missionctl import`): constructs, broken files, robots, runs.

The command files here are small ones of our own (tests/data/missionlab/);
MissionLab's own examples are read too when $MISSIONLAB_EXAMPLES (by default
the team's shared copy) is at hand.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import test_broken as broken_corpus
import yaml
from click.testing import CliRunner

from missionctl import syntax
from missionctl.app import prepare, simulate
from missionctl.cli import main
from missionctl.diagnostics import BadInput
from missionctl.missionlab.convert import import_file, kind_of
from missionctl.robots.sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "missionlab"
EXAMPLES = Path(os.environ.get("MISSIONLAB_EXAMPLES", "/work/shared/missionlab/examples"))
needs_examples = pytest.mark.skipif(not (EXAMPLES / "sound_demo").is_file(),
                                    reason="MissionLab's examples are not here (set MISSIONLAB_EXAMPLES)")


def run_import(*args: str):  # type: ignore[no-untyped-def]
    return CliRunner().invoke(main, ["import", *args])


def write_outputs(outputs, out: Path) -> None:  # type: ignore[no-untyped-def]
    out.mkdir(parents=True, exist_ok=True)
    for o in outputs:
        (out / o.name).write_text(o.text)


def command_file(tmp_path: Path, statements: str = "", steps: str = "",
                 robot: str = 'NEW-ROBOT r "mlab-robot"') -> Path:
    """A command file beside a copy of lab.ovl: one robot ``r`` in unit ``all``, then ``steps``."""
    (tmp_path / "lab.ovl").write_text((DATA / "lab.ovl").read_text())
    p = tmp_path / "cmd"
    p.write_text(f'MISSION NAME "t"\nOVERLAY "lab.ovl"\n{robot}\nUNIT <all> r\n{statements}\nCOMMAND LIST:\n'
                 f" 0. UNIT all START StartPlace\n{steps or ' 1. UNIT all MOVETO Bench'}\n")
    return p


def imported(path: Path, out: Path, mission: Path | None = None):  # type: ignore[no-untyped-def]
    outputs, warnings = import_file(path, out, mission)
    write_outputs(outputs, out)
    return {o.name: o.text for o in outputs}, [f"{d.span.line}: {d.message}" for d in warnings if d.span]


def errors(path: Path, out: Path, mission: Path | None = None) -> list[str]:
    with pytest.raises(BadInput) as e:
        import_file(path, out, mission)
    return [f"{d.span.line}: {d.message}" if d.span else d.message for d in e.value.diagnostics]


# ---------------------------------------------------------------- the lab run: a COMMAND LIST as a mission
def test_a_command_list_that_drives_the_robot_becomes_a_scenario_and_a_mission_that_run(tmp_path: Path) -> None:
    files, warnings = imported(DATA / "lab_run", tmp_path)
    assert set(files) == {"scout.yaml", "scout.cdl"}
    scenario = yaml.safe_load(files["scout.yaml"])
    assert scenario["map"] == os.path.relpath(DATA / "lab.ovl", tmp_path)  # the overlay itself is the map
    assert scenario["robot"] == {"start": "StartPlace"} and scenario["seed"] == 7  # START, SET SEED
    mission = files["scout.cdl"]
    assert "state Step1: GoTo(Bench, sphere = 0.5 m, safety_margin = 0.1 m, avoid_gain = 0.5, move_gain = 1.0, " \
           "noise_gain = 0.05);  // 1. UNIT team MOVETO Bench" in mission  # the NEW-ROBOT parameters
    assert "Step1 -> Step2 when AtGoal(Bench, 0.4 m);" in mission  # move_to_goal_success_radius
    assert "terminal state Step4: Stop() { on enter { outcome quit; } }  // 4. QUIT" in mission
    assert warnings == ["18: robot_type Nomad200 is simulated as a Nomad 200",
                        "23: display and debugging settings are not used (line 23): they are MissionLab console's"]
    summary = simulate(prepare(str(tmp_path / "scout.yaml")))
    assert summary.outcome == "quit"
    assert [t["to"] for t in summary.transitions] == ["Step1", "Step2", "Step3", "Step4"]


def test_a_file_with_several_robots_writes_one_scenario_and_mission_per_robot(tmp_path: Path) -> None:
    r = run_import(str(DATA / "two_robots"))
    assert r.exit_code == 2 and "gives 4 files" in r.output and "-o DIRECTORY" in r.output  # not on stdout
    r = run_import(str(DATA / "two_robots"), "-o", str(tmp_path / "out"))
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["blue.cdl", "blue.yaml", "red.cdl", "red.yaml"]
    red, blue = (load_scenario(str(tmp_path / "out" / f"{n}.yaml")) for n in ("red", "blue"))
    assert red.start[:2] == (2.5, 2.0) and blue.start[:2] == (4.5, 1.5)  # each its own START (via a subunit)
    assert "GoTo(Bench)" in (tmp_path / "out" / "red.cdl").read_text()
    assert "GoTo(Shelf)" in (tmp_path / "out" / "blue.cdl").read_text()


def test_a_robot_built_from_a_cfgedit_mission_that_is_not_at_hand_needs_a_mission(tmp_path: Path) -> None:
    assert errors(DATA / "built_robot", tmp_path) == [
        "4: robot 'built_robotRobot1' runs the cfgedit mission it was built from, and it is not beside the command "
        "file (looked for built_robot.cdl)"]
    r = run_import(str(DATA / "built_robot"), "--mission", str(DATA / "idle.cdl"), "-o", str(tmp_path / "s.yaml"))
    assert r.exit_code == 0, r.output
    assert "START's two numbers (MissionLab's offsets from the place) are not used" in r.output
    sc = load_scenario(str(tmp_path / "s.yaml"))
    assert sc.mission_path == (DATA / "idle.cdl").resolve() and sc.start[:2] == (2.5, 2.0)
    assert simulate(prepare(str(tmp_path / "s.yaml"))).outcome == "idle"


def test_one_scenario_prints_on_stdout_with_paths_from_the_current_directory(tmp_path: Path,
                                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(DATA)
    r = run_import("built_robot", "--mission", "idle.cdl")
    assert r.exit_code == 0, r.output
    data = yaml.safe_load(r.stdout)
    assert (data["map"], data["mission"]) == ("lab.ovl", "idle.cdl")


def test_mission_is_for_command_files_only(tmp_path: Path) -> None:
    r = run_import(str(DATA / "lab.ovl"), "--mission", str(DATA / "idle.cdl"))
    assert r.exit_code == 1 and "--mission is for command files" in r.output


# ---------------------------------------------------------------- every construct: used, warned or an error
CONSTRUCTS = [  # (where: statements | steps | robot, text, "used" | warning words | error words)
    ("statements", "SET SEED 42", "used: seed 42"),
    ("statements", "SET CYCLE-DURATION 0.05", "used: tick 0.05"),
    ("statements", 'SCENARIO "drill"', "warning: display and debugging settings are not used"),
    ("statements", "PRINT CONSOLE-DB", "warning: display and debugging settings are not used"),
    ("statements", "SET SHOW-TRAILS ON", "warning: display and debugging settings are not used"),
    ("statements", "SET ZOOM-FACTOR 50", "warning: display and debugging settings are not used"),
    ("statements", "SET MIN-OBSTACLE-RADIUS 0.2", "warning: MIN-OBSTACLE-RADIUS is not used"),
    ("statements", "LOAD-MAP campus", "warning: LOAD-MAP is not used"),
    ("statements", "HEIGHTMAP terrain 0 0 10 10", "warning: HEIGHTMAP is not used"),
    ("statements", "MISSION-AREA 30 30", "error: MISSION-AREA in a command file has no equivalent"),
    ("statements", "SP base 1 1", "error: SP is no longer read by MissionLab itself"),
    ("statements", "CREATE-OBSTACLES", "error: CREATE-OBSTACLES has no equivalent in a scenario"),
    ("statements", "OBSTACLE 5 5 0.5", "error: OBSTACLE has no equivalent in a scenario"),
    ("steps", " 1. UNIT all MOVETO Bench\n 2. UNIT all OCCUPY Shelf\n 3. UNIT all STOP\n 4. QUIT", "used: mission"),
    ("steps", " 1. UNIT all SWEEPTO Bench", "error: SWEEPTO has no equivalent"),
    ("steps", " 1. UNIT all FOLLOW Bench", "error: FOLLOW has no equivalent"),
    ("steps", " 1. UNIT all TELEOPERATE Bench", "error: TELEOPERATE has no equivalent"),
    ("steps", " 1. INJECTTRACK RED", "error: INJECTTRACK has no equivalent"),
    ("steps", " 1. UNIT all MOVETO Bench SPEED 0.3", "error: the SPEED clause of MOVETO has no equivalent"),
    ("steps", " 1. UNIT all MOVETO Bench TECHNIQUE TRAVELING", "error: the TECHNIQUE clause of MOVETO"),
    ("steps", " 1. UNIT all MOVETO Bench PHASE-LINE pl1 ACK done", "error: the PHASE-LINE clause of MOVETO"),
    ("steps", " 1. UNIT all MOVETO Bench ON-COMPLETION MSG arrived", "error: the ON-COMPLETION clause of MOVETO"),
    ("steps", " 1. UNIT all OCCUPY Bench UNTIL 12:00", "error: the UNTIL clause of OCCUPY"),
    ("steps", " 1. UNIT all MOVETO Bench LINE", "error: the LINE clause of MOVETO has no equivalent"),
    ("steps", " 1. SET SEED 3\n 2. UNIT all MOVETO Bench", "used: seed 3"),
    ("steps", " 1. UNIT all MOVETO Bench AND UNIT all STOP", "used: mission"),
    ("robot", 'NEW-ROBOT r "x" (robot_type = "MRV2")', "warning: robot_type MRV2 is simulated as a Nomad 200"),
    ("robot", 'NEW-ROBOT r "x" (run_type = "REAL")', "warning: run_type REAL: the scenario is a simulation"),
    ("robot", 'NEW-ROBOT r "x" (navigation_formation_gain = 0.5)', "error: robot parameter "
                                                                   "'navigation_formation_gain' = 0.5 has no"),
    ("robot", 'NEW-ROBOT r "x" (max_velocity = 0.3)', "used: max_speed = 0.3 m/s"),
    ("robot", 'NEW-ROBOT r "x" (base_velocity = 0.2)', "used: base_speed = 0.2 m/s"),
    ("robot", 'NEW-ROBOT r "x" (base_velocity = -1)', "error: robot parameter 'base_velocity' must be a speed"),
    ("robot", 'NEW-ROBOT r "x" "red" "robot-host" (timeout = 5)', "error: robot parameter 'timeout' has no"),
    ("robot", 'NEW-ROBOT r "x" (navigation_noise_persistence = 4)', "used: persistence = 4"),
]


@pytest.mark.parametrize("where,text,outcome", CONSTRUCTS, ids=[f"{w}:{t.split()[0]}" for w, t, _ in CONSTRUCTS])
def test_each_command_file_construct_is_used_warned_about_or_an_error(tmp_path: Path, where: str, text: str,
                                                                      outcome: str) -> None:
    path = command_file(tmp_path, **{where: text})
    kind, _, words = outcome.partition(": ")
    if kind == "error":
        found = errors(path, tmp_path / "out")
        assert any(words in e for e in found), found
        return
    files, warnings = imported(path, tmp_path / "out")
    if kind == "warning":
        assert any(words in w for w in warnings), warnings
    elif words.startswith("seed") or words.startswith("tick"):
        key, value = words.split()
        assert str(yaml.safe_load(files["r.yaml"])[key]).startswith(value)
    else:
        assert words.split(":")[0] in files["r.cdl"] if words != "mission" else load_scenario(
            str(tmp_path / "out" / "r.yaml")).mission_path.name == "r.cdl"


def test_every_rule_of_the_command_grammar_is_covered_by_these_tests() -> None:
    rules = {r.origin.name for r in syntax._parser("mlab_command").rules if not str(r.origin.name).startswith("_")}
    structure = {"start", "info_statement", "command", "step", "name", "boolean", "parameter", "setting", "clause",
                 "subunit"}
    tested = {"mission_name", "scenario", "overlay", "mission_area", "heightmap", "load_map", "starting_point",
              "new_robot", "unit", "set", "create_obstacles", "obstacle", "print", "start_command", "moveto",
              "teleoperate", "sweepto", "follow", "occupy", "stop", "quit", "inject_track"}
    assert rules - structure == tested


def test_a_file_of_no_known_kind_is_an_error(tmp_path: Path) -> None:
    p = tmp_path / "notes"
    p.write_text("-- a comment\nHello there\n")
    with pytest.raises(BadInput) as e:
        kind_of(p, p.read_text())
    assert "cannot tell what kind of MissionLab file notes is" in str(e.value)
    assert kind_of(DATA / "lab_run", (DATA / "lab_run").read_text()) == "command"
    assert kind_of(DATA / "lab.ovl", "") == "overlay"


# ---------------------------------------------------------------- broken command files: file:line:col, exit 1
BROKEN = sorted((DATA / "broken").glob("*.cmd"))


@pytest.mark.parametrize("path", BROKEN, ids=[p.stem for p in BROKEN])
def test_a_broken_command_file_is_reported_where_it_is_wrong(path: Path, tmp_path: Path,
                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    broken_corpus.assert_import_refused(path, tmp_path / "out", comment="--")


def test_the_broken_command_corpus_has_a_case_for_each_kind_of_mistake() -> None:
    assert len(BROKEN) >= 15


# ---------------------------------------------------------------- MissionLab's own command files, when at hand
@needs_examples
@pytest.mark.parametrize("name", ["sound_demo", "sound_demo_motivated"])
def test_missionlabs_sound_demos_import_as_scenarios_on_their_overlay(name: str, tmp_path: Path) -> None:
    files, warnings = imported(EXAMPLES / name, tmp_path / "cdl")  # the robot's mission is its cfgedit mission
    assert sorted(files) == [f"{name}Robot1.cdl", f"{name}Robot1.yaml"]
    assert load_scenario(str(tmp_path / "cdl" / f"{name}Robot1.yaml")).mission_path.name == f"{name}Robot1.cdl"
    assert any("the camera's FSA (PANTILT) only stops" in w for w in warnings)  # the CDL's warnings come along
    files, warnings = imported(EXAMPLES / name, tmp_path, mission=DATA / "idle.cdl")
    assert list(files) == [f"{name}Robot1.yaml"]
    assert "15: START's two numbers (MissionLab's offsets from the place) are not used: the robot starts on the " \
           "place" in warnings
    sc = load_scenario(str(tmp_path / f"{name}Robot1.yaml"))
    assert sc.map_path == (EXAMPLES / "Empty.ovl").resolve() and sc.start[:2] == (10.1, 10.1)  # ORIGIN 0.1 0.1


@needs_examples
def test_robot_lab1_drives_its_command_list_round_the_lab_at_its_own_crawl(tmp_path: Path) -> None:
    files, _ = imported(EXAMPLES / "robot-lab1", tmp_path / "out")
    mission = files["stimpy-the-robot.cdl"]
    assert "GoTo(NearDoor, sphere = 1.25 m, avoid_gain = 0.7, move_gain = 1.0, noise_gain = 0)" in mission
    assert "base_speed = 0.05 m/s;  // NEW-ROBOT base_velocity (line 29)" in mission
    assert "max_speed = 0.05 m/s;  // NEW-ROBOT max_velocity (line 30)" in mission
    summary = simulate(prepare(str(tmp_path / "out" / "stimpy-the-robot.yaml")))
    assert summary.outcome == "quit"
    steps = [(t["t"], t["to"]) for t in summary.transitions]
    assert [to for _, to in steps][:4] == ["Step1", "Step2", "Step3", "Step4"]
    # StartPlace -> NearDoor is 6.1 m: at 0.05 m/s it takes about two minutes, not the 14 s of 0.45 m/s
    assert 100 < steps[1][0] < 150
