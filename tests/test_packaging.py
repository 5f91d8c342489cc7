"""A wheel carries the grammar, behavior library, missions, scenarios and maps, and works from anywhere.

The issue's check, as a user meets it: a non-editable install, run from
another directory, compiles the shipped missions and runs a shipped scenario.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow  # a wheel built and installed, and missionctl run from it


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    wheels = tmp_path_factory.mktemp("wheel")
    # with the project's build backend from the test extras: no isolated build environment made for it (3.3 s)
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w",
                            str(wheels), str(ROOT)], capture_output=True, text=True)
    if build.returncode != 0:
        pytest.fail(f"the wheel does not build: {build.stderr[-1500:]}")
    (wheel,) = wheels.glob("missionctl-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for data in ("grammar/mission.lark", "grammar/overlay.lark", "grammar/mlab_command.lark", "grammar/cfgedit.lark",
                 "behaviors/standard.cdl", "behaviors/missionlab.cdl",
                 "missions/fax_delivery.cdl", "missions/scenarios/no_helpers.yaml", "maps/office.yaml",
                 "maps/marc3f.yaml", "missions/scenarios/marc3f_no_helpers.yaml"):
        assert f"missionctl/_data/{data}" in names
    for page in ("index.html", "console.js", "console.css"):  # the console's page, served from the package
        assert f"missionctl/console/static/{page}" in names
    target = tmp_path_factory.mktemp("site")
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), str(wheel)],
                   check=True, capture_output=True)
    return target


def missionctl(installed: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(installed)}
    return subprocess.run([sys.executable, "-m", "missionctl", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=120)


def test_a_wheel_compiles_the_shipped_missions_from_another_directory(installed, tmp_path):
    data = installed / "missionctl" / "_data"
    for mission in sorted((data / "missions").glob("*.cdl")):
        out = missionctl(installed, tmp_path, "compile", str(mission), "--map", "office", "--format", "json")
        assert out.returncode == 0, out.stderr
        fsa = json.loads(out.stdout)
        assert fsa["format"] == "missionctl-fsa/1" and fsa["source"].startswith(str(data))


def test_a_wheel_runs_a_shipped_scenario_by_name(installed, tmp_path):
    out = missionctl(installed, tmp_path, "sim", "--scenario", "helpers", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["outcome"] == "delivered"
