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


def test_the_architecture_table_is_the_code_and_its_layers_are_the_import_contract():
    import re
    import tomllib

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| (\d+) \| (.+?) \| .* \|$", readme, re.M)
    layer_of = {name.strip("`/").removesuffix(".py"): int(n)
                for n, names in rows for name in re.findall(r"`[^`]+`", names)}
    package = ROOT / "missionctl"
    top = {p.stem for p in package.iterdir()
           if p.suffix == ".py" or (p / "__init__.py").exists()} - {"__init__", "__main__"}
    assert set(layer_of) == top  # every module is in the table, and the table names nothing else
    contract = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"][0]
    for n, layer in enumerate(contract["layers"], 1):
        names = re.split(r"\s*[|:]\s*", layer)
        assert {m: layer_of[m] for m in names} == {m: n for m in names}
    assert len(contract["layers"]) == max(layer_of.values())
