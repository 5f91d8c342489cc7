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
import re
import sys
from functools import cache, reduce
from operator import or_
from pathlib import Path
from typing import IO, TYPE_CHECKING, Annotated, Any, NotRequired

from pydantic import AllowInfNan, Discriminator, Field, Strict, Tag, TypeAdapter
from typing_extensions import TypedDict  # pydantic reads typing's own only from Python 3.12

from missionctl.diagnostics import BadInput, Diagnostic, Span, utf8_text
from missionctl.events import Event
from missionctl.report.record import as_record

if TYPE_CHECKING:
    from pydantic_core import ErrorDetails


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


Number = Annotated[float, Strict(), AllowInfNan(False), Field(description="a number")]  # finite: 1e400 is inf
Text = Annotated[str, Strict(), Field(description="a string")]
TextOrNull = Annotated[str | None, Strict(), Field(description="a string or null")]
Object = Annotated[dict[str, Any], Field(description="an object")]
Point = Annotated[list[Number], Field(min_length=2, max_length=2), Field(description="[x, y]")]
Points = Annotated[list[Point], Field(description="[[x, y], ...]")]
#: null: a coordinate that was not finite (report/record.py)
Pose = Annotated[list[Number | None], Field(min_length=3, max_length=3), Field(description="[x, y, heading]")]
Names = Annotated[list[Text], Field(description='["name", ...]')]
Motivations = Annotated[dict[str, Number], Field(description='{"name": number, ...}')]
Ranges = Annotated[dict[str, Point], Field(description='{"name": [lo, hi], ...}')]
Thresholds = Annotated[dict[str, list[Number]], Field(description='{"name": [number, ...], ...}')]


class Person(TypedDict):
    name: Text
    route: Annotated[list[Point], Field(min_length=1)]


class Sound(TypedDict, total=False):
    at: Point
    source: Text


People = Annotated[list[Person], Field(description='[{"name": "...", "route": [[x, y], ...]}, ...]')]
Sounds = Annotated[list[Sound], Field(description='[{"at": [x, y]} or {"source": "name"}, ...]')]


# What each type of line must carry: the keys ``plot``, ``why`` and ``diff`` read, as the run writes them
# (docs/formats.md, "Logs and outputs"); NotRequired: the key may be left out (the tools that read it have a
# default for it), though not null. Other keys, and lines of other types (``Line``), are read as they are.
class Line(TypedDict):
    """What every line carries."""

    t: Number
    type: Text


class Start(Line):
    state: Text
    source: NotRequired[Text]
    map: NotRequired[TextOrNull]
    motivations: NotRequired[Motivations]
    ranges: NotRequired[Ranges]
    thresholds: NotRequired[Thresholds]
    people: NotRequired[People]
    sounds: NotRequired[Sounds]
    without: NotRequired[Names]


class Sample(Line):
    state: Text
    pose: Pose
    belief: Pose
    motivations: Motivations


class Write(Line):
    name: Text
    op: NotRequired[Text]
    before: Number
    after: Number
    by: Text
    source: NotRequired[TextOrNull]


#: ``from`` is a keyword: the functional form
Transition = TypedDict("Transition", {"t": Number, "type": Text, "from": Text, "to": Text, "cause": Text})


class Trigger(Line):
    name: Text
    state: NotRequired[Text]
    condition: NotRequired[Text]
    values: NotRequired[Object]
    source: NotRequired[TextOrNull]


class Exception_(Trigger):
    target: NotRequired[Text]


class Plan(Line):
    waypoints: Points
    start: Point


class Say(Line):
    text: Text


#: each type of line's model, by its ``type``
NEEDS: dict[str, type] = {"start": Start, "sample": Sample, "write": Write, "transition": Transition,
                          "trigger": Trigger, "exception": Exception_, "plan": Plan, "say": Say}


def _model(record: Any) -> str:
    """The tag of the model a record is checked against: its type's, else ``line`` (an unknown type, or no event)."""
    kind = record.get("type") if type(record) is dict else None
    return kind if type(kind) is str and kind in NEEDS else "line"


@cache
def _lines() -> TypeAdapter[list[Any]]:
    """The log's records, each by the model of its type: built when a log is first read (a run only writes one)."""
    tagged = reduce(or_, (Annotated[model, Tag(kind)] for kind, model in (*NEEDS.items(), ("line", Line))))
    return TypeAdapter(list[Annotated[tagged, Discriminator(_model)]])  # type: ignore[valid-type]


@cache
def _says(kind: str) -> dict[str, str]:
    """What each key of a type of line must be, in words: its model's descriptions (the messages', the docs')."""
    schema = TypeAdapter(NEEDS.get(kind, Line)).json_schema()
    return {key: field["description"] for key, field in schema["properties"].items()}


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
    lines = re.split("\r\n|\r|\n", utf8_text(data, str(path), "the log"))  # lines as the writer ends them
    if lines and not lines[-1]:
        lines.pop()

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
        except RecursionError:  # brackets nested deeper than any log line: the decoder's own stack ran out
            raise refuse("not a log line: nested too deep", i, 1) from None
        numbers.append(i)
    if not records:
        raise BadInput.at(f"{path}: the log is empty")
    from pydantic import ValidationError

    try:
        _lines().validate_python(records)
        first = None
    except ValidationError as e:
        first = e.errors(include_url=False)[0]  # at (the record, its model's tag, a key of it, ...)
    bad = int(first["loc"][0]) if first else len(records)
    fault = _across(records[:bad], numbers) or (_fault(first, numbers) if first else None)
    if fault is not None:
        message, i, key = fault
        raise refuse(message, i, _column(lines[i - 1], key))
    return records


def _fault(err: ErrorDetails, numbers: list[int]) -> tuple[str, int, str]:
    """A model's error in words: what is wrong, the line, and the key where (its value, or ``type``, which
    says what the line needs)."""
    index, kind, *where = err["loc"]
    i, kind = numbers[int(index)], str(kind)
    key = str(where[0]) if where else "type"
    if not where or key in ("t", "type"):
        return 'not a log line: expected an object with "t" (a number) and "type" (a string)', i, key
    says = _says(kind)[key]
    if err["type"] == "missing" and len(where) == 1:
        return f'{_a(kind)} needs "{key}": {says}', i, "type"
    return f'{_a(kind)}\'s "{key}" must be {says}', i, key


def _across(records: list[dict[str, Any]], numbers: list[int]) -> tuple[str, int, str] | None:
    """The first line that breaks what holds across lines (each line is as its type needs): the start line
    is the first and the only one, and every sample has each of the run's motivations."""
    declared: tuple[int, dict[str, Any]] | None = None  # the run's motivations: the start line's, else a sample's
    for i, r in zip(numbers, records):
        kind = r["type"]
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
