"""The FSA diagram's layout: every state drawn once, no boxes overlapping, edges joining their boxes."""

from __future__ import annotations

import re
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl.compiler import compile_file, compile_source
from missionctl.console.diagram import CHAR, layout

ROOT = Path(__file__).resolve().parents[1]


def check(fsa) -> dict:
    d = layout(fsa)
    nodes = {n["name"]: n for n in d["nodes"]}
    assert set(nodes) >= {s.name for s in fsa.states}
    assert len(nodes) == len(d["nodes"])
    boxes = list(nodes.values())
    for i, a in enumerate(boxes):  # no two boxes overlap
        assert 0 <= a["x"] and a["x"] + a["w"] <= d["width"] and 0 <= a["y"] and a["y"] + a["h"] <= d["height"]
        if not a["history"]:
            assert a["w"] >= max(len(a["name"]), len(a["label"])) * CHAR  # the text fits
        for b in boxes[i + 1:]:
            assert (a["x"] + a["w"] <= b["x"] or b["x"] + b["w"] <= a["x"]
                    or a["y"] + a["h"] <= b["y"] or b["y"] + b["h"] <= a["y"]), (a["name"], b["name"])
    assert nodes[fsa.start.name]["x"] == min(n["x"] for n in boxes)  # read from the start, left to right
    for e in d["edges"]:
        a, b = nodes[e["from"]], nodes[e["to"]]
        (x0, y0), (x1, y1) = [tuple(map(float, p)) for p in re.findall(r"(-?[\d.]+),(-?[\d.]+)", e["path"])][::3][:2]
        assert a["x"] - 0.1 <= x0 <= a["x"] + a["w"] + 0.1 and a["y"] - 0.1 <= y0 <= a["y"] + a["h"] + 0.1
        assert b["x"] - 0.1 <= x1 <= b["x"] + b["w"] + 0.1 and b["y"] - 0.1 <= y1 <= b["y"] + b["h"] + 0.1
    return d


def test_the_fax_mission_is_drawn_with_its_history_node_and_exceptions():
    fsa = compile_file(ROOT / "missions" / "fax_delivery.cdl")
    d = check(fsa)
    nodes = {n["name"]: n for n in d["nodes"]}
    assert nodes["previous"]["history"] and nodes["Home"]["terminal"]
    exceptions = [e for e in d["edges"] if e["kind"] == "exception"]
    assert [(e["from"], e["to"]) for e in exceptions] == [("AskForHelp", "GoToCorridor")]
    assert any("recover localize" in note for note in nodes["GoToFaxRoom"]["notes"])
    assert len([e for e in d["edges"] if e["kind"] == "transition"]) == len(fsa.transitions)


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 12).flatmap(lambda n: st.tuples(
    st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.integers(-1, n - 1)), max_size=3 * n))))
def test_generated_missions_are_laid_out_cleanly(shape):
    n, edges = shape
    lines = ["mission Generated {", "    start state S0;"] + [f"    state S{i};" for i in range(1, n)]
    for k, (a, b) in enumerate(edges):
        if b < 0:  # back to the previous state: from a state something enters
            a = a or 1
            lines.append(f"    S0 -> S{a} when time_in_state > {k + 100} s;")
        target = "previous" if b < 0 else f"S{b}"
        lines.append(f"    S{a} -> {target} when time_in_state > {k + 1} s;")
    check(compile_source("\n".join(lines + ["}"]) + "\n"))
