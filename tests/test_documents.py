"""The one reader of map and scenario files: safe YAML with positions, and overrides set into its documents.

Every refusal is a BadInput at file:line:col with the source line and a
caret; the hostile inputs (alias bombs, huge values) are refused at once,
under a time and a memory limit that fail the test, not the suite.
"""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import pytest
from limits import memory_limit, time_limit

from missionctl.diagnostics import BadInput
from missionctl.yamldoc import MAX_BYTES, MAX_DEPTH, MAX_TEXT, OVERRIDE, read, read_file


def refusal(text: str, path: str = "f.yaml") -> str:
    with pytest.raises(BadInput) as e:
        read(text, path)
    (d,) = e.value.diagnostics
    return d.render()


def test_values_keep_where_they_were_written() -> None:
    doc = read("name: x\nwalls:\n  - {points: [[0, 0], [1, 0]]}\n", "m.yaml")
    assert doc.data == {"name": "x", "walls": [{"points": [[0, 0], [1, 0]]}]}
    assert str(doc.span(("walls", 0, "points", 1))) == "m.yaml:3:23"
    assert str(doc.span(("walls", 0, "points"), key=True)) == "m.yaml:3:6"
    assert str(doc.span(("walls", 0, "thickness"))) == "m.yaml:3:5"  # not written: its mapping


def test_yaml_1_1_quirks_are_read_as_people_mean_them() -> None:
    doc = read("clock: 9:00\nbig: 1e3\nsmall: 2.5E-2\nquoted: '1e3'\nyes: on\n", "s.yaml")
    assert doc.data == {"clock": "9:00", "big": 1000.0, "small": 0.025, "quoted": "1e3", "yes": True}


@pytest.mark.parametrize("text, message, where", [
    ("a: &x [1, 2]\nb: *x\n", "anchors (&x) are not read here", "1:4"),
    ("a: *x\n", "aliases (*x) are not read here", "1:4"),
    ("base: {a: 1}\nb:\n  <<: {a: 2}\n", "merge keys (<<) are not read here", "3:3"),
    ("a: 1\nb: 2\na: 3\n", "the key 'a' is given twice (first at line 1)", "3:1"),
    ("a: !!python/object/apply:os.system [ls]\n", "the tag !!python/object/apply:os.system is not read here", "1:4"),
    ("a: !custom 1\n", "the tag !custom is not read here", "1:4"),
    ("a: .nan\n", "'.nan' is not a finite number", "1:4"),
    ("a: [1, -.inf]\n", "'-.inf' is not a finite number", "1:8"),
    ("a: 1e400\n", "'1e400' is not a finite number", "1:4"),
    ("a: " + "9" * 400 + "\n", "a number of 400 digits", "1:4"),
    ("a: " + "9" * 25 + "\n", "too large a whole number", "1:4"),
    ("a: 1\n---\nb: 2\n", "holds one YAML document", "2:1"),
    ("? [1, 2]\n: x\n", "a key must be a name", "1:3"),
])
def test_what_the_reader_refuses_is_said_where_it_is(text: str, message: str, where: str) -> None:
    rendered = refusal(text)
    assert f"f.yaml:{where}: error: " in rendered and message in rendered, rendered
    assert "^" in rendered


def test_an_alias_bomb_is_refused_at_its_first_anchor_in_bounded_time_and_memory() -> None:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    tracemalloc.start()
    try:
        with time_limit(5), memory_limit(500):
            rendered = refusal("\n".join(lines) + "\n")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert "f.yaml:1:5: error: anchors (&a0) are not read here" in rendered
    assert peak < 5 * 2**20


def test_a_recursive_alias_is_refused() -> None:
    assert "anchors (&a) are not read here" in refusal("a: &a [*a, *a]\n")


def test_a_long_value_is_refused_quickly_without_the_memory_it_would_take(tmp_path: Path) -> None:
    path = tmp_path / "m.yaml"
    path.write_text("name: " + "x" * (MAX_TEXT + 1) + "\n")
    with time_limit(5), memory_limit(300):
        with pytest.raises(BadInput, match=f"a value of {MAX_TEXT + 1} characters"):
            read_file(path, "map")
    path.write_text("name: '" + "x" * (10 * 2**20) + "'\n")  # 10 MB
    tracemalloc.start()
    try:
        with time_limit(5), memory_limit(300):
            with pytest.raises(BadInput, match="more than any map needs"):
                read_file(path, "map")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**20  # refused by its size, unread
    assert MAX_BYTES < 10 * 2**20


def test_nesting_is_limited() -> None:
    assert f"nested more than {MAX_DEPTH} levels deep" in refusal("a: " + "[" * 200 + "]" * 200 + "\n")


def test_cr_only_line_endings_put_the_caret_on_the_right_line() -> None:
    text = "name: x\rwalls:\r  - {points: [[0, 0], [1, 0]], thikness: 1}\rplaces: {a: [1, 2]}\r"
    doc = read(text, "m.yaml")
    assert str(doc.span(("walls", 0, "points"))) == "m.yaml:3:14"
    d = doc.diagnostic("here", ("walls", 0, "points"))
    lines = d.render().splitlines()
    assert lines[1] == "      - {points: [[0, 0], [1, 0]], thikness: 1}"
    assert lines[2] == "    " + " " * 13 + "^" * 16
    rendered = refusal("a: 1\rb: [2\r")
    assert "f.yaml:2:6" in rendered  # after the last character, where YAML found the list unclosed


def test_windows_line_endings_read_as_lines() -> None:
    doc = read("a: 1\r\nb: [2, 3]\r\n", "w.yaml")
    assert doc.data == {"a": 1, "b": [2, 3]} and str(doc.span(("b", 1))) == "w.yaml:2:8"


def test_an_unreadable_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(BadInput, match="cannot read map file .*No such file"):
        read_file(tmp_path / "missing.yaml", "map")
    (tmp_path / "latin1.yaml").write_bytes(b"name: caf\xe9\n")
    with pytest.raises(BadInput) as e:  # not UTF-8: where its first bad byte is
        read_file(tmp_path / "latin1.yaml", "map")
    assert str(e.value).startswith(f"{tmp_path / 'latin1.yaml'}:1:10: error: the map file is not UTF-8 text")
    with pytest.raises(BadInput, match="cannot read map file"):
        read_file(tmp_path / ("x" * 300 + ".yaml"), "map")


# -- overrides --------------------------------------------------------------------------------------------------


def overridden(overrides: str, text: str = "name: s\nrobot: {start: home}\n") -> dict:
    doc = read(text, "s.yaml")
    doc.override(overrides)
    return doc


def test_overrides_are_values_as_the_file_writes_them() -> None:
    doc = overridden("duration=10 min,robot.start=[1, 2, 90],localization=map")
    assert doc.data == {"name": "s", "robot": {"start": [1, 2, 90]}, "duration": "10 min", "localization": "map"}
    assert str(doc.span(("robot", "start", 1))) == f"{OVERRIDE}:1:33"
    assert str(doc.span(("duration",))) == f"{OVERRIDE}:1:10"
    assert str(doc.span(("name",))) == "s.yaml:1:7"  # the file's values keep their places


def test_an_override_makes_the_mappings_it_needs() -> None:
    doc = overridden("robot.odometry.drift_deg_per_m=0.1")
    assert doc.data["robot"] == {"start": "home", "odometry": {"drift_deg_per_m": 0.1}}
    assert doc.span(("robot", "odometry"), key=True).path == OVERRIDE


def test_an_override_of_a_list_item_counts_from_one() -> None:
    doc = overridden("people.2.speed=2 m/s", "people:\n  - {name: a}\n  - {name: b}\n")
    assert doc.data["people"][1] == {"name": "b", "speed": "2 m/s"}


@pytest.mark.parametrize("overrides, message, col", [
    ("duration", "cannot override 'duration': expected KEY=VALUE", 1),
    ("=5", "cannot override '=5': expected KEY=VALUE", 1),
    ("seed=1,tick=", "expected a value after the '='", 13),
    ("duration=1 s,seed=2,duration=2 s", "cannot override 'duration': it is given twice", 21),
    ("robot.start.x=1", "robot.start is 'home', not a mapping: set it whole, as robot.start=VALUE", 1),
    ("people.0.speed=1", "people.0 is not in the scenario (items count from 1)", 1),
    ("duration=[1", "not valid YAML", 12),
    ("duration=&a 1", "anchors (&a) are not read here", 10),
    ("duration=.nan", "'.nan' is not a finite number", 10),
    ("people.3.speed=1", "people.3 is not in the scenario", 1),
])
def test_bad_overrides_point_into_the_override(overrides: str, message: str, col: int) -> None:
    with pytest.raises(BadInput) as e:
        overridden(overrides)
    (d,) = e.value.diagnostics
    rendered = d.render()
    assert rendered.startswith(f"{OVERRIDE}:1:{col}: error: ") and message in rendered, rendered
    assert rendered.splitlines()[1] == f"    {overrides}"


@pytest.mark.parametrize("value, shown", [(True, "true"), (False, "false"), (None, "null"), ([], "an empty list"),
                                          ({}, "an empty mapping"), ("x", "'x'")])
def test_a_value_is_described_as_the_file_writes_it(value, shown) -> None:
    from missionctl.yamldoc import describe

    assert describe(value) == shown  # "got True" was Python's spelling, not YAML's
