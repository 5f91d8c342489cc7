"""Import resolution: relative first, then the library path; cycles and missing files reported clearly."""

from __future__ import annotations

from pathlib import Path

import pytest

from missionctl.diagnostics import BadInput
from missionctl.language import ast
from missionctl.language.imports import load_program
from missionctl.resources import data_dir

MISSION = "mission M { start state A; }\n"


def write(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text, encoding="utf-8")


def errors(path: Path, libs: tuple[Path, ...] = ()) -> list[str]:
    with pytest.raises(BadInput) as e:
        load_program(path, libs)
    return [d.render() for d in e.value.diagnostics]


def names(module: ast.Module) -> list[str]:
    return [getattr(i, "name", "") for i in module.items]


def test_modules_come_in_dependency_order_each_once(tmp_path: Path) -> None:
    write(tmp_path, {
        "main.cdl": 'import "a.cdl";\nimport "b.cdl";\n' + MISSION,
        "a.cdl": 'import "b.cdl";\nmotivation from_a = 0.5;\n',
        "b.cdl": "motivation from_b = 0.5;\n",
    })
    program = load_program(tmp_path / "main.cdl")
    assert [Path(m.path).name for m in program.modules] == ["b.cdl", "a.cdl", "main.cdl"]
    assert program.main is program.modules[-1]
    assert set(program.sources) == {m.path for m in program.modules}


def test_relative_import_wins_over_library_path(tmp_path: Path) -> None:
    write(tmp_path, {
        "mission/main.cdl": 'import "shared.cdl";\n' + MISSION,
        "mission/shared.cdl": "motivation local = 0.5;\n",
        "lib/shared.cdl": "motivation from_lib = 0.5;\n",
        "lib/only_lib.cdl": "motivation only_lib = 0.5;\n",
    })
    program = load_program(tmp_path / "mission/main.cdl", libs=[tmp_path / "lib"])
    assert names(program.modules[0]) == ["local"]
    write(tmp_path, {"mission/main.cdl": 'import "only_lib.cdl";\n' + MISSION})
    assert names(load_program(tmp_path / "mission/main.cdl", libs=[tmp_path / "lib"]).modules[0]) == ["only_lib"]


def test_lib_folders_are_searched_in_order(tmp_path: Path) -> None:
    write(tmp_path, {
        "main.cdl": 'import "x.cdl";\n' + MISSION,
        "one/x.cdl": "motivation first = 0.5;\n",
        "two/x.cdl": "motivation second = 0.5;\n",
    })
    program = load_program(tmp_path / "main.cdl", libs=[tmp_path / "two", tmp_path / "one"])
    assert names(program.modules[0]) == ["second"]


def test_the_standard_library_is_on_the_path(tmp_path: Path) -> None:
    write(tmp_path, {"main.cdl": 'import "standard.cdl";\n' + MISSION})
    program = load_program(tmp_path / "main.cdl")
    assert Path(program.modules[0].path).resolve() == (data_dir("behaviors") / "standard.cdl").resolve()


def test_every_missing_import_is_reported_with_did_you_mean(tmp_path: Path) -> None:
    write(tmp_path, {
        "main.cdl": 'import "behaviours.cdl";\nimport "nothing_like_it.cdl";\n' + MISSION,
        "behaviors.cdl": "",
    })
    first, second = errors(tmp_path / "main.cdl")
    assert ":1:8: error: cannot find import 'behaviours.cdl'" in first and "did you mean 'behaviors.cdl'?" in first
    assert ":2:8: error: cannot find import 'nothing_like_it.cdl'" in second and "searched" in second


def test_a_cycle_names_its_chain_at_the_import_that_enters_it(tmp_path: Path) -> None:
    write(tmp_path, {
        "main.cdl": 'import "a.cdl";\n' + MISSION,
        "a.cdl": '\nimport "b.cdl";\n',
        "b.cdl": 'import "a.cdl";\n',
    })
    (message,) = errors(tmp_path / "main.cdl")
    assert message.startswith(f"{tmp_path / 'a.cdl'}:2:8: error: import cycle: ")
    assert message.splitlines()[0].endswith(f"{tmp_path / 'a.cdl'} -> {tmp_path / 'b.cdl'} -> {tmp_path / 'a.cdl'}")


def test_a_file_importing_itself_is_a_cycle(tmp_path: Path) -> None:
    write(tmp_path, {"main.cdl": 'import "main.cdl";\n' + MISSION})
    (message,) = errors(tmp_path / "main.cdl")
    assert ":1:8: error: import cycle:" in message


def test_a_mission_in_an_imported_file_is_an_error_at_the_import(tmp_path: Path) -> None:
    write(tmp_path, {"main.cdl": 'import "other.cdl";\n' + MISSION, "other.cdl": "mission Other { }\n"})
    (message,) = errors(tmp_path / "main.cdl")
    assert message.startswith(f"{tmp_path / 'main.cdl'}:1:8: error: imported file ")
    assert "declares mission 'Other'" in message


def test_syntax_errors_in_imported_files_point_into_them(tmp_path: Path) -> None:
    write(tmp_path, {"main.cdl": 'import "bad.cdl";\n' + MISSION, "bad.cdl": "motivation x = ;\n"})
    (message,) = errors(tmp_path / "main.cdl")
    assert message.startswith(f"{tmp_path / 'bad.cdl'}:1:16: error: expected an expression")


def test_unreadable_files_say_why(tmp_path: Path) -> None:
    assert errors(tmp_path / "absent.cdl") == [f"error: cannot read '{tmp_path / 'absent.cdl'}': no such file"]
    assert "it is a folder" in errors(tmp_path)[0]
    (tmp_path / "latin1.cdl").write_bytes(b"motivation x = 0.5;\n// caf\xe9\n")
    assert errors(tmp_path / "latin1.cdl")[0].startswith(f"{tmp_path / 'latin1.cdl'}:2:7: error: ")
    assert "not UTF-8" in errors(tmp_path / "latin1.cdl")[0]


def test_a_byte_order_mark_is_not_an_error(tmp_path: Path) -> None:
    (tmp_path / "bom.cdl").write_bytes("\ufeffmotivation x = 0.5;\n".encode())
    assert names(load_program(tmp_path / "bom.cdl").main) == ["x"]
