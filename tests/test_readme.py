"""The README's language tour is a mission that compiles, with the office map, without warnings."""

from pathlib import Path

from missionctl.compiler import compile_file
from missionctl.deliberative.loaders import load_map

ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_tour_compiles_cleanly(tmp_path):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    tour = readme[readme.index("## The language in one screen"):].split("```")[1]
    (tmp_path / "tour.cdl").write_text(tour, encoding="utf-8")
    fsa = compile_file(tmp_path / "tour.cdl", floor_map=load_map(ROOT / "maps" / "office.yaml"))
    assert fsa.name == "Tour" and not fsa.warnings
    assert {s.name for s in fsa.states} == {"Idle", "Visit", "Listen", "Done"}
    assert fsa.state("Visit").behavior.planned_goal is not None
