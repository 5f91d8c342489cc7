"""An event as the log's line: the one place where values are rounded for writing.

Positions are written to the millimetre and headings to 1e-4 rad, other
numbers to four decimals, times to the millisecond; exact decimals (the
fixed-point motivations) as they are; a value that is not a finite number as
``null``, so every line is JSON. The log, the summary, the plots and the
console all take events through this, so a listener and a log read back see
the same values.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from functools import cache
from typing import Any

from missionctl.events import Event, Point, Pose
from missionctl.fixedpoint import Exact

_DIGITS = 4  # a number's decimals, unless its field says otherwise
_POINT_DIGITS = (3, 3)
_POSE_DIGITS = (3, 3, 4)


def as_record(e: Event) -> dict[str, Any]:
    """The event as one JSON object: ``t``, ``type``, then its fields in order."""
    out: dict[str, Any] = {"t": _num(e.t, 3), "type": e.kind}
    out.update(_fields(e))
    return out


def _fields(obj: object) -> dict[str, Any]:
    out: dict[str, Any] = {}
    cls: type = type(obj)  # as a plain type: mypy does not see type[X] as Hashable, which @cache asks for
    for name, key, shape, meta in _layout(cls):
        value = getattr(obj, name)
        if value is None and meta.get("optional"):
            continue
        if meta.get("flatten"):  # a mapping whose keys are written among the line's own
            out.update({k: _plain(v) for k, v in value.items()})
            continue
        out[key] = _shaped(value, shape)
    return out


@cache
def _layout(cls: type) -> tuple[tuple[str, str, Any, Mapping[str, Any]], ...]:
    """Each field's name, its key in the line, how its numbers are rounded, and its metadata (events.py)."""
    hints = typing.get_type_hints(cls)
    rows = []
    for f in dataclasses.fields(cls):
        if f.name == "t" and issubclass(cls, Event):
            continue
        hint = hints[f.name]
        shapes = typing.get_args(hint) if isinstance(hint, types.UnionType) else (hint,)  # X | None: X
        shape: Any = (_POSE_DIGITS if Pose in shapes else _POINT_DIGITS if Point in shapes
                      else ("each", _POINT_DIGITS) if tuple[Point, ...] in shapes else f.metadata.get("digits"))
        rows.append((f.name, f.metadata.get("key", f.name), shape, f.metadata))
    return tuple(rows)


def _shaped(value: Any, shape: Any) -> Any:
    if value is None or shape is None:
        return _plain(value)
    if isinstance(shape, int):
        return _num(value, shape)
    if shape[0] == "each":
        return [_shaped(v, shape[1]) for v in value]
    return [_num(v, d) for v, d in zip(value, shape)]


def _plain(v: Any) -> Any:
    if isinstance(v, Exact):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, float):
        return _num(v, _DIGITS)
    if v is None or isinstance(v, (bool, int, str)):
        return v
    if dataclasses.is_dataclass(v):
        return _fields(v)
    if isinstance(v, Mapping):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple, set, frozenset)):
        return [_plain(x) for x in v]
    raise TypeError(f"an event field of type {type(v).__name__} has no JSON form")


def _num(x: float, digits: int) -> float | None:
    """A time, a coordinate or a plain number, rounded (an int stays an int); not finite: None."""
    return round(x, digits) if math.isfinite(x) else None
