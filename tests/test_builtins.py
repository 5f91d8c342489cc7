"""The table of built-in names (compiler/builtins.py) is the one owner: every built-in the compiler accepts,
the executive evaluates, on a real simulated run.

The mission is made from the table, one state per built-in, so a built-in added
to the table and not to the executive (a percept its Context does not answer, a
motor schema it has no code for) stops this run short of its last state.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from missionctl.app import prepare, simulate
from missionctl.compiler import types as ty
from missionctl.compiler.builtins import BUILTINS, CLASS, ROOM, SAME, SYMBOL, TRIG, Builtin

EXEC = Path(__file__).parent / "data" / "exec"

#: an argument of each parameter type, on the two_rooms map
ARGUMENT = {ty.POINT: "east", ty.LENGTH: "1 m", ty.DURATION: "1 s", ty.NUMBER: "2", ty.ANGLE: "10 deg",
            ty.SPEED: "0.1 m/s", ty.BOOL: "true", SYMBOL: "go", ROOM: "east_room", CLASS: "Purple", SAME: "1",
            TRIG: "0.5"}


def use(b: Builtin) -> str:
    """``b`` written out with an argument for each of its parameters (as many as its variadic minimum)."""
    if b.params is None:
        return b.name
    return f"{b.name}({', '.join(ARGUMENT[p.type] for p in b.params)})"


def condition(b: Builtin) -> str:
    """A condition that evaluates ``b`` and always holds."""
    e = use(b)
    if b.result == ty.BOOL:
        return f"({e} or true)"
    if b.result == ty.POINT:
        return f"(distance_to({e}) >= 0 m or true)"
    return f"({e} == {e} or true)"


def mission() -> str:
    values = [b for b in BUILTINS.values() if b.kind != "schema"]
    schemas = [b for b in BUILTINS.values() if b.kind == "schema"]
    states = [f"V_{b.name}" for b in values] + [f"S_{b.name}" for b in schemas]
    lines = ["mission EveryBuiltin {"]
    for i, b in enumerate(values):
        lines.append(f"    {'start ' if i == 0 else ''}state V_{b.name}: Stop();")
    for b in schemas:
        lines.append(f"    state S_{b.name}: {use(b)};")
    lines.append("    terminal state Done: Stop() { on enter { outcome done; } }")
    for b, (here, there) in zip([*values, *schemas], zip(states, [*states[1:], "Done"])):
        when = condition(b) if b.kind != "schema" else "time_in_state >= 0.2 s"
        lines.append(f"    {here} -> {there} when {when};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def test_every_builtin_the_compiler_accepts_the_executive_evaluates(tmp_path: Path) -> None:
    (tmp_path / "every.cdl").write_text(mission())
    shutil.copy(EXEC / "two_rooms.yaml", tmp_path / "two_rooms.yaml")
    (tmp_path / "s.yaml").write_text("map: two_rooms.yaml\nmission: every.cdl\nduration: 60 s\nrobot: {start: home}\n"
                                     "events:\n  - {at: 0 s, request: go, from: east}\n")
    summary = simulate(prepare(str(tmp_path / "s.yaml")))
    assert summary.outcome == "done", summary  # through every state: each is left only for the next
