"""`missionctl compile` and `missionctl check` as a user runs them."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from missionctl.cli import main
from missionctl.resources import data_dir

FAX = str(data_dir("missions") / "fax_delivery.cdl")
OFFICE = {
    "name": "office",
    "walls": [{"points": [[0, 0], [40, 0], [40, 12], [0, 12], [0, 0]], "thickness": 0.15},
              {"points": [[28, 7], [30.5, 7]]}, {"points": [[31.5, 7], [34, 7], [34, 12]]},
              {"points": [[28, 7], [28, 12]]}],
    "rooms": {"fax_room": {"polygon": [[28, 7], [34, 7], [34, 12], [28, 12]], "door": [[30.5, 7], [31.5, 7]]}},
    "places": {"home": [2, 6, 0], "fax_room": [31, 10], "office_12": [10, 10]},
}


def run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, list(args))
    assert "Traceback" not in result.output
    return result.exit_code, result.output


@pytest.fixture
def office(tmp_path: Path) -> str:
    path = tmp_path / "office.yaml"
    path.write_text(yaml.safe_dump(OFFICE), encoding="utf-8")
    return str(path)


def test_compile_fax_mission_as_json() -> None:
    code, out = run("compile", FAX, "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert doc["format"] == "missionctl-fsa/1" and doc["mission"] == "FaxDelivery"


def test_compile_writes_the_output_file(tmp_path: Path) -> None:
    target = tmp_path / "fax.dot"
    code, out = run("compile", FAX, "--format", "dot", "-o", str(target))
    assert code == 0 and out == ""
    assert target.read_text().startswith('digraph "FaxDelivery"')


def test_check_is_quiet_about_a_good_mission() -> None:
    code, out = run("check", FAX)
    assert code == 0 and "ok" in out and "warning" not in out


def test_warnings_are_shown_with_a_caret_and_exit_0(tmp_path: Path) -> None:
    path = tmp_path / "w.cdl"
    path.write_text("mission M {\n    start state A: Stop();\n    state Lonely: Stop();\n"
                    "    terminal state B;\n    A -> B when t > 1 s;\n}\n")
    code, out = run("check", str(path))
    assert code == 0
    assert f"{path}:3:11: warning: state 'Lonely' is unreachable" in out
    assert "    state Lonely: Stop();\n              ^^^^^^" in out


def test_errors_are_all_shown_with_a_count_and_exit_1(tmp_path: Path) -> None:
    path = tmp_path / "e.cdl"
    path.write_text("mission M {\n    start state A: Stop();\n    A -> Nowhere when bumpd;\n}\n")
    code, out = run("compile", str(path))
    assert code == 1
    assert f"{path}:3:10: error: unknown target state 'Nowhere'" in out
    assert f"{path}:3:23: error: unknown name 'bumpd'" in out and "did you mean 'bumped'?" in out
    assert "2 errors" in out


def test_a_missing_mission_file_is_a_clear_error(tmp_path: Path) -> None:
    code, out = run("check", str(tmp_path / "nope.cdl"))
    assert code == 1 and "no such mission file" in out


def test_lib_folders_are_searched_for_imports(tmp_path: Path) -> None:
    lib = tmp_path / "mylib"
    lib.mkdir()
    (lib / "spin.cdl").write_text("assemblage Spin { Noise(1); }\n")
    mission = tmp_path / "m" / "m.cdl"
    mission.parent.mkdir()
    mission.write_text('import "spin.cdl";\nmission M {\n    start state A: Spin();\n    terminal state B;\n'
                       "    A -> B when t > 1 s;\n}\n")
    assert run("check", str(mission))[0] == 1
    code, out = run("compile", str(mission), "--lib", str(lib), "--format", "json")
    assert code == 0 and json.loads(out)["states"][0]["schemas"][0]["name"] == "Noise"


def test_map_checks_place_names_with_did_you_mean(tmp_path: Path, office: str) -> None:
    path = tmp_path / "m.cdl"
    path.write_text('import "standard.cdl";\nmission M {\n    start state A: GoTo(fax_rom);\n'
                    "    terminal state B;\n    A -> B when AtGoal(door(fax_rooom));\n}\n")
    assert run("check", str(path))[0] == 0  # without a map, any name in a point's place is a place
    code, out = run("check", str(path), "--map", office)
    assert code == 1
    assert f"{path}:3:25: error: unknown place 'fax_rom'" in out and "did you mean 'fax_room'?" in out
    assert f"{path}:5:29: error: unknown room 'fax_rooom'" in out


def test_map_shows_the_legs_of_planned_states_from_where_the_robot_comes_from(office: str) -> None:
    code, out = run("compile", FAX, "--map", office, "--format", "json")
    assert code == 0
    states = {s["name"]: s for s in json.loads(out)["states"]}
    legs = states["GoToFaxRoom"]["legs"]
    assert legs[0] == [2.0, 6.0] and legs[-1] == [31.0, 10.0] and len(legs) > 2  # from home, the start
    corridor = states["GoToCorridor"]["legs"]
    assert corridor[0] == legs[-1]  # entered from AskForHelp, which the robot reached at the fax room
    assert states["GiveUp"]["legs"][0] == corridor[-1]  # ... and from the corridor it gives up
    assert "legs" not in states["DeliverFax"]  # the requester is known only at run time
    code, out = run("compile", FAX, "--map", office)
    assert code == 0 and "legs: (2.00, 6.00) -> " in out


def in_a_fresh_process(args: list[str], then: str, env: dict[str, str] | None = None) -> str:
    """Run ``missionctl ARGS`` in a new interpreter, then print ``then`` there: what it printed."""
    probe = ("import os, sys; from click.testing import CliRunner; from missionctl.cli import main; "
             f"r = CliRunner().invoke(main, {args!r}); assert r.exit_code == 0, r.output; print({then})")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60, env=env)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


@pytest.mark.parametrize("args, imported", [
    (["--help"], "[]"),
    (["check", FAX], "['lark', 'networkx']"),  # a check without a map plans nothing: no numpy, no shapely
])
def test_a_command_imports_only_the_heavy_modules_it_uses(args: list[str], imported: str) -> None:
    heavy = ("numpy", "shapely", "matplotlib", "lark", "rich", "starlette", "uvicorn", "networkx")
    assert in_a_fresh_process(args, f"sorted(m for m in {heavy!r} if m in sys.modules)") == imported


def test_a_planned_goal_the_map_cannot_reach_is_an_error_at_its_state(tmp_path: Path, office: str) -> None:
    path = tmp_path / "far.cdl"
    path.write_text('import "standard.cdl";\nmission M {\n    start state A: GoTo((100 m, 100 m));\n'
                    "    terminal state B;\n    A -> B when AtGoal((100 m, 100 m));\n}\n")
    code, out = run("compile", str(path), "--map", office)
    assert code == 1
    assert f"{path}:3:5: error: cannot plan state 'A' from 'home' on map 'office'" in out


@pytest.mark.parametrize("given, threads", [(None, 1), ("2", 2)])
def test_a_command_runs_numpys_blas_on_one_thread_unless_the_user_says(given: str | None, threads: int) -> None:
    # BLAS threads only spin on a run's small arrays: each process (and each batch worker) would start one per
    # core. The user's own OPENBLAS_NUM_THREADS is kept.
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    # numpy imported after the command, as a command that uses it would
    assert in_a_fresh_process(["check", FAX], "__import__('numpy') and len(os.listdir('/proc/self/task'))",
                              env) == str(threads)
