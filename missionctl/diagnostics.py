"""Diagnostics: what is wrong with a user's input, where, and how to say it.

Every bad input (mission text, map, scenario, command argument) ends as one or
more ``Diagnostic`` records raised inside a ``BadInput``; the CLI renders them
as ``path:line:col: error: message`` with the source line and a caret, and
exits 1. Nothing a user types should ever surface as a Python traceback.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

#: the longest part of a source line a message shows: longer lines are cut around the caret
SHOWN_WIDTH = 160


@dataclass(frozen=True)
class Span:
    """A place in a source file: 1-based line and column, end exclusive."""

    path: str
    line: int
    col: int
    end_line: int | None = None
    end_col: int | None = None

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.col}"

    @property
    def short(self) -> str:
        """``name:line:col`` with the file's name alone: how logs say where a statement is, on any machine."""
        return f"{Path(self.path).name}:{self.line}:{self.col}"


@dataclass(frozen=True)
class Diagnostic:
    """One error or warning, with an optional hint (e.g. "did you mean ...")."""

    message: str
    span: Span | None = None
    severity: Literal["error", "warning"] = "error"
    hint: str | None = None
    source_line: str | None = field(default=None, compare=False)

    @property
    def is_error(self) -> bool:
        return self.severity == "error"

    def render(self, sources: dict[str, str] | None = None) -> str:
        """``path:line:col: error: message``, the source line and a caret."""
        where = f"{self.span}: " if self.span else ""
        out = [f"{where}{self.severity}: {self.message}"]
        line = self.source_line
        if line is None and self.span is not None:
            line = _source_line(self.span, sources)
        if line is not None and self.span is not None:
            text = line.rstrip("\n").expandtabs(1)
            col, width = self.span.col, 1
            if self.span.end_col and (self.span.end_line in (None, self.span.line)):
                width = max(1, self.span.end_col - col)
            width = min(width, max(1, len(text) - col + 1))
            if len(text) > SHOWN_WIDTH:  # a window of a long line, so a 10 MB line is not printed whole
                start = max(0, min(col - 1 - SHOWN_WIDTH // 4, len(text) - SHOWN_WIDTH))
                more = start + SHOWN_WIDTH < len(text)
                text, col = text[start:start + SHOWN_WIDTH], col - start
                width = min(width, SHOWN_WIDTH - col + 1)
                if start:
                    text, col = "..." + text, col + 3
                if more:
                    text += "..."
            out.append(f"    {text}")
            out.append("    " + " " * (col - 1) + "^" * width)
        if self.hint:
            out.append(f"    {self.hint}")
        return "\n".join(out)


class BadInput(Exception):
    """Raised with the diagnostics of an input that cannot be used (exit 1)."""

    def __init__(self, diagnostics: Sequence[Diagnostic] | Diagnostic):
        if isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics = list(diagnostics)
        super().__init__("\n".join(d.render() for d in self.diagnostics))

    @classmethod
    def at(cls, message: str, span: Span | None = None, hint: str | None = None) -> BadInput:
        return cls(Diagnostic(message, span, hint=hint))

    def __reduce__(self) -> tuple[type, tuple[list[Diagnostic]]]:
        """Pickled as its diagnostics, so one raised in a batch worker process reaches the main one whole."""
        return BadInput, (self.diagnostics,)


class RobotFailure(Exception):
    """The robot or its link failed during a run; the robot was told to stop (exit 3)."""


def utf8_text(data: bytes, path: str, what: str) -> str:
    """``data`` as text, a byte-order mark dropped; BadInput at the line and column of the first byte that is not
    UTF-8 (``what`` names the file: "the map file"), so a file saved as Latin-1 is told where, not just that."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        lines = re.split("\r\n|\r|\n", data[:e.start].decode("utf-8-sig"))  # all good up to the bad byte
        line, col = len(lines), len(lines[-1]) + 1
        shown = re.split("\r\n|\r|\n", data.decode("utf-8-sig", errors="replace"))[line - 1]
        raise BadInput(Diagnostic(f"{what} is not UTF-8 text (byte 0x{data[e.start]:02x})",
                                  Span(path, line, col, line, col + 1), hint="save it as UTF-8",
                                  source_line=shown)) from None


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """A "did you mean 'x'?" hint when a near name exists, else None."""
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


def _source_line(span: Span, sources: dict[str, str] | None) -> str | None:
    text = (sources or {}).get(span.path)
    if text is None:
        try:
            text = Path(span.path).read_text(encoding="utf-8", errors="replace")
        except OSError:
            return None
    lines = text.splitlines()
    return lines[span.line - 1] if 0 < span.line <= len(lines) else None
