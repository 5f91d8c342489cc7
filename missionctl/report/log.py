"""The JSONL log: one JSON object a line, written as the run goes, and read back by the tools.

Lines are written whole and flushed as they are made, so a run killed half-way
leaves a valid prefix; with the same scenario and seed the file is the same
byte for byte (values rounded by ``report.record``, keys in the events' order).
``why``, ``diff`` and ``plot`` read logs back with ``read_log``, so a simulated
run and a run on the robot are explained and drawn the same way, and a log
damaged by hand, a disk or a copy is refused here, at its line, with what the
line should have carried (``NEEDS``), before any tool reads a key of it.
"""

from __future__ import annotations

import json
import math
import re
import sys
from collections.abc import Callable
from itertools import chain
from pathlib import Path
from typing import IO, Any, NamedTuple

from missionctl.diagnostics import BadInput, Diagnostic, Span
from missionctl.events import Event
from missionctl.report.record import as_record


class JsonlLog:
    """A listener that appends every event to a file.

    Every line is JSON: a NaN or an infinity is refused (ValueError) rather
    than written as a token no JSON reader takes; the events carry null (or a
    fault) where a value is not finite.
    """

    def __init__(self, path: Path | str) -> None:
        self._file: IO[str] = open(path, "w", encoding="utf-8", buffering=1)

    def __call__(self, event: Event) -> None:
        self._file.write(json.dumps(as_record(event), separators=(",", ":"), allow_nan=False) + "\n")

    def close(self) -> None:
        self._file.close()


class Kind(NamedTuple):
    """What a key of a line holds: in words, for the message, and as a test of a list of values.

    The test takes the values of every line of a type at once, in a few passes in C (sets of types, ``in``),
    so checking a log costs less than parsing it; a line alone is a list of one.
    """

    says: str
    ok: Callable[[list[Any]], bool]
    optional: bool = False  # the key may be left out: the tools that read it have a default for it


def maybe(kind: Kind) -> Kind:
    """``kind``, or the key left out."""
    return kind._replace(optional=True)


_ABSENT = object()  # a key left out, which no kind takes


def _types(*types: type) -> Callable[[list[Any]], bool]:
    allowed = frozenset(types)
    return lambda vs: {*map(type, vs)} <= allowed


def _finite(types: Callable[[list[Any]], bool]) -> Callable[[list[Any]], bool]:
    """Numbers (of ``types``) none of which is an infinity: what ``1e400`` parses to (NaN is refused there)."""
    return lambda vs: types(vs) and math.inf not in vs and -math.inf not in vs


def _lists_of(item: Callable[[list[Any]], bool], n: int | None = None) -> Callable[[list[Any]], bool]:
    """Lists (of ``n`` items, if given) of ``item``."""
    return lambda vs: ({*map(type, vs)} <= {list} and (n is None or {*map(len, vs)} <= {n})
                       and item(list(chain.from_iterable(vs))))


def _objects_of(value: Callable[[list[Any]], bool]) -> Callable[[list[Any]], bool]:
    """Objects (``{"name": ...}``) whose every value is ``value``."""
    return lambda vs: {*map(type, vs)} <= {dict} and value(list(chain.from_iterable(map(dict.values, vs))))


def _records_of(needs: dict[str, Kind]) -> Callable[[list[Any]], bool]:
    """Objects with these keys (the optional ones where given), each of its kind: lines of a type, or their parts."""
    def ok(vs: list[Any]) -> bool:
        return {*map(type, vs)} <= {dict} and all(
            kind.ok([v[key] for v in vs if key in v] if kind.optional else [v.get(key, _ABSENT) for v in vs])
            for key, kind in needs.items())
    return ok


_text = _types(str)
_numbers = _finite(_types(int, float))

TEXT = Kind("a string", _text)
TEXT_OR_NULL = Kind("a string or null", _types(str, type(None)))
NUMBER = Kind("a number", _numbers)
OBJECT = Kind("an object", _types(dict))
POSE = Kind("[x, y, heading]", _lists_of(_finite(_types(int, float, type(None))), 3))  # null: not finite (record.py)
POINT = Kind("[x, y]", _lists_of(_numbers, 2))
POINTS = Kind("[[x, y], ...]", _lists_of(POINT.ok))
NAMES = Kind('["name", ...]', _lists_of(_text))
MOTIVATIONS = Kind('{"name": number, ...}', _objects_of(_numbers))
RANGES = Kind('{"name": [lo, hi], ...}', _objects_of(POINT.ok))
THRESHOLDS = Kind('{"name": [number, ...], ...}', _objects_of(_lists_of(_numbers)))
ROUTE = Kind("[[x, y], ...], not empty", lambda vs: all(vs) and POINTS.ok(vs))
PEOPLE = Kind('[{"name": "...", "route": [[x, y], ...]}, ...]', _lists_of(_records_of({"name": TEXT, "route": ROUTE})))
SOUNDS = Kind('[{"at": [x, y]} or {"source": "name"}, ...]',
              _lists_of(_records_of({"at": maybe(POINT), "source": maybe(TEXT)})))

#: what every line carries
LINE = {"t": NUMBER, "type": TEXT}
#: what each type of line must carry: the keys ``plot``, ``why`` and ``diff`` read, as the run writes them
#: (docs/formats.md, "Logs and outputs"). Other keys, and lines of other types, are read as they are.
NEEDS: dict[str, dict[str, Kind]] = {
    "start": {"state": TEXT, "source": maybe(TEXT), "map": maybe(TEXT_OR_NULL), "motivations": maybe(MOTIVATIONS),
              "ranges": maybe(RANGES), "thresholds": maybe(THRESHOLDS), "people": maybe(PEOPLE),
              "sounds": maybe(SOUNDS), "without": maybe(NAMES)},
    "sample": {"state": TEXT, "pose": POSE, "belief": POSE, "motivations": MOTIVATIONS},
    "write": {"name": TEXT, "op": maybe(TEXT), "before": NUMBER, "after": NUMBER, "by": TEXT,
              "source": maybe(TEXT_OR_NULL)},
    "transition": {"from": TEXT, "to": TEXT, "cause": TEXT},
    "trigger": {"name": TEXT, "state": maybe(TEXT), "condition": maybe(TEXT), "values": maybe(OBJECT),
                "source": maybe(TEXT_OR_NULL)},
    "exception": {"name": TEXT, "state": maybe(TEXT), "target": maybe(TEXT), "condition": maybe(TEXT),
                  "values": maybe(OBJECT), "source": maybe(TEXT_OR_NULL)},
    "plan": {"waypoints": POINTS, "start": POINT},
    "say": {"text": TEXT},
}
_LINES = _records_of(LINE)
_TYPED = {kind: _records_of(needs) for kind, needs in NEEDS.items()}
_NOTHING: dict[str, Kind] = {}


def _constant(token: str) -> Any:
    raise ValueError(token)


def _integer(digits: str) -> int:
    n = int(digits)  # more than 4300 digits: Python's own ValueError
    if abs(n) > sys.float_info.max:
        raise ValueError(digits)
    return n


#: JSON as a log has it: NaN and Infinity (Python's, not JSON's) refused, and integers no float holds
_decoder = json.JSONDecoder(parse_constant=_constant, parse_int=_integer)
#: a JSON string (passed over), or what the decoder refuses without saying where
_UNSAID = re.compile(r'"(?:[^"\\]|\\.)*"|(-?(?:NaN|Infinity)|-?\d{309,})')


def _parse(line: str) -> Any:
    """The line's JSON value: the scanner alone where it takes the whole line (the decoder's checks around it
    cost a fifth of the reading), else the decoder, which says what is wrong (ValueError)."""
    try:
        value, end = _decoder.raw_decode(line)
        if end == len(line):
            return value
    except ValueError:
        pass
    return _decoder.decode(line)


def read_log(path: Path | str) -> list[dict[str, Any]]:
    """The records of a log, in order; BadInput at ``file:line:col`` for a line that is not an event or lacks
    what its type needs (``NEEDS``), and for a file that is not UTF-8.

    A last line cut short (a run killed while writing it) is dropped, as the
    valid prefix the writer promises.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as e:
        raise BadInput.at(f"cannot read log {path}: {e.strerror}") from None
    try:
        lines = data.decode("utf-8").splitlines()
    except UnicodeDecodeError as e:
        before = (data[:e.start].decode("utf-8") + "^").splitlines()  # the bad byte's line is the last
        shown = data.decode("utf-8", "replace").splitlines()[len(before) - 1]
        raise BadInput(Diagnostic(f"not UTF-8: byte 0x{data[e.start]:02x} ({e.reason}); a log is UTF-8 text",
                                  Span(str(path), len(before), len(before[-1])), source_line=shown)) from None

    def refuse(message: str, i: int, col: int) -> BadInput:
        return BadInput(Diagnostic(message, Span(str(path), i, col), source_line=lines[i - 1]))

    records: list[Any] = []
    numbers: list[int] = []  # each record's line
    for i, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            records.append(_parse(line))
        except json.JSONDecodeError as e:
            if i == len(lines):
                break
            raise refuse(f"not a log line: {e.msg}", i, e.colno) from None
        except ValueError:
            message, col = _unsaid(line)
            raise refuse(message, i, col) from None
        numbers.append(i)
    if not records:
        raise BadInput.at(f"{path}: the log is empty")
    if not _intact(records):
        fault = _fault(records, numbers)
        if fault is not None:
            message, i, key = fault
            raise refuse(message, i, _column(lines[i - 1], key))
    return records


def _intact(records: list[Any]) -> bool:
    """Whether every line has what its type needs, the start line is the first and every sample has each of the
    run's motivations: the whole log at once, a type at a time."""
    if not _LINES(records):
        return False
    by_type: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        by_type.setdefault(r["type"], []).append(r)
    if not all(ok(by_type.get(kind, [])) for kind, ok in _TYPED.items()):
        return False
    starts, samples = by_type.get("start", []), by_type.get("sample", [])
    if starts and (len(starts) > 1 or starts[0] is not records[0]):
        return False
    declared = (starts[0].get("motivations") if starts else None) or (samples[0]["motivations"] if samples else {})
    return all(map(declared.keys().__le__, map(dict.keys, (s["motivations"] for s in samples))))


def _fault(records: list[Any], numbers: list[int]) -> tuple[str, int, str] | None:
    """The first line that has not what ``_intact`` asks, line by line: what is wrong, the line, and the key
    where (its value, or ``type``, which says what the line needs)."""
    declared: tuple[int, dict[str, Any]] | None = None  # the run's motivations: the start line's, else a sample's
    for i, r in zip(numbers, records):
        if not _LINES([r]):
            bad = "t" if type(r) is dict and not NUMBER.ok([r.get("t", _ABSENT)]) else "type"
            return 'not a log line: expected an object with "t" (a number) and "type" (a string)', i, bad
        kind = r["type"]
        for key, (says, ok, optional) in NEEDS.get(kind, _NOTHING).items():
            v = r.get(key, _ABSENT)
            if v is _ABSENT and not optional:
                return f'{_a(kind)} needs "{key}": {says}', i, "type"
            if v is not _ABSENT and not ok([v]):
                return f'{_a(kind)}\'s "{key}" must be {says}', i, key
        if kind == "start":
            if r is not records[0]:
                return "a start line after the first: the start is the run's header, the log's first line", i, "type"
            declared = (i, r["motivations"]) if r.get("motivations") else None
        elif kind == "sample":
            if declared is None:
                declared = (i, r["motivations"])
            elif not declared[1].keys() <= r["motivations"].keys():
                missing = ", ".join(name for name in declared[1] if name not in r["motivations"])
                return (f"a sample needs a value of each of the run's motivations (line {declared[0]}'s): {missing}",
                        i, "motivations")
    return None


def _unsaid(line: str) -> tuple[str, int]:
    """What the decoder refused in the line without saying where, and its column."""
    m = next((m for m in _UNSAID.finditer(line) if m.group(1)), None)
    if m is None:
        return "not a log line", 1
    token = m.group(1)
    what = (f"{token} is not JSON: a log writes null for a value that is not finite" if token[-1].isalpha()
            else f"a number of {len(token.lstrip('-'))} digits: more than a float holds")
    return f"not a log line: {what}", m.start(1) + 1


def _a(kind: str) -> str:
    """``a sample``, ``an exception``."""
    return f"{'an' if kind[:1] in tuple('aeiou') else 'a'} {kind}"


def _column(line: str, key: str) -> int:
    """Where ``key``'s value starts in the line (1 if the key is not written plainly, or the line is no object)."""
    m = re.search(rf'"{re.escape(key)}"\s*:\s*', line)
    return m.end() + 1 if m else 1
