"""`missionctl plan`: the text and JSON answers, the plot, and exit 1 with a message for bad ends."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from click.testing import CliRunner

from missionctl.cli import main
from missionctl.resources import data_dir

OFFICE = str(data_dir("maps") / "office.yaml")

CLOSED = """\
walls:
  - {points: [[0, 0], [6, 0], [6, 4], [0, 4], [0, 0]]}
  - {points: [[3, 0], [3, 1.5]]}
  - {points: [[3, 2.1], [3, 4]]}
places:
  desk: [1, 2]
  vault: [5, 2]
"""


def run(*args: str):  # type: ignore[no-untyped-def]
    return CliRunner().invoke(main, ["plan", *args])


def test_plan_prints_waypoints() -> None:
    r = run("--map", OFFICE, "--from", "home", "--to", "fax_room")
    assert r.exit_code == 0, r.output
    assert r.output.startswith("office: home -> fax_room: 26.60 m through")
    assert "24.750    8.200" in r.output


def test_plan_json_and_plot(tmp_path: Path) -> None:
    png = tmp_path / "plan.png"
    r = run("--map", OFFICE, "--from", "corridor_w", "--to", "12.5,2", "--json", "--plot", str(png))
    assert r.exit_code == 0, r.output
    data = json.loads(r.output)
    assert set(data) == {"waypoints", "length", "regions"}
    assert data["waypoints"][0] == [1.0, 5.0] and data["waypoints"][-1] == [12.5, 2.0]
    assert data["length"] >= 11.5 and data["regions"] >= 2
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000


def test_start_in_a_wall_exits_1_saying_where() -> None:
    r = run("--map", OFFICE, "--from", "0,5", "--to", "fax_room")
    assert r.exit_code == 1
    assert "error: start (0.00, 5.00) is inside a wall" in r.output
    assert "Traceback" not in r.output


def test_unreachable_goal_exits_1_saying_which(tmp_path: Path) -> None:
    m = tmp_path / "closed.yaml"
    m.write_text(CLOSED)
    r = run("--map", str(m), "--from", "desk", "--to", "vault")
    assert r.exit_code == 1
    assert "error: goal 'vault' (5.00, 2.00) is unreachable from start (1.00, 2.00)" in r.output
    assert "the way narrows to 0.60 m near (2.69, 1.80)" in r.output and "needs 0.66 m" in r.output


def test_unknown_place_and_bad_map_exit_1(tmp_path: Path) -> None:
    r = run("--map", OFFICE, "--from", "hme", "--to", "fax_room")
    assert r.exit_code == 1 and "did you mean 'home'?" in r.output
    bad = tmp_path / "bad.yaml"
    bad.write_text("walls:\n  - {points: [[0, 0], [1, 0]], thicknes: 0.1}\n")
    r = run("--map", str(bad), "--from", "0,0", "--to", "1,1")
    assert r.exit_code == 1
    assert f"{bad}:2:32: error: unknown key 'thicknes' in wall 1" in r.output
    assert "did you mean 'thickness'?" in r.output


def test_help_does_not_load_the_planner() -> None:
    code = "import sys, missionctl.cli; print(any(m in sys.modules for m in ('shapely', 'numpy', 'matplotlib')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
