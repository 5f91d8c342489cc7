"""The JSONL log: one JSON object a line, written as the run goes, and read back by the tools.

Lines are written whole and flushed as they are made, so a run killed half-way
leaves a valid prefix; with the same scenario and seed the file is the same
byte for byte (values rounded by ``report.record``, keys in the events' order).
``why``, ``diff`` and ``plot`` read logs back with ``read_log``, so a simulated
run and a run on the robot are explained and drawn the same way.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO, Any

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


def read_log(path: Path | str) -> list[dict[str, Any]]:
    """The records of a log, in order; BadInput at ``file:line:col`` for a line that is not an event.

    A last line cut short (a run killed while writing it) is dropped, as the
    valid prefix the writer promises.
    """
    p = Path(path)
    try:
        lines = p.read_text(encoding="utf-8").splitlines()
    except OSError as e:
        raise BadInput.at(f"cannot read log {path}: {e.strerror}") from None
    records: list[dict[str, Any]] = []
    for i, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
        except json.JSONDecodeError as e:
            if i == len(lines):
                break
            raise BadInput(Diagnostic(f"not a log line: {e.msg}", Span(str(path), i, e.colno), source_line=line)) \
                from None
        if not isinstance(r, dict) or not isinstance(r.get("t"), (int, float)) or not isinstance(r.get("type"), str):
            raise BadInput(Diagnostic('not a log line: expected an object with "t" and "type"', Span(str(path), i, 1),
                                      source_line=line))
        records.append(r)
    if not records:
        raise BadInput.at(f"{path}: the log is empty")
    return records
