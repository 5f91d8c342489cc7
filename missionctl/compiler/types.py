"""Types of the mission language and the algebra of their units.

Quantities carry a dimension, the exponents of (length, time, angle), so the
compiler can multiply and divide them freely (``0.045 / 10 s * t``) and still
refuse what makes no physical sense: adding a duration to a length, or
comparing a motivation with ``5 s``. Only the dimensions the spec names have
names (number, duration, length, angle, speed); intermediate ones print as
products of them, e.g. ``1/duration``.
"""

from __future__ import annotations

from dataclasses import dataclass

Dims = tuple[int, int, int]  # exponents of length, time, angle


@dataclass(frozen=True)
class Type:
    """A value's type; ``kind`` is quantity, bool, string, point or unknown."""

    kind: str
    dims: Dims = (0, 0, 0)

    @property
    def is_quantity(self) -> bool:
        return self.kind == "quantity"

    @property
    def is_unknown(self) -> bool:
        return self.kind == "unknown"

    def __str__(self) -> str:
        if self.kind != "quantity":
            return self.kind
        if self.dims in _NAMES:
            return _NAMES[self.dims]
        up = [f"{b}^{e}" if e > 1 else b for b, e in zip(_BASES, self.dims) if e > 0]
        down = [f"{b}^{-e}" if e < -1 else b for b, e in zip(_BASES, self.dims) if e < 0]
        return f"{'*'.join(up) or '1'}/{'*'.join(down)}" if down else "*".join(up)


NUMBER = Type("quantity", (0, 0, 0))
LENGTH = Type("quantity", (1, 0, 0))
DURATION = Type("quantity", (0, 1, 0))
ANGLE = Type("quantity", (0, 0, 1))
SPEED = Type("quantity", (1, -1, 0))
BOOL = Type("bool")
STRING = Type("string")
POINT = Type("point")
#: the type of something already reported as wrong: accepted everywhere, so one mistake is one error
UNKNOWN = Type("unknown")

_BASES = ("length", "duration", "angle")
_NAMES: dict[Dims, str] = {NUMBER.dims: "number", LENGTH.dims: "length", DURATION.dims: "duration",
                           ANGLE.dims: "angle", SPEED.dims: "speed"}

#: the dimension names of ``missionctl.units.UNITS`` -> types
BY_NAME: dict[str, Type] = {"number": NUMBER, "length": LENGTH, "duration": DURATION, "angle": ANGLE,
                            "speed": SPEED, "bool": BOOL, "string": STRING, "point": POINT}


def product(a: Type, b: Type) -> Type:
    """``a * b``: number * X = X, length/duration * duration = length, ..."""
    (la, ta, aa), (lb, tb, ab) = a.dims, b.dims
    return Type("quantity", (la + lb, ta + tb, aa + ab))


def quotient(a: Type, b: Type) -> Type:
    """``a / b``: duration / duration = number, length / duration = speed, ..."""
    (la, ta, aa), (lb, tb, ab) = a.dims, b.dims
    return Type("quantity", (la - lb, ta - tb, aa - ab))


def compatible(actual: Type, expected: Type) -> bool:
    """Can a value of ``actual`` stand where ``expected`` is wanted (unknown fits anything)."""
    return actual == expected or actual.is_unknown or expected.is_unknown


def article(t: Type | str) -> str:
    """``a duration``, ``an angle``: for messages."""
    name = str(t)
    return f"an {name}" if name[0] in "aeiou" else f"a {name}"


def example(t: Type) -> str | None:
    """A literal of ``t``, for hints such as "write '10 s'"."""
    return {DURATION: "10 s", LENGTH: "0.5 m", ANGLE: "22.5 deg", SPEED: "1.0 m/s", POINT: "(3 m, 4 m)",
            STRING: '"text"', BOOL: "true"}.get(t)
