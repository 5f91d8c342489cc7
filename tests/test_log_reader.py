"""A damaged log is bad input: `plot`, `why` and `diff` refuse the line at `file:line:col`, never a traceback.

The logs are a real run's (`sim --scenario no_helpers`, made once for the module) with one line changed,
as a person editing a log by hand, a disk or a copy would change it.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import TypeAdapter

from missionctl.cli import main
from missionctl.diagnostics import BadInput
from missionctl.report.log import NEEDS, read_log

RUNNER = CliRunner()
DOC = Path(__file__).parent.parent / "docs" / "formats.md"


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> tuple[Path, list[str]]:
    """The log of a real run, and its lines."""
    log = tmp_path_factory.mktemp("run") / "base.jsonl"
    result = RUNNER.invoke(main, ["sim", "--scenario", "no_helpers", "--quiet", "--log", str(log)])
    assert result.exit_code == 0, result.output
    return log, log.read_text(encoding="utf-8").splitlines()


def tools(log: Path, base: Path, out: Path, at: float = 1000.0,
          figures: tuple[str, ...] = ("--fig7", "--trajectory")) -> list[list[str]]:
    """plot, why and diff of ``log``: each command that reads a log, with what it draws or explains."""
    return [["plot", str(log), *(x for f in figures for x in (f, str(out / f"{f[2:]}.png")))],
            ["why", str(log), "--at", str(at)], ["diff", str(base), str(log)]]


def first(lines: list[str], kind: str) -> int:
    """The index of the first line of type ``kind``."""
    return next(i for i, line in enumerate(lines) if json.loads(line)["type"] == kind)


def changed(lines: list[str], kind: str, change: Any) -> tuple[list[str], int]:
    """The lines with the first ``kind`` line's record changed by ``change`` (in place); its line number."""
    i = first(lines, kind)
    r = json.loads(lines[i])
    change(r)
    return [*lines[:i], json.dumps(r), *lines[i + 1:]], i + 1


def drop(key: str) -> Any:
    return lambda r: r.pop(key)


def put(key: str, value: Any) -> Any:
    return lambda r: r.__setitem__(key, value)


# the tester's cases (each was an internal error, exit 70), and their kin
CASES = {
    "sample without pose": ("sample", drop("pose"), 'a sample needs "pose": [x, y, heading]'),
    "pose a string": ("sample", put("pose", "x"), 'a sample\'s "pose" must be [x, y, heading]'),
    "pose of two numbers": ("sample", put("pose", [1.0, 2.0]), 'a sample\'s "pose" must be [x, y, heading]'),
    "a motivation missing from a sample": ("sample", lambda r: r["motivations"].pop("frustration"),
                                           'a sample needs a value of each of the run\'s motivations (line 1\'s): '
                                           "frustration"),
    "a motivation that is no number": ("sample", lambda r: r["motivations"].__setitem__("anger", "high"),
                                       '"motivations" must be {"name": number, ...}'),
    "transition without to": ("transition", drop("to"), 'a transition needs "to": a string'),
    "write before null": ("write", put("before", None), 'a write\'s "before" must be a number'),
    "write by a list": ("write", put("by", ["x"]), 'a write\'s "by" must be a string'),
    "plan of 3-d points": ("plan", put("waypoints", [[1, 2, 3]]), 'a plan\'s "waypoints" must be [[x, y], ...]'),
    "trigger values a list": ("trigger", put("values", [1]), 'a trigger\'s "values" must be an object'),
    "start ranges of one number": ("start", lambda r: r["ranges"].__setitem__("anger", [0]),
                                   'a start\'s "ranges" must be {"name": [lo, hi], ...}'),
    "start people without route": ("start", lambda r: r["people"][0].pop("route"),
                                   'a start\'s "people" must be [{"name": "...", "route": [[x, y], ...]}, ...]'),
    "t a string": ("say", put("t", "soon"), 'not a log line: expected an object with "t" (a number) and "type"'),
    "a second start": ("say", put("type", "start"),
                       "a start line after the first: the start is the run's header, the log's first line"),
}


@pytest.mark.parametrize("case", CASES)
def test_a_damaged_line_is_refused_at_its_line_with_what_was_expected(run, tmp_path, case):
    base, lines = run
    kind, change, message = CASES[case]
    mutant, n = changed(lines, kind, change)
    log = tmp_path / "damaged.jsonl"
    log.write_text("\n".join(mutant) + "\n", encoding="utf-8")
    for args in tools(log, base, tmp_path):
        result = RUNNER.invoke(main, args)
        assert result.exit_code == 1, (args, result.output)
        assert re.search(rf"^{re.escape(str(log))}:{n}:\d+: error: ", result.output, re.M), result.output
        assert message in result.output, result.output
        assert "internal error" not in result.output


def test_the_caret_is_under_the_value_that_is_wrong_or_the_type_that_needs_the_key(run, tmp_path):
    _, lines = run
    for change, under in ((put("pose", "x"), '"x"'), (drop("pose"), '"sample"')):
        mutant, n = changed(lines, "sample", change)
        log = tmp_path / "damaged.jsonl"
        log.write_text("\n".join(mutant) + "\n", encoding="utf-8")
        with pytest.raises(BadInput) as e:
            read_log(log)
        (d,) = e.value.diagnostics
        assert d.span.line == n and mutant[n - 1][d.span.col - 1:].startswith(under)


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity", "1e400", "1" * 5000],
                         ids=["NaN", "Infinity", "-Infinity", "1e400", "5000 digits"])
def test_a_number_json_does_not_have_is_refused_where_it_is(run, tmp_path, token):
    base, lines = run
    i = first(lines, "sample")
    line = lines[i].replace('"t":', f'"t":{token},"was":', 1)
    log = tmp_path / "damaged.jsonl"
    log.write_text("\n".join([*lines[:i], line, *lines[i + 1:]]) + "\n", encoding="utf-8")
    for args in tools(log, base, tmp_path):
        result = RUNNER.invoke(main, args)
        assert result.exit_code == 1 and f"{log}:{i + 1}:6: error: not a log line" in result.output, result.output


def test_a_file_that_is_not_utf8_is_refused_at_its_line(run, tmp_path):
    base, lines = run
    i = first(lines, "say")
    data = "\n".join(lines).encode()
    at = data.index(lines[i].encode()) + 5
    log = tmp_path / "latin1.jsonl"
    log.write_bytes(data[:at] + b"\xe9" + data[at:] + b"\n")
    for args in tools(log, base, tmp_path):
        result = RUNNER.invoke(main, args)
        assert result.exit_code == 1, result.output
        assert f"{log}:{i + 1}:6: error: the log is not UTF-8 text (byte 0xe9)" in result.output, result.output


def test_extra_keys_and_new_kinds_of_line_are_read_as_they_are(run, tmp_path):
    """Forward compatibility: a later missionctl may add keys and events; these tools read what they know."""
    base, lines = run
    mutant, _ = changed(lines, "sample", put("battery", {"volts": 24.1}))
    mutant.insert(3, json.dumps({"t": 2.0, "type": "weather", "rain": True}))
    log = tmp_path / "newer.jsonl"
    log.write_text("\n".join(mutant) + "\n", encoding="utf-8")
    assert read_log(log) == [json.loads(line) for line in mutant]
    for args in tools(log, base, tmp_path):
        result = RUNNER.invoke(main, args)
        assert result.exit_code == 0, (args, result.output)


def test_a_last_line_cut_short_is_dropped_as_a_killed_run_leaves_it(run, tmp_path):
    _, lines = run
    log = tmp_path / "killed.jsonl"
    log.write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:len(lines[-1]) // 2], encoding="utf-8")
    assert read_log(log) == [json.loads(line) for line in lines[:-1]]


def test_a_pose_the_run_did_not_know_is_drawn_and_described(run, tmp_path):
    """A coordinate that was not finite is written null (report/record.py): the tools take the line as it is."""
    base, lines = run
    mutant, _ = changed(lines, "sample", lambda r: r["pose"].__setitem__(0, None))
    log = tmp_path / "unknown.jsonl"
    log.write_text("\n".join(mutant) + "\n", encoding="utf-8")
    for args in tools(log, base, tmp_path):
        result = RUNNER.invoke(main, args)
        assert result.exit_code == 0, (args, result.output)
    assert "at (null, " in result.output  # diff's, of the first line that differs


def table(rows: str) -> dict[str, tuple[set[str], set[str]]]:
    """docs/formats.md's rows that match ``rows`` (a type, then its keys): each type's keys, and those in brackets."""
    found = re.findall(rf"^\s*\| `(\w+)`{rows} \| (.*) \|\s*$", DOC.read_text(encoding="utf-8"), re.M)
    out = {}
    for kind, keys in found:
        keys = re.sub(r"`([^`]*)`", lambda m: m[0] if re.fullmatch(r"\w+", m[1]) else "", keys)  # no shapes
        optional = re.findall(r"`(\w+)`", "".join(re.findall(r"\[[^\]]*\]", keys)))
        out[kind] = set(re.findall(r"`(\w+)`", keys)), set(optional)
    return out


def test_the_reader_needs_only_keys_the_run_writes_and_docs_say_which():
    written, needed = table(""), table(" line")  # the table of events, and that of what the reader refuses
    schemas = {kind: TypeAdapter(model).json_schema() for kind, model in NEEDS.items()}
    models = {kind: (set(s["properties"]) - {"t", "type"}, set(s["properties"]) - set(s["required"]))
              for kind, s in schemas.items()}
    assert needed == models
    for kind, (keys, _) in models.items():
        assert keys <= written[kind][0], kind


# one-line mutations: a key dropped, a value replaced (by JSON of another kind, or by a number JSON does not
# have), the type changed, characters cut or bytes that are not UTF-8 put in, the line dropped or doubled
RAW = ["NaN", "-Infinity", "1e400", "1" * 5000]
#: a value of each kind JSON has (null, a boolean, a number, a string, an array, an object), and tokens it has not
HOSTILE = st.one_of(st.none(), st.booleans(), st.sampled_from([0, -1, 2.5, 1e308]), st.sampled_from(["", "x"]),
                    st.sampled_from([[], [0], [0, 0], [None, 0, 0], ["a", "b", "c"], [[0, 0, 0]]]),
                    st.sampled_from([{}, {"a": 0}, {"a": "b"}]), st.sampled_from(RAW))
TYPES = sorted(NEEDS) + ["reaction", "weather"]


def paths(value: Any, at: tuple = ()) -> list[tuple]:
    """Every place in a record: its keys, and the items of its lists and objects, at any depth."""
    out = []
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for k, v in items:
        out += [(*at, k), *paths(v, (*at, k))]
    return out


@st.composite
def mutants(draw: st.DrawFn, lines: list[str]) -> tuple[int, list[bytes]]:
    """One line of the log mutated: its index, and what stands in its place (no line, one, or two)."""
    records = [json.loads(line) for line in lines]
    kind = draw(st.sampled_from(sorted({r["type"] for r in records})))  # every kind as likely: samples abound
    i = draw(st.sampled_from([i for i, r in enumerate(records) if r["type"] == kind]))
    r, line = records[i], lines[i].encode()
    how = draw(st.sampled_from(["drop key", "replace", "replace", "replace", "type", "cut", "not utf-8", "drop line",
                                "twice"]))
    if how in ("drop key", "replace"):
        where = draw(st.sampled_from(paths(r)))
        parent = r
        for k in where[:-1]:
            parent = parent[k]
        if how == "drop key":
            parent.pop(where[-1])
            return i, [json.dumps(r).encode()]
        value = draw(HOSTILE)
        parent[where[-1]] = "\0" if value in RAW else value
        return i, [json.dumps(r).replace('"\\u0000"', value if value in RAW else '"\\u0000"').encode()]
    if how == "type":
        r["type"] = draw(st.sampled_from(TYPES))
        return i, [json.dumps(r).encode()]
    if how in ("cut", "not utf-8"):
        a = draw(st.integers(0, len(line) - 1))
        b = draw(st.integers(a, min(a + 8, len(line))))
        return i, [line[:a] + (b"\xff\xfe" if how == "not utf-8" else b"") + line[b:]]
    return i, [] if how == "drop line" else [line, line]


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(data=st.data())
def test_any_one_line_mutation_of_a_log_is_read_or_refused_never_a_traceback(run, tmp_path_factory, data):
    base, lines = run
    i, instead = data.draw(mutants(lines))
    decisions = [r["t"] for r in map(json.loads, lines) if r["type"] in ("trigger", "exception")]
    at = data.draw(st.sampled_from([*decisions, 1000.0]))  # each decision `why` explains, and the last
    figure = data.draw(st.sampled_from(["--fig7", "--trajectory"]))  # one a case: drawing is most of the time
    out = tmp_path_factory.getbasetemp()
    log = out / "mutant.jsonl"
    log.write_bytes(b"\n".join([*(x.encode() for x in lines[:i]), *instead, *(x.encode() for x in lines[i + 1:])])
                    + b"\n")
    for args in tools(log, base, out, at, (figure,)):
        result = RUNNER.invoke(main, args)
        assert result.exit_code in (0, 1), (args, result.output)
        assert "Traceback" not in result.output and "internal error" not in result.output, result.output
        if result.exit_code == 1 and result.output.startswith(str(log)):
            assert re.match(rf"{re.escape(str(log))}:\d+:\d+: error: ", result.output), result.output


def test_a_line_nested_deeper_than_the_decoder_goes_is_refused_not_a_crash(run, tmp_path):
    base, lines = run
    log = tmp_path / "deep.jsonl"
    log.write_text("\n".join([lines[0], "[" * 100_000 + "]" * 100_000, *lines[1:]]) + "\n")
    for args in tools(log, base, tmp_path):  # a RecursionError was exit 70
        result = RUNNER.invoke(main, args)
        assert result.exit_code == 1 and f"{log}:2:1: error: not a log line: nested too deep" in result.output, \
            result.output
