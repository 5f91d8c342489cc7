"""cfgedit CDL missions -> missions of ours (`missionctl import FILE.cdl`): constructs, broken files, runs.

The cfgedit files here are small ones of our own (tests/data/missionlab/);
MissionLab's own three example missions are imported too when
$MISSIONLAB_EXAMPLES (by default the team's shared copy) is at hand.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest
import test_broken as broken_corpus
import yaml
from click.testing import CliRunner

from missionctl import syntax
from missionctl.app import prepare, simulate
from missionctl.cli import main
from missionctl.compiler import compile_file
from missionctl.diagnostics import BadInput
from missionctl.missionlab import cdl
from missionctl.missionlab.convert import import_file
from missionctl.report.record import as_record

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "missionlab"
EXAMPLES = Path(os.environ.get("MISSIONLAB_EXAMPLES", "/work/shared/missionlab/examples"))
needs_examples = pytest.mark.skipif(not (EXAMPLES / "sound_demo_motivated.cdl").is_file(),
                                    reason="MissionLab's examples are not here (set MISSIONLAB_EXAMPLES)")


def run_cli(*args: str):  # type: ignore[no-untyped-def]
    return CliRunner().invoke(main, list(args))


def imported(path: Path, out: Path) -> tuple[dict[str, str], list[str]]:
    """Import ``path`` into ``out``; the files written and the warnings as ``line: message``."""
    outputs, warnings = import_file(path, out)
    out.mkdir(parents=True, exist_ok=True)
    for o in outputs:
        (out / o.name).write_text(o.text)
    return {o.name: o.text for o in outputs}, [f"{d.span.line}: {d.message}" for d in warnings if d.span]


def errors(path: Path, out: Path) -> list[str]:
    with pytest.raises(BadInput) as e:
        import_file(path, out)
    return [f"{d.span.line}: {d.message}" if d.span else d.message for d in e.value.diagnostics]


def with_people(scenario: Path, people: list[dict], sounds: list[dict], **top: object) -> Path:
    """The scenario an import wrote, with people and their sounds added (and other top-level keys)."""
    data = yaml.safe_load(scenario.read_text())
    data.update(people=people, sounds=sounds, **top)
    out = scenario.with_name(f"{scenario.stem}_people.yaml")
    out.write_text(yaml.safe_dump(data))
    return out


def run(scenario: Path) -> tuple[dict, list[dict]]:
    """Simulate a scenario: its summary and the ``sample`` records of its event stream."""
    events: list[dict] = []
    summary = simulate(prepare(str(scenario)), listeners=[lambda e: events.append(as_record(e))])
    return summary, [e for e in events if e["type"] == "sample"]


# ------------------------------------------------------------------ a cfgedit mission of ours, run
def test_a_cfgedit_mission_and_its_command_file_import_as_a_scenario_and_a_mission_that_runs(tmp_path: Path) -> None:
    files, warnings = imported(DATA / "lab_fetch", tmp_path)
    assert sorted(files) == ["lab_fetchRobot1.cdl", "lab_fetchRobot1.yaml"]
    mission = files["lab_fetchRobot1.cdl"]
    assert 'import "missionlab.cdl";' in mission
    assert "motivation curiousity_level = 0.5;" in mission  # DetectSoundMotivated reads it
    for line in ["base_speed = 0.5 m/s;  // DRIVE_W_SPIN's base_vel (line 94)",
                 "max_speed = 0.4 m/s;  // DRIVE_W_SPIN's max_vel (line 93)",
                 "cautious_speed = 0.1 m/s;  // DRIVE_W_SPIN's cautious_vel (line 95)",
                 "state ToStore: GoTo(Goal_Location = (6.0 m, 6.5 m), move_to_location_gain = 1.0, "
                 "avoid_obstacle_gain = 0.5, avoid_obstacle_sphere = 0.5 m, avoid_obstacle_safety_margin = 0.33 m);"
                 "  // society[$AN_20 |ToStore|] (line 19)",
                 "state Look: LookFor(Objects = Purple);",
                 "terminal state Found: Terminate { on enter { outcome terminated; } }",
                 "Pause -> ToStore when Wait(Delay = 3.0 s);  // rules[$AN_24] |Trans5|",
                 "Listen -> Pause when MovedDistance(Desired_distance = 0.5 m);",
                 "ToStore -> Listen when DetectSoundMotivated(Volume_threshold = 3.0, Curiousity_threshold = 0.4);"]:
        assert line in mission, line
    assert "100: robot lab_fetchRobot1 (PIONEERAT) is simulated as a Nomad 200" in warnings
    assert run_cli("check", "--map", str(DATA / "lab.ovl"), str(tmp_path / "lab_fetchRobot1.cdl")).exit_code == 0

    scenario = with_people(tmp_path / "lab_fetchRobot1.yaml", [{"name": "clapper", "at": [4.0, 2.5]}],
                           [{"source": "clapper", "start": "2 s", "every": "1 s", "count": 300, "level": 4}],
                           duration="200 s")
    summary, rows = run(scenario)
    assert summary.outcome == "terminated"
    visits = [t["to"] for t in summary.transitions]
    assert visits == ["ToStore", "Listen", "Pause", "ToStore", "Look", "Approach", "Found"]
    assert summary.motivations_final["curiousity_level"] == pytest.approx(0.4)  # one clap attended, 0.5 - 0.1
    # it went on hearing the claps at the door, curious no longer (the clapper 1.3 m away, claps heard above 3)
    near = [s for s in rows if s["state"] == "ToStore" and s["t"] > 10
            and math.dist(s["pose"][:2], (4.0, 2.5)) < 2.0]
    assert near
    # MoveToward brought it to the purple object: Near's 0.6 m, from the centre to the object's nearest point
    end = rows[-1]["pose"]
    assert math.dist(end[:2], (9.0, 6.0)) - 0.3 < 0.6 + 0.05


def test_a_robot_drives_no_faster_than_its_drive_actuator_says(tmp_path: Path) -> None:
    imported(DATA / "lab_fetch", tmp_path)
    _, rows = run(tmp_path / "lab_fetchRobot1.yaml")
    poses = [(s["t"], s["pose"]) for s in rows]
    speeds = [math.dist(a[:2], b[:2]) / (tb - ta) for (ta, a), (tb, b) in zip(poses, poses[1:]) if tb > ta]
    assert max(speeds) <= 0.4 + 0.02  # DRIVE_W_SPIN's max_vel
    assert max(speeds) > 0.3  # and it did drive


def test_a_primitive_level_mission_becomes_an_assemblage_of_our_motor_schemas(tmp_path: Path) -> None:
    files, warnings = imported(DATA / "primitives.cdl", tmp_path)
    text = files["roamer.cdl"]
    assert "assemblage Roam_group {" in text
    assert "Noise(12) * 0.8;  // noise: NOISE (line 37)" in text
    assert "AvoidStaticObstacles(1.0 m, 0.4 m) * 1.0;  // avoid: AVOID_STATIC_OBSTACLES (line 43)" in text
    assert "MoveToFreeSpace(2.0 m) * 0.5;  // probe: MOVE_TO_FREE_SPACE (line 18)" in text  # via instAgent
    assert "start state Roam_group: Roam_group();" in text
    fsa = compile_file(tmp_path / "roamer.cdl")
    (state,) = fsa.states
    assert [s.name for s in state.behavior.schemas] == ["Noise", "AvoidStaticObstacles", "MoveToFreeSpace"]
    assert dict(fsa.settings).keys() == {"base_speed", "max_speed", "cautious_speed"}
    scenario = tmp_path / "roam.yaml"
    scenario.write_text(yaml.safe_dump({"name": "roam", "map": str(DATA / "lab.ovl"), "mission": "roamer.cdl",
                                        "seed": 3, "duration": "60 s", "robot": {"start": "Desk"}}))
    summary, rows = run(scenario)
    assert summary.outcome == "timeout"  # a wanderer wanders on
    poses = [s["pose"] for s in rows]
    assert max(math.dist(p[:2], poses[0][:2]) for p in poses) > 1.0


def test_a_file_with_several_robots_writes_one_mission_per_robot(tmp_path: Path) -> None:
    r = run_cli("import", str(DATA / "two_robots.cdl"))
    assert r.exit_code == 2 and "gives 2 files" in r.output and "-o DIRECTORY" in r.output
    r = run_cli("import", str(DATA / "two_robots.cdl"), "-o", str(tmp_path / "out"))
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["runnerRobot1.cdl", "waiterRobot2.cdl"]
    runner = compile_file(tmp_path / "out" / "runnerRobot1.cdl")
    waiter = compile_file(tmp_path / "out" / "waiterRobot2.cdl")
    assert [s.name for s in runner.states] == ["Start", "ToBench", "Done"] and runner.state("Done").terminal
    assert [s.name for s in waiter.states] == ["Start", "Idle"]
    from missionctl.language.printer import format_expr

    assert {k: format_expr(v) for k, v in waiter.settings} == {"max_speed": "0.2 m/s"}
    assert {k: format_expr(v) for k, v in runner.settings} == {"base_speed": "0.45 m/s", "max_speed": "0.5 m/s"}


def test_one_robot_prints_its_mission(tmp_path: Path) -> None:
    r = run_cli("import", str(DATA / "primitives.cdl"))
    assert r.exit_code == 0, r.output
    assert r.stdout.startswith("// roamer: imported by `missionctl import` from the cfgedit mission primitives.cdl")
    (tmp_path / "m.cdl").write_text(r.stdout)
    assert run_cli("check", str(tmp_path / "m.cdl")).exit_code == 0


# ---------------------------------------------------------------- every construct: used, warned or an error
def mission(states: str = "", rules: str = "", drive: str = "max_vel = {0.3}", top: str = "",
            arch: str = "bindArch AuRA.urban;", parts: str = "") -> str:
    """A cfgedit mission of one robot, its FSA's Start and one state $AN_2 (``states``), with ``rules``."""
    states = states or "society[$AN_2]|Go| = [ %Goal_Location = {2.5, 2.0}, GoTo ]"
    rules = rules or "rules[Start] = if [ Immediate ] goto $AN_2"
    return f"""{arch}
{top}
instBP $AN_1 from movement(
  v<0,0> = ,
  bound_to = base:DRIVE_W_SPIN(
    v = FSA(
      society[Start]<50,50>|Start| = [ Stop ]<10,10>,
      {states},
      {rules}),
    {drive}));
instBP $AN_9 from vehicle(bound_to = r1:PIONEERAT(r1:[ $AN_1{parts} ]));
NoName:[ [ $AN_9 ]<12,12>|Group of Robots| ]<10,10>
"""


CONSTRUCTS = [  # (construct, file text, "used: text in the mission" | "warning: words" | "error: words")
    ("bind_arch", mission(arch="bindArch AuRA;"), "used: state Go: GoTo(Goal_Location = (2.5 m, 2.0 m));"),
    ("bind_arch", mission(arch="bindArch UGV;"), "warning: bindArch UGV: missionctl's MissionLab agents"),
    ("define_arch", mission(top="defArch Mine;"), "error: defArch defines a library item"),
    ("define_macro", mission(top="defNamedValue Big ForDataType double = {10};"), "error: defNamedValue defines"),
    ("define_type", mission(top="defType [AuRA] Distances_5 DisplayAs SliderBar 0 5 |metres| = {1.0};"),
     "error: defType defines a library item"),
    ("define_op", mission(top="defOp [AuRA] binds movement Vector MyFSA FSAstyle (list double weights);"),
     "error: defOp defines a library item"),
    ("define_agent", mission(top="defAgent [AuRA] binds movement Vector MY_SCHEMA |moves| (double gain, "
                                 "const int n = {3});"), "error: defAgent defines a library item"),
    ("define_robot", mission(top="defRobot [AuRA] binds vehicle MyRobot (sensor s: ULTRASONICS, "
                                 "actuator a: DRIVE);"), "error: defRobot defines a library item"),
    ("define_bp", mission(top="defIBP [AuRA] Vector movement2 (double base_vel);"), "error: defIBP defines"),
    ("define_bp", mission(top="defRBP [AuRA] vehicle2 ();"), "error: defRBP defines a library item"),
    ("define_sensor", mission(top="defSensor [AuRA] binds sense_obstacles obs_array SONAR2 |sonar| (double r);"),
     "error: defSensor defines a library item"),
    ("inst_bp", mission(), "used: start state Start: Stop();"),
    ("inst_group", mission(top="instGroup $Go from [ %Goal_Location = {4.0, 1.0}, GoTo ];",
                           states="society[$AN_2]|Go| = $Go"), "used: state Go: GoTo(Goal_Location = (4.0 m, 1.0 m))"),
    ("inst_agent", mission(top="instAgent $N from noise:NOISE(persistence = {5});"),
     "warning: instAgent $N is not used by any robot"),
    ("inst_sensor", mission(top="instSensor $S from ULTRASONICS(max_sensor_range = {3.0});"),
     "warning: instSensor $S is not used by any robot"),
    ("inst_robot", mission(top="instRobot $R from MRV2(x = {1})"), "warning: instRobot $R is not used by any robot"),
    ("inst_op", mission(top="instOp $F from FSA(society[Start] = [ Stop ]);"), "warning: instOp $F is not used"),
    ("configuration", mission(), "used: mission r1 {"),
    ("ref", mission(states="society[$AN_2]|Go| = [ %Delay = {1}, Stop ]"),
     "error: Stop has no parameter %Delay"),
    ("group", mission(states="society[$AN_2]|Go| = [ Stop, Stop ]"), "error: a behavior of 2 agents has no"),
    ("link", mission(drive="max_vel = {0.3}, base_vel = {0.2}"), "used: base_speed = 0.2 m/s;"),
    ("link", mission(drive="max_vel = {0.3}, cautious_vel = {0.1}, cautious_mode = {false}"),
     "used: // DRIVE_W_SPIN's cautious_vel 0.1 m/s is off: cautious_mode is false"),
    ("initializer", mission(rules="rules[Start] = if [ %Delay = {4.5}, Wait ] goto $AN_2"),
     "used: Start -> Go when Wait(Delay = 4.5 s);"),
    ("initializer", mission(states="society[$AN_2]|Go| = [ %New_Location = {15.0, 12.0}, %New_Heading = {180},"
                                   " Localize ]"),
     "used: Localize(New_Location = (15.0 m, 12.0 m), New_Heading = 180 deg)"),
    ("pushed_up", mission(rules="rules[Start] = if [ %Delay = ^, Wait ] goto $AN_2"),
     "error: Wait's %Delay is pushed up"),
    ("pushed_up", mission(rules="rules[Start] = if [ %Delay = {^Time_30 %Delay}, Wait ] goto $AN_2"),
     "error: Wait's %Delay is pushed up"),
    ("pushed_up", mission(rules="rules[Start] = if [ %Delay = {@^Time_30 %Delay}, Wait ] goto $AN_2"),
     "error: Wait's %Delay is pushed up"),
    ("pushed_up", mission(rules="rules[Start] = if [ %Delay = {^Pair {& %a %b}}, Wait ] goto $AN_2"),
     "error: Wait's %Delay is pushed up"),
    ("links", mission(rules="rules[Start] = if [ %Delay = (a = {1}), Wait ] goto $AN_2"),
     "error: Wait's %Delay takes a value in {}"),
    ("rule", mission(rules="rules[Start] = if goto $AN_2"), "used: Start -> Go when Immediate;"),
    ("rule", mission(rules="rules[Start] = if [ ]<0,0>|Trans1| goto $AN_2"), "used: Start -> Go when Immediate;"),
    ("loc", mission(), "used: society[$AN_2 |Go|]"),
    ("line marker", '# 1 "lab.cdl"\n' + mission(), "warning: a C preprocessor line marker is not used"),
    ("parts", mission(top="instBP $C from pantilt(bound_to = camera:PANTILT(look_loc = FSA(society[Start] = "
                          "[ Stop ])));", parts=", $C"), "warning: the camera's FSA (PANTILT) only stops"),
]


@pytest.mark.parametrize("construct,text,outcome", CONSTRUCTS, ids=[f"{c}-{i}" for i, (c, _, _) in
                                                                     enumerate(CONSTRUCTS)])
def test_each_cfgedit_construct_is_used_warned_about_or_an_error(tmp_path: Path, construct: str, text: str,
                                                                 outcome: str) -> None:
    path = tmp_path / "m.cdl"
    path.write_text(text)
    kind, _, words = outcome.partition(": ")
    if kind == "error":
        found = errors(path, tmp_path / "out")
        assert any(words in e for e in found), found
        return
    files, warnings = imported(path, tmp_path / "out")
    if kind == "warning":
        assert any(words in w for w in warnings), warnings
    else:
        assert words in files["r1.cdl"], files["r1.cdl"]
    assert compile_file(tmp_path / "out" / "r1.cdl").name == "r1"  # and what it wrote compiles


def test_every_rule_of_the_cfgedit_grammar_is_covered_by_these_tests() -> None:
    """A rule added to grammar/cfgedit.lark needs a decision (used, warned, error) and a test here."""
    grammar = syntax._parser("cfgedit").rules
    rules = {str(r.alias or r.origin.name) for r in grammar if not str(r.origin.name).startswith("_")}
    structure = {"start", "statement", "agent", "item", "items", "parms", "value", "lhs", "widget", "value_list",
                 "arch", "parm_defs", "parm_def", "bp_def"}
    tested = {c for c, _, _ in CONSTRUCTS}
    assert rules - structure == tested - {"line marker", "parts"}


# ------------------------------------------------------------------ the library: MissionLab's agents, by name
AGENTS = {  # MissionLab's agent -> its parameters, as cfgedit writes them (AuRA.urban, MissionLab 7.0)
    "Stop": set(), "Immediate": set(), "FirstTime": set(), "Terminate": set(),
    "GoTo": {"Goal_Location", "move_to_location_gain", "wander_gain", "avoid_obstacle_gain",
             "avoid_obstacle_sphere", "avoid_obstacle_safety_margin"},
    "AtGoal": {"Goal_Location", "Goal_Tolerance"}, "Wait": {"Delay"}, "MovedDistance": {"Desired_distance"},
    "Localize": {"New_Location", "New_Heading"},
    "GoToSoundSource": {"avoid_obstacle_gain", "avoid_obstacle_sphere", "avoid_obstacle_safety_margin"},
    "DetectSound": {"Volume_threshold"}, "DetectSoundMotivated": {"Volume_threshold", "Curiousity_threshold"},
    "Wander": {"curious", "cautious"},
    "MoveTo": {"Objects", "move_to_object_gain", "avoid_obstacle_gain", "wander_gain", "avoid_obstacle_sphere",
               "avoid_obstacle_safety_margin"},
    "MoveToward": {"Objects", "move_to_object_gain", "avoid_obstacle_gain", "wander_gain",
                   "avoid_obstacle_sphere", "avoid_obstacle_safety_margin"},
    "MoveAway": {"Objects", "move_away_object_gain", "avoid_obstacle_gain", "wander_gain",
                 "avoid_obstacle_sphere", "avoid_obstacle_safety_margin"},
    "Detect": {"Objects"}, "NotDetected": {"Objects"}, "Near": {"Objects", "Distance"},
    "AwayFrom": {"Objects", "Distance"},
    "LookFor": {"Objects", "move_forward_gain", "avoid_obstacle_gain", "avoid_obstacle_sphere",
                "avoid_obstacle_safety_margin"},
}


def test_the_library_has_missionlabs_agents_by_their_names_and_parameters() -> None:
    lib = cdl.library()
    for name, params in AGENTS.items():
        assert name in lib, name
        assert set(lib[name].params) == params, name
    assert lib["DetectSoundMotivated"].motivations == ("curiousity_level",)
    assert lib["Goal_Location" in lib["GoTo"].params and "GoTo"].params["avoid_obstacle_sphere"] == "length"
    assert lib["Wait"].params["Delay"] == "duration" and lib["Localize"].params["New_Heading"] == "angle"
    assert lib["Near"].params["Objects"] == "class" and lib["AtGoal"].params["Goal_Location"] == "point"


def test_the_library_compiles_and_means_what_missionlab_meant(tmp_path: Path) -> None:
    """Each agent of missionlab.cdl used once, with MissionLab's own parameters, and what it lowers to."""
    path = tmp_path / "all.cdl"
    path.write_text("""import "missionlab.cdl";
motivation curiousity_level = 0.5;
mission All {
    start state S: Stop();
    state A: GoTo(Goal_Location = (4.5 m, 1.5 m), avoid_obstacle_gain = 0.5);
    state B: GoToSoundSource();
    state C: Localize(New_Location = (15 m, 12 m), New_Heading = 180 deg);
    state D: Wander();
    state E: MoveTo(Purple);
    state F: MoveToward(Objects = Purple);
    state G: MoveAway(Purple);
    state H: LookFor(Purple);
    terminal state T: Terminate;
    S -> A when Immediate or FirstTime;
    A -> B when DetectSoundMotivated;
    B -> C when MovedDistance(Desired_distance = 1.07 m) and DetectSound(4.71);
    C -> D when Wait(Delay = 19.81 s);
    D -> E when Detect(Purple);
    E -> F when Near(Purple, 0.5 m);
    F -> G when AwayFrom(Purple);
    G -> H when NotDetected(Purple);
    H -> T when AtGoal(Goal_Location = (1 m, 2 m), Goal_Tolerance = 0.3 m);
}
""")
    r = run_cli("check", "--map", str(DATA / "lab.ovl"), str(path))
    assert r.exit_code == 0 and "error" not in r.output, r.output
    fsa = compile_file(path)
    when = {t.source: t.cause for t in fsa.transitions}
    from missionctl.language.printer import format_action, format_expr

    conditions = {t.source: format_expr(t.condition) for t in fsa.transitions}
    assert conditions["S"] == "true or true"
    assert conditions["A"] == "sound_level > 3 and curiousity_level > 0.4"
    assert conditions["B"] == "moved_distance >= 1.07 m and sound_level > 4.71"
    assert conditions["C"] == "time_in_state >= 19.81 s"
    assert conditions["E"] == "object_distance(Purple) <= 0.5 m"
    assert conditions["F"] == "object_distance(Purple) > 0.9 m"
    assert conditions["H"] == "at_goal((1 m, 2 m), 0.3 m)"
    assert [format_action(a) for a in fsa.transitions[1].all_actions] == ["curiousity_level -= 0.1;"]
    assert when["A"] == "DetectSoundMotivated"
    schemas = {s.name: [(x.name, {k: format_expr(v) for k, v in x.args}, format_expr(x.weight))
                        for x in s.behavior.schemas] for s in fsa.states}
    assert schemas["A"] == [("MoveToGoal", {"goal": "<waypoint>"}, "1"),
                            ("AvoidStaticObstacles", {"sphere": "1.5 m", "safety_margin": "0.5 m"}, "0.5"),
                            ("Noise", {"persistence": "10"}, "0")]
    assert schemas["C"] == [("Stop", {}, "1"), ("SetPose", {"location": "(15 m, 12 m)", "heading": "180 deg"}, "1")]
    assert schemas["G"][0] == ("AvoidObjects", {"cls": '"Purple"', "sphere": "1 m", "safety_margin": "0.5 m"}, "1")
    assert fsa.state("A").behavior.planned_goal is not None  # GoTo is planned: the paper's hybrid architecture


# ---------------------------------------------------------------- broken cfgedit files: file:line:col, exit 1
BROKEN = sorted((DATA / "broken").glob("*.cdl"))


@pytest.mark.parametrize("path", BROKEN, ids=[p.stem for p in BROKEN])
def test_a_broken_cfgedit_mission_is_reported_where_it_is_wrong(path: Path, tmp_path: Path,
                                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    broken_corpus.assert_import_refused(path, tmp_path / "out", comment="//")


def test_the_broken_cfgedit_corpus_has_a_case_for_each_kind_of_mistake() -> None:
    assert len(BROKEN) >= 25
    hints = {p.stem: run_cli("import", str(p)).output for p in BROKEN if p.stem.startswith("unknown_")}
    assert "did you mean 'GoTo'?" in hints["unknown_behavior"]
    assert "did you mean 'AtGoal'?" in hints["unknown_trigger"]
    assert "did you mean 'Goal_Location'?" in hints["unknown_parameter"]
    assert "did you mean 'max_vel'?" in hints["unknown_drive_parameter"]


# ------------------------------------------------------------- MissionLab's own missions, when at hand
@needs_examples
@pytest.mark.parametrize("name,robot", [("sound_demo", "sound_demoRobot1"),
                                        ("sound_demo_motivated", "sound_demo_motivatedRobot1"),
                                        ("wander", "stimpy")])
def test_missionlabs_example_missions_import_to_missions_that_check_accepts(name: str, robot: str,
                                                                            tmp_path: Path) -> None:
    files, warnings = imported(EXAMPLES / f"{name}.cdl", tmp_path)
    assert list(files) == [f"{robot}.cdl"]
    r = run_cli("check", str(tmp_path / f"{robot}.cdl"))
    assert r.exit_code == 0 and "error" not in r.output, r.output
    text = files[f"{robot}.cdl"]
    if name == "wander":  # cfgedit 0.6: primitives, and a cautious DRIVE
        assert "Noise(12) * 1.0;" in text and "AvoidStaticObstacles(1.0 m, 0.5 m) * 1.0;" in text
        assert "cautious_speed = 0.05 m/s;" in text and "max_speed = 0.2 m/s;" in text
    else:
        assert "max_speed = 0.2 m/s;" in text and "base_speed = 1 m/s;" in text
        assert any("the camera's FSA (PANTILT) only stops" in w for w in warnings)
    if name == "sound_demo_motivated":
        assert "state State1: Localize(New_Location = (15.0 m, 12.0 m), New_Heading = 180.0 deg);" in text
        # two states cfgedit calls State5: each named after its anonymous name too
        assert "state State5_AN_677: GoTo(Goal_Location = (15.0 m, 12.0 m)" in text
        assert "state State5_AN_679: GoTo(Goal_Location = (17.0 m, 12.0 m)" in text
        assert "State5_AN_679 -> State8 when DetectSoundMotivated(Volume_threshold = 3.0, " \
               "Curiousity_threshold = 0.4);" in text


@needs_examples
def test_imported_sound_demo_motivated_turns_to_a_clapper_while_curious_then_habituates(tmp_path: Path) -> None:
    """Stoytchev's demo on its overlay (the command file's Empty.ovl), a person clapping beside its round."""
    for f in ("sound_demo_motivated", "sound_demo_motivated.cdl", "Empty.ovl"):
        (tmp_path / f).write_text((EXAMPLES / f).read_text())
    files, _ = imported(tmp_path / "sound_demo_motivated", tmp_path / "out")
    scenario = tmp_path / "out" / "sound_demo_motivatedRobot1.yaml"
    clapper = (9.1, 11.3)  # 1.6 m from StartPlace (10.1, 10.1), by the robot's way round
    scenario = with_people(scenario, [{"name": "clapper", "at": list(clapper)}],
                           [{"source": "clapper", "start": "2 s", "every": "1 s", "count": 300, "level": 4}],
                           duration="240 s", seed=1)
    summary, rows = run(scenario)
    visits = [(t["t"], t["to"]) for t in summary.transitions]
    # Localize tells the robot it stands at (15, 12) facing west; then round its triangle of GoTos
    assert [to for _, to in visits[:3]] == ["State1", "State2", "State5_AN_679"]
    attended = [t for t, to in visits if to == "State8"]
    assert len(attended) == 1  # curious: the first clap sends it to the sound; then habituated (0.5 - 0.1 = 0.4)
    assert summary.motivations_final["curiousity_level"] == pytest.approx(0.4)
    assert sum(1 for _, to in visits if to == "State5_AN_679") >= 4  # and round it goes, claps ignored
    listening = [s for s in rows if s["state"] == "State8"]
    x, y, heading = listening[-1]["pose"]
    bearing = math.atan2(clapper[1] - y, clapper[0] - x)
    assert abs(math.remainder(heading - bearing, 2 * math.pi)) < math.radians(25)  # it turned to the clapper
    later = [s for s in rows if s["t"] > attended[0] + 20 and s["state"] == "State5_AN_679"
             and math.dist(s["pose"][:2], clapper) < 2.0]
    assert later  # within earshot again, still clapped at: ignored
    assert summary.contacts == 0
