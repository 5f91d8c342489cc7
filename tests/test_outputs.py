"""Every file a command writes is checked before any work starts: a place it cannot write is a clear error (exit 1).

Each command below is also given an input that is bad or missing: the output's error coming first shows the
check ran before the command did anything with its input (no simulation, no compiling, no connecting).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from missionctl.cli import main

DATA = Path(__file__).parent / "data"

#: (option, the command with {out} where the output goes); every input here is missing
COMMANDS = [
    ("--log", ["sim", "--scenario", "no_such_scenario", "--log", "{out}"]),
    ("--plot", ["sim", "--scenario", "no_such_scenario", "--plot", "{out}"]),
    ("--trajectory", ["sim", "--scenario", "no_such_scenario", "--trajectory", "{out}"]),
    ("--output", ["compile", "no_such_mission.cdl", "-o", "{out}"]),
    ("--output", ["import", "no_such_overlay.ovl", "-o", "{out}"]),
    ("--fig7", ["plot", "no_such_log.jsonl", "--fig7", "{out}"]),
    ("--trajectory", ["plot", "no_such_log.jsonl", "--trajectory", "{out}"]),
    ("--plot", ["plan", "--map", "no_such_map.yaml", "--from", "home", "--to", "fax_room", "--plot", "{out}"]),
    ("--plot", ["map", "no_such_map.yaml", "--plot", "{out}"]),
    ("--log", ["run", "--robot", "nomad", "--port", "loop://", "--map", "no_such_map.yaml", "no_such.cdl",
               "--log", "{out}"]),
]


def places(tmp_path):
    """Unwritable places, by what is wrong, and what the error says (root writes anywhere, so no chmod here)."""
    (tmp_path / "a_file.txt").write_text("not a folder\n")
    return {
        "missing folder": (tmp_path / "nowhere" / "out.png", "no folder"),
        "inside a file": (tmp_path / "a_file.txt" / "out.png", "is not a folder"),
        "a name too long": (tmp_path / ("x" * 300 + ".png"), "File name too long"),
        "a pseudo file system": ("/proc/out.png", "cannot write there"),
    }


KINDS = ["missing folder", "inside a file", "a name too long", "a pseudo file system"]
CASES = [(option, command, kind) for option, command in COMMANDS for kind in KINDS
         if not (command[0] == "import" and kind == "missing folder")]  # import -o makes missing folders


@pytest.mark.parametrize("option, command, kind", CASES, ids=[f"{c[0]} {o}: {k}" for o, c, k in CASES])
def test_an_output_that_cannot_be_written_is_a_clear_error_before_any_work(tmp_path, option, command, kind):
    where, says = places(tmp_path)[kind]
    result = CliRunner().invoke(main, [a.replace("{out}", str(where)) for a in command])
    assert result.exit_code == 1, result.output
    first = result.output.splitlines()[0]
    assert first.startswith(f"error: {option} {where}: ") and says in first  # the output's, not the input's
    assert "Traceback" not in result.output and "internal error" not in result.output


def test_a_folder_given_for_a_file_is_a_clear_error(tmp_path):
    result = CliRunner().invoke(main, ["sim", "--scenario", "helpers", "--log", str(tmp_path)])
    assert result.exit_code == 1
    assert f"error: --log {tmp_path}: is a folder, not a file" in result.output


def test_checking_an_existing_output_leaves_it_as_it_was(tmp_path):
    log = tmp_path / "run.jsonl"
    log.write_text("an earlier run\n")
    result = CliRunner().invoke(main, ["sim", "--scenario", "no_such_scenario", "--log", str(log)])
    assert result.exit_code == 1 and "no scenario named 'no_such_scenario'" in result.output
    assert log.read_text() == "an earlier run\n"
    assert list(tmp_path.iterdir()) == [log]  # and nothing else left behind


def test_import_makes_the_missing_folders_of_its_output(tmp_path):
    out = tmp_path / "new" / "maps"
    result = CliRunner().invoke(main, ["import", str(DATA / "missionlab" / "lab.ovl"), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert [p.suffix for p in out.iterdir()] == [".yaml"]


IMAGES = [(option, command) for option, command in COMMANDS if option in ("--plot", "--trajectory", "--fig7")]


@pytest.mark.parametrize("option, command", IMAGES, ids=[f"{c[0]} {o}" for o, c in IMAGES])
@pytest.mark.parametrize("name, says", [("fig.xyz", "'.xyz' is not an image format: give one of"),
                                        ("fig", "no extension says the image's format")])
def test_an_image_in_a_format_matplotlib_cannot_write_is_refused_before_any_work(tmp_path, option, command,
                                                                                   name, says):
    where = tmp_path / name
    result = CliRunner().invoke(main, [a.replace("{out}", str(where)) for a in command])
    assert result.exit_code == 1, result.output
    first = result.output.splitlines()[0]
    assert first.startswith(f"error: {option} {where}: {says}") and ".png" in first and ".svg" in first


def test_a_device_is_written_as_a_file_is_and_a_full_one_is_said_to_be():
    ok = CliRunner().invoke(main, ["compile", "missions/fax_delivery.cdl", "-o", "/dev/null"])
    assert ok.exit_code == 0, ok.output
    full = CliRunner().invoke(main, ["compile", "missions/fax_delivery.cdl", "-o", "/dev/full"])
    assert full.exit_code == 1 and "error: cannot write /dev/full: No space left on device" in full.output
    for args in (["map", "office"], ["--help"]):  # the standard output on a full disk: the machine's, not a bug
        with open("/dev/full", "w") as stdout:
            shown = subprocess.run([sys.executable, "-m", "missionctl", *args], stdout=stdout,
                                   stderr=subprocess.PIPE, text=True, timeout=60)
        assert shown.returncode == 1 and shown.stderr == "missionctl: cannot write: No space left on device\n", \
            (args, shown.stderr)  # --help, click's own, was a traceback


@pytest.mark.parametrize("args, option, says", [
    (["sim", "--scenario", "no_helpers", "--speed", "nan"], "--speed", "'nan' is not a finite number"),
    (["sim", "--scenario", "no_helpers", "--speed", "inf"], "--speed", "'inf' is not a finite number"),
    (["nomad-sim", "--pty", "--delay", "nan"], "--delay", "'nan' is not a finite number"),
    (["nomad-sim", "--pty", "--zr-time", "nan"], "--zr-time", "'nan' is not a finite number"),
    (["why", "no_such_log.jsonl", "--at", "nan"], "--at", "'nan' is not a finite number"),
    (["sim", "--scenario", "no_helpers", "--seed", "-1"], "--seed", "-1 is not in the range 0<=x<=9223372036854775807"),
    (["batch", "--scenario", "fax_trials", "--seed", str(2**63)], "--seed", "is not in the range"),
])
def test_a_number_option_that_is_not_finite_or_not_a_seed_is_wrong_usage_before_any_work(args, option, says):
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2 and f"Invalid value for '{option}'" in result.output and says in result.output, \
        result.output
