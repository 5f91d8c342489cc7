"""Operator input on a real robot: requests and button presses, typed or scripted.

On hardware there is no simulated person and no GUI, so the operator types
what the paper's GUI would send, one command a line::

    request fax_delivery from office_12     # a request, and where it came from
    request fax_delivery from 12.5,3        # ... or a point x,y in metres (x,y,heading_deg too)
    request fax_delivery                    # ... or no place at all
    press fax_loaded                        # a button press ("button NAME" too)

A scripted session (``--events FILE``) has the same commands, each after
the mission time it is due at, e.g. ``12 s press fax_loaded`` (units ms, s,
min, h; a bare number is seconds). Blank lines and ``#`` comments are
ignored. A place name is resolved by the caller's ``resolve`` callable
(e.g. ``FloorMap.point``), which raises KeyError or ValueError for an
unknown name.
"""

from __future__ import annotations

import queue
import re
import threading
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

from missionctl.diagnostics import BadInput, Diagnostic, Span, did_you_mean, utf8_text
from missionctl.events import OperatorKind
from missionctl.poses import PoseError, parse_pose
from missionctl.robots.base import OperatorEvent, OperatorInput, Point
from missionctl.units import UNITS, parse_quantity

Resolver = Callable[[str], Point]

USAGE = "commands: request NAME [from PLACE|x,y], press BUTTON"
_VERBS: dict[str, OperatorKind] = {"request": "request", "press": "button", "button": "button"}
_DURATIONS = "|".join(sorted((u for u, (dim, _) in UNITS.items() if dim == "duration"), key=len, reverse=True))
_TIMED = re.compile(rf"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*({_DURATIONS})?\s+(\S.*)$")


def parse_command(text: str, t: float, resolve: Resolver | None = None) -> OperatorEvent:
    """One operator command as an event at mission time ``t``; ValueError says what is wrong."""
    words = text.split()
    if not words:
        raise ValueError(f"empty command; {USAGE}")
    verb = words[0].lower()
    if verb not in _VERBS:
        hint = did_you_mean(verb, _VERBS)
        raise ValueError(f"unknown command {words[0]!r}" + (f" ({hint})" if hint else "") + f"; {USAGE}")
    kind = _VERBS[verb]
    if len(words) < 2:
        example = "fax_delivery" if kind == "request" else "fax_loaded"
        raise ValueError(f"'{verb}' needs a name, e.g. '{verb} {example}'")
    name, rest = words[1], words[2:]
    place: Point | None = None
    if kind == "request" and rest:
        if rest[0] != "from" or len(rest) < 2:
            raise ValueError(f"expected 'from PLACE' after the request name, got {' '.join(rest)!r}")
        place = _place(" ".join(rest[1:]), resolve)
    elif rest:
        raise ValueError(f"'{verb} {name}' takes nothing more, got {' '.join(rest)!r}")
    return OperatorEvent(kind, name, t, place)


def _place(text: str, resolve: Resolver | None) -> Point:
    """Where a request came from: ``resolve(text)`` with a map (``FloorMap.point``), else x,y (``poses``)."""
    if resolve is None:
        try:
            x, y, _ = parse_pose(text, None)
        except PoseError as e:
            raise ValueError(e.message) from None
        return (x, y)
    try:
        return resolve(text)
    except BadInput as e:
        raise ValueError(e.diagnostics[0].message) from None
    except (KeyError, ValueError) as e:
        why = f": {e.args[0]}" if e.args and e.args[0] != text else ""
        raise ValueError(f"unknown place {text!r}{why}") from None


#: the latest time an events file may give, as a scenario's events and durations (docs/formats.md, limits)
MAX_TIME = 24 * 3600.0


class ScriptedEvents:
    """A scripted operator session: each command released when its time has come."""

    def __init__(self, timed: list[tuple[float, str]], resolve: Resolver | None = None):
        self._due = sorted(((t, i, line) for i, (t, line) in enumerate(timed)))
        self._resolve = resolve

    @classmethod
    def from_file(cls, path: Path, resolve: Resolver | None = None) -> ScriptedEvents:
        """Read and check the whole file first, so a typo fails before the robot moves."""
        try:
            data = Path(path).read_bytes()
        except OSError as e:
            raise BadInput.at(f"cannot read the events file: {e.strerror}", Span(str(path), 1, 1)) from None
        text = utf8_text(data, str(path), "the events file")
        timed, problems = [], []
        for n, line in enumerate(text.splitlines(), 1):
            body = line.split("#", 1)[0]
            if not body.strip():
                continue
            col = len(body) - len(body.lstrip()) + 1
            m = _TIMED.match(body)
            if not m:
                problems.append(Diagnostic("expected a time and a command, e.g. '12 s press fax_loaded'",
                                           Span(str(path), n, col), source_line=line))
                continue
            t = parse_quantity(f"{m.group(1)} {m.group(2) or 's'}", "duration")
            if not 0 <= t <= MAX_TIME:  # as a scenario's events: within a day of mission time
                problems.append(Diagnostic(f"a time in an events file is 0 to {MAX_TIME / 3600:g} h, got "
                                           f"{m.group(1)} {m.group(2) or 's'}",
                                           Span(str(path), n, col, n, m.end(1) + 1), source_line=line))
                continue
            try:
                parse_command(m.group(3), t, resolve)
            except ValueError as e:
                problems.append(Diagnostic(str(e), Span(str(path), n, m.start(3) + 1, n, len(body.rstrip()) + 1),
                                           source_line=line))
                continue
            timed.append((t, m.group(3)))
        if problems:
            raise BadInput(problems)
        return cls(timed, resolve)

    def poll(self, t: float) -> list[OperatorEvent]:
        out: list[OperatorEvent] = []
        while self._due and self._due[0][0] <= t:
            due, _, line = self._due.pop(0)
            out.append(parse_command(line, due, self._resolve))
        return out


class TerminalInput:
    """Commands typed while the mission runs, read by a background thread.

    A line that is not a command is given to ``on_error`` (the CLI prints
    it) and the mission goes on; the end of the input is no error.
    """

    def __init__(self, stream: TextIO, resolve: Resolver | None = None,
                 on_error: Callable[[str], None] | None = None):
        self._lines: queue.SimpleQueue[str] = queue.SimpleQueue()
        self._resolve = resolve
        self._on_error = on_error or (lambda message: None)
        self._thread = threading.Thread(target=self._read, args=(stream,), name="operator-input", daemon=True)
        self._thread.start()

    def _read(self, stream: TextIO) -> None:
        try:
            for line in stream:
                self._lines.put(line)
        except (OSError, ValueError):  # the terminal went away: no more commands
            pass

    def poll(self, t: float) -> list[OperatorEvent]:
        out: list[OperatorEvent] = []
        while True:
            try:
                line = self._lines.get_nowait().split("#", 1)[0]
            except queue.Empty:
                return out
            if not line.strip():
                continue
            try:
                out.append(parse_command(line, t, self._resolve))
            except ValueError as e:
                self._on_error(f"{line.strip()}: {e}")


class Merged:
    """Several operator inputs as one (the terminal and the console): each poll asks them all."""

    def __init__(self, *inputs: OperatorInput):
        self._inputs = inputs

    def poll(self, t: float) -> list[OperatorEvent]:
        return [e for source in self._inputs for e in source.poll(t)]
