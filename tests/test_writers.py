"""Writers: the same FSA as text, missionctl-fsa/1 JSON, Graphviz dot and Mermaid."""

from __future__ import annotations

import json
import shutil
import subprocess

import pytest

from missionctl.compiler import compile_file
from missionctl.compiler.fsa import (
    FSA,
    Behavior,
    ExceptionRule,
    Motivation,
    Process,
    Reaction,
    Schema,
    State,
    Transition,
)
from missionctl.compiler.writers import FORMATS, to_dict, write
from missionctl.language import ast
from missionctl.resources import data_dir

ONE = ast.Number(1.0)


def hand_built() -> FSA:
    """A two-state FSA made without the compiler, with text that needs escaping."""
    stop = Behavior("Stop", "Stop()", (Schema("Stop", (), ONE),))
    go = Behavior("GoTo", "GoTo(home)", (Schema("MoveToGoal", (("goal", ast.Waypoint()),), ONE),),
                  planned_goal=ast.Name("home"))
    say = ast.Say(ast.String('He said "stop"; ok'))
    loud = ast.Binary(">", ast.Name("sound_level"), ast.Number(3.0))
    return FSA(
        name="Tiny", source="tiny.cdl",
        motivations=(Motivation("anger", 0.5),),
        processes=(Process("Calm", 10.0, (), (ast.Assign("anger", "-=", ast.Number(0.03)),)),),
        reactions=(Reaction("on sound_level > 3", loud, (say,)),),
        states=(State("Idle", stop, start=True, on_enter=(say,)), State("Go", go),
                State("Done", stop, terminal=True)),
        transitions=(Transition("Idle", "Go", ast.Call("button", (ast.Name("go"),)), (), "button(go)",
                                (("button", "go"),)),
                     Transition("Go", "Done", loud, (ast.Outcome("arrived"),), "sound_level > 3"),
                     Transition("Go", "previous", ast.Bool(True), (), "true")),
        exceptions=(ExceptionRule("Lost", ast.Call("no_progress", (ast.Number(30, "s"), ast.Number(0.2, "m"))),
                                  ("Go",), (ast.Strategy("localize"), ast.Strategy("replan"))),
                    ExceptionRule("Angry", ast.Binary(">=", ast.Name("anger"), ast.Number(0.75)), (),
                                  (ast.Strategy("state", "Done"),))),
        outcomes=("arrived",))


def test_json_is_missionctl_fsa_1() -> None:
    doc = json.loads(write(hand_built(), "json"))
    assert doc["format"] == "missionctl-fsa/1" and doc["mission"] == "Tiny"
    assert doc["motivations"] == {"anger": {"initial": 0.5, "range": [0.0, 1.0]}}
    assert doc["processes"][0] == {"name": "Calm", "every": 10.0, "during": [], "effects": ["anger -= 0.03;"]}
    idle = doc["states"][0]
    assert {k: idle[k] for k in ("name", "start", "terminal", "assemblage")} == {
        "name": "Idle", "start": True, "terminal": False, "assemblage": "Stop()"}
    assert doc["states"][1]["planned_goal"] == "home"
    assert doc["states"][1]["schemas"] == [{"name": "MoveToGoal", "args": {"goal": "<waypoint>"}, "weight": "1"}]
    assert {k: doc["transitions"][0][k] for k in ("from", "to", "when")} == {
        "from": "Idle", "to": "Go", "when": "button(go)"}
    assert doc["transitions"][0]["consumes"] == [["button", "go"]]
    assert doc["exceptions"][0]["strategies"] == [{"kind": "localize", "target": None},
                                                  {"kind": "replan", "target": None}]
    assert doc["exceptions"][1]["strategies"] == [{"kind": "state", "target": "Done"}]


def test_json_carries_planned_legs_when_given() -> None:
    doc = to_dict(hand_built(), {"Go": [(0.0, 0.0), (1.0, 2.0)]})
    assert doc["states"][1]["legs"] == [[0.0, 0.0], [1.0, 2.0]]
    assert "legs" not in doc["states"][0]


def test_dot_draws_states_transitions_and_exceptions() -> None:
    dot = write(hand_built(), "dot")
    assert dot.startswith('digraph "Tiny" {') and dot.rstrip().endswith("}")
    assert '__start -> "Idle";' in dot
    assert '"Done" [label="Done\\nStop()", peripheries=2];' in dot
    assert '"Idle" -> "Go" [label="button(go)"];' in dot
    assert '"Go" -> __previous' in dot
    assert '"Go" -> "Go" [label="Lost (1): no_progress(30 s, 0.2 m) / recover localize", style=dashed' in dot
    assert '"Go" -> "Go" [label="Lost (2): no_progress(30 s, 0.2 m) / replan", style=dashed' in dot
    assert dot.count('-> "Done" [label="Angry: anger >= 0.75"') == 2  # from each non-terminal state


def test_mermaid_is_a_state_diagram_with_escaped_labels() -> None:
    text = write(hand_built(), "mermaid")
    lines = text.splitlines()
    assert lines[0] == "stateDiagram-v2"
    assert "    [*] --> Idle" in lines and "    Done --> [*]" in lines
    assert "    Go --> Done : sound_level #gt; 3" in lines
    assert all(";" not in line.replace("#gt;", "").replace("#lt;", "").replace("#59;", "") for line in lines)


def test_text_is_tables_a_person_reads() -> None:
    text = write(hand_built(), "text")
    for word in ("mission Tiny", "motivations", "anger", "states", "Idle (start)", "Done (terminal)",
                 "planned goal: home", "transitions", "button(go)", "exceptions", "recover localize",
                 "reactions", "He said"):
        assert word in text, word


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed")
def test_dot_of_the_fax_mission_renders_with_graphviz() -> None:
    dot = write(compile_file(data_dir("missions") / "fax_delivery.cdl"), "dot")
    svg = subprocess.run(["dot", "-Tsvg"], input=dot, capture_output=True, text=True, timeout=60)
    assert svg.returncode == 0, svg.stderr
    assert "<svg" in svg.stdout and "AskForHelp" in svg.stdout


def test_every_format_writes_the_fax_mission() -> None:
    fsa = compile_file(data_dir("missions") / "fax_delivery.cdl")
    for fmt in FORMATS:
        out = write(fsa, fmt)
        assert out.endswith("\n") and "WaitInCorridor" in out
