"""A place or x,y[,heading_deg]: one reader (missionctl/poses.py) for every entry point that takes one."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from missionctl.cli import main
from missionctl.deliberative.loaders import load_map
from missionctl.poses import PoseError, parse_pose

EXEC = Path(__file__).parent / "data" / "exec"
TWO_ROOMS = EXEC / "two_rooms.yaml"
BAD = ["nan,1,0", "1e400,1,0"]
GOOD = ["home", "1.5,1.5,90"]


@pytest.fixture(scope="module")
def places() -> dict:
    return load_map(TWO_ROOMS).places


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e6, max_value=1e6),
       st.floats(allow_nan=False, allow_infinity=False, min_value=-1e6, max_value=1e6),
       st.floats(min_value=-3600, max_value=3600))
def test_finite_numbers_are_a_pose(x: float, y: float, heading: float) -> None:
    assert parse_pose(f"{x!r},{y!r},{heading!r}", None) == (x, y, math.radians(heading))
    assert parse_pose(f" {x!r} , {y!r} ", {}) == (x, y, 0.0)


@given(st.sampled_from(["nan", "inf", "-inf", "1e400", "-1e999"]), st.integers(0, 2))
def test_a_number_that_is_not_finite_is_refused_wherever_it_is(bad: str, where: int) -> None:
    parts = ["1", "2", "0"]
    parts[where] = bad
    with pytest.raises(PoseError, match="x, y and the heading must be finite numbers"):
        parse_pose(",".join(parts), None)


def test_a_place_gives_its_pose_and_a_near_name_a_hint(places: dict) -> None:
    assert parse_pose("home", places, "two_rooms") == (1.5, 1.5, 0.0)
    assert parse_pose(" east ", places, "two_rooms") == (10.0, 4.0, 0.0)
    with pytest.raises(PoseError) as e:
        parse_pose("hme", places, "two_rooms")
    assert e.value.message == "'hme' is not a place of map 'two_rooms' nor x,y[,heading_deg]"
    assert e.value.hint == "did you mean 'home'?"
    for text in ("1,2,3,4", "1", "", "one,two"):
        with pytest.raises(PoseError, match="nor x,y"):
            parse_pose(text, places, "two_rooms")
    with pytest.raises(PoseError, match=r"within -3600\.\.3600"):
        parse_pose("1,1,4000", places, "two_rooms")


# --- each entry point: the CLI's --start, a scenario's start, an operator's place -------------------------------

@pytest.fixture
def folder(tmp_path: Path) -> Path:
    for name in ("two_rooms.yaml", "go_east.cdl"):
        shutil.copy(EXEC / name, tmp_path / name)
    return tmp_path


def run_nomad(folder: Path, *args: str) -> tuple[int, str]:
    """``missionctl run`` on a robot port that does not exist: an error about the port means the rest was taken."""
    r = CliRunner().invoke(main, ["run", "--robot", "nomad", "--port", "/dev/no-such-robot", "--map",
                                  str(folder / "two_rooms.yaml"), *args, str(folder / "go_east.cdl")])
    return r.exit_code, r.output


@pytest.mark.parametrize("start", BAD)
def test_the_cli_start_refuses_a_number_that_is_not_finite(folder: Path, start: str) -> None:
    code, output = run_nomad(folder, "--start", start)
    assert code == 1 and f"--start: x, y and the heading must be finite numbers, got '{start}'" in output, output
    assert "port" not in output and "Traceback" not in output


@pytest.mark.parametrize("start", GOOD)
def test_the_cli_start_takes_a_place_or_x_y_heading(folder: Path, start: str) -> None:
    code, output = run_nomad(folder, "--start", start)
    assert code == 1 and "cannot open the robot's port" in output and "--start" not in output, output


def sim(folder: Path, start: str) -> tuple[int, str]:
    path = folder / "s.yaml"
    path.write_text(f"map: two_rooms.yaml\nmission: go_east.cdl\nduration: 1 s\nrobot:\n  start: {start}\n")
    r = CliRunner().invoke(main, ["sim", "--scenario", str(path), "--quiet", "--json"])
    return r.exit_code, r.output


@pytest.mark.parametrize("start", BAD)
def test_a_scenario_start_refuses_a_number_that_is_not_finite(folder: Path, start: str) -> None:
    code, output = sim(folder, start)
    assert code == 1 and f"s.yaml:5:10: error: robot start: x, y and the heading must be finite numbers, got " \
                          f"'{start}'" in output, output
    assert "Traceback" not in output


@pytest.mark.parametrize("start", GOOD)
def test_a_scenario_start_takes_a_place_or_x_y_heading(folder: Path, start: str) -> None:
    code, output = sim(folder, start)
    assert code == 0, output
    assert json.loads(output)["outcome"] == "timeout"


@pytest.mark.parametrize("place", BAD)
def test_an_operator_place_refuses_a_number_that_is_not_finite(folder: Path, place: str) -> None:
    (folder / "s.events").write_text(f"1 s request go from {place}\n")
    code, output = run_nomad(folder, "--events", str(folder / "s.events"))
    assert code == 1 and f"s.events:1:5: error: x, y and the heading must be finite numbers, got '{place}'" in output
    assert "port" not in output and "Traceback" not in output


@pytest.mark.parametrize("place", GOOD)
def test_an_operator_place_is_a_place_or_x_y_heading(folder: Path, place: str) -> None:
    (folder / "s.events").write_text(f"1 s request go from {place}\n")
    code, output = run_nomad(folder, "--events", str(folder / "s.events"))
    assert code == 1 and "cannot open the robot's port" in output and "s.events" not in output, output
