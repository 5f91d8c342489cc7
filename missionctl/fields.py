"""The values of map and scenario files as typed fields: numbers, quantities with units, names, flags.

Each type reads a value as a file writes it (``10 min``, ``0.5 m``, ``15``
in a map's units), checks that it is finite and in its range, and gives it
in SI units. A problem is an ``Invalid`` whose message names the value by its
place in the document (``{what}``: "tick", "the radius of obstacle 2"). The
ranges are the documented limits of docs/formats.md.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from typing import Annotated, Any

from pydantic import PlainValidator, ValidationInfo

from missionctl.units import UNITS, parse_quantity
from missionctl.yamldoc import Invalid, describe

#: the longest name (of a person, a place, a button, a map): a line of a message, not a paragraph
MAX_NAME = 200


def _shown(value: float, unit: str | None) -> str:
    return f"{value:g} {unit}" if unit else f"{value:g}"


def in_range(q: float, written: Any, *, gt: float | None = None, ge: float | None = None, le: float | None = None,
             unit: str | None = None, why: str = "") -> float:
    """``q`` if it is within the bounds, else Invalid saying which bound it broke (in ``unit``, SI)."""
    got = f", got {written}"
    if gt is not None and not q > gt:
        raise Invalid("{what} must be positive" + got if gt == 0
                      else f"{{what}} must be more than {_shown(gt, unit)}{got}")
    if ge is not None and not q >= ge:
        raise Invalid("{what} must not be negative" + got if ge == 0
                      else f"{{what}} must be at least {_shown(ge, unit)}{got}")
    if le is not None and not q <= le:
        raise Invalid(f"{{what}} must be at most {_shown(le, unit)}{why}{got}")
    return q


def is_number(value: Any) -> bool:
    """A YAML number (not a boolean, not a text that looks like one)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def number(value: Any) -> float:
    """A finite plain number; Invalid naming what was there instead."""
    if not is_number(value):
        raise Invalid(f"{{what}} must be a number, got {describe(value)}")
    if not math.isfinite(value):
        raise Invalid(f"{{what}} must be a finite number, got {value}")
    return float(value)


def _leaf(check: Callable[..., Any]) -> PlainValidator:
    return PlainValidator(check)


def Number(*, gt: float | None = None, ge: float | None = None, le: float | None = None, why: str = "") -> Any:
    """A plain number in a range (``heading_sigma_deg``, a sound's ``level``)."""
    return _leaf(lambda v: in_range(number(v), v, gt=gt, ge=ge, le=le, why=why))


def Quantity(dimension: str, unit: str, *, gt: float | None = None, ge: float | None = None,
             le: float | None = None, why: str = "") -> Any:
    """A quantity as written (``10 min``; a bare number is in ``unit``), in SI, in a range given in SI."""

    def check(value: Any) -> float:
        if not (is_number(value) or isinstance(value, str)):
            raise Invalid(f"{{what}}: expected a {dimension}, got {describe(value)}")
        try:
            q = parse_quantity(value, dimension, unit)
        except ValueError as e:
            raise Invalid(f"{{what}}: {e}") from None
        if not math.isfinite(q):
            raise Invalid(f"{{what}} must be a finite {dimension}, got {describe(value)}")
        si = {"duration": "s", "length": "m", "speed": "m/s", "angle": "rad"}.get(dimension)
        return in_range(q, value if is_number(value) else describe(value), gt=gt, ge=ge, le=le, unit=si, why=why)

    return _leaf(check)


def MapLength(*, gt: float | None = None, ge: float | None = None, le: float | None = None, why: str = "") -> Any:
    """A length of a map file: a bare number is in the file's ``units`` (the validation context's ``unit``)."""

    def check(value: Any, info: ValidationInfo) -> float:
        unit = (info.context or {}).get("unit", "m")
        if not (is_number(value) or isinstance(value, str)):
            raise Invalid(f"{{what}} must be a length, got {describe(value)}")
        try:
            q = parse_quantity(value, "length", unit)
        except ValueError as e:
            raise Invalid(f"{{what}}: {e}") from None
        if not math.isfinite(q):
            raise Invalid(f"{{what}} must be a finite length, got {describe(value)}")
        return in_range(q, value, gt=gt, ge=ge, le=le, unit="m", why=why)

    return _leaf(check)


def _text(value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise Invalid(f"{{what}} must be a name, got {describe(value)}")
    if len(value) > MAX_NAME:
        raise Invalid(f"{{what}} is {len(value)} characters long: the limit is {MAX_NAME}")
    return value.strip()


def _flag(value: Any) -> bool:
    if not isinstance(value, bool):
        raise Invalid(f"{{what}} must be true or false, got {describe(value)}")
    return value


def Whole(*, ge: int, le: int) -> Any:
    """A whole number in a range (a seed, a count)."""

    def check(value: Any) -> int:
        if not isinstance(value, int) or isinstance(value, bool) or not ge <= value <= le:
            raise Invalid(f"{{what}} must be a whole number from {ge} to {le:,}, got {describe(value)}")
        return value

    return _leaf(check)


def Choice(choices: tuple[str, ...], noun: str) -> Any:
    """One of a few words (``localization: none | operator | map``), with "did you mean"."""
    from missionctl.diagnostics import did_you_mean

    def check(value: Any) -> str:
        if value not in choices:
            raise Invalid(f"unknown {noun} {describe(value)}", did_you_mean(str(value), choices)
                          or f"expected one of: {', '.join(choices)}")
        return str(value)

    return _leaf(check)


Text = Annotated[str, _leaf(_text)]
Flag = Annotated[bool, _leaf(_flag)]
LENGTH_UNITS = tuple(u for u, (dim, _) in UNITS.items() if dim == "length")
