"""Units of the mission language and the YAML files, converted to SI.

Everything inside missionctl is SI (s, m, rad, m/s); units exist only at the
edges, where people write ``10 s``, ``0.5 m`` or ``22.5 deg``.
"""

from __future__ import annotations

import math
import re

#: unit -> (dimension, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "ms": ("duration", 1e-3),
    "s": ("duration", 1.0),
    "min": ("duration", 60.0),
    "h": ("duration", 3600.0),
    "mm": ("length", 1e-3),
    "cm": ("length", 1e-2),
    "m": ("length", 1.0),
    "in": ("length", 0.0254),
    "ft": ("length", 0.3048),
    "deg": ("angle", math.pi / 180.0),
    "rad": ("angle", 1.0),
    "m/s": ("speed", 1.0),
}

_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z/]+)?\s*$")


def to_si(value: float, unit: str) -> float:
    """``value`` in ``unit``, in SI."""
    return value * UNITS[unit][1]


def dimension(unit: str | None) -> str:
    """The dimension of a unit (``number`` for none)."""
    return UNITS[unit][0] if unit else "number"


def parse_quantity(text: str | float | int, expect: str, default_unit: str | None = None) -> float:
    """``"15 s"`` -> 15.0; a bare number takes ``default_unit``.

    Raises ValueError with a sentence saying what was expected.
    """
    if isinstance(text, bool):
        raise ValueError(f"expected a {expect}, got {text!r}")
    if isinstance(text, (int, float)):
        return float(text) * (UNITS[default_unit][1] if default_unit else 1.0)
    m = _QUANTITY.match(str(text))
    if not m:
        raise ValueError(f"expected a {expect} such as {_example(expect)}, got {text!r}")
    value, unit = float(m.group(1)), m.group(2) or default_unit
    if unit is None:
        return value
    if unit not in UNITS:
        raise ValueError(_unknown(unit, expect))
    if UNITS[unit][0] != expect:
        got = UNITS[unit][0]
        raise ValueError(f"expected a {expect} such as {_example(expect)}, got {'an' if got[0] in 'aeiou' else 'a'} "
                         f"{got} ({text!r})")
    return to_si(value, unit)


def parse_clock(text: str) -> float:
    """``"09:00"`` or ``"17:30:15"`` -> seconds since midnight."""
    parts = str(text).split(":")
    try:
        nums = [int(p) for p in parts]
    except ValueError:
        nums = []
    if not 2 <= len(nums) <= 3 or not (0 <= nums[0] < 24 and all(0 <= n < 60 for n in nums[1:])):
        raise ValueError(f"expected a time of day such as \"09:00\", got {text!r}")
    return nums[0] * 3600.0 + nums[1] * 60.0 + (nums[2] if len(nums) == 3 else 0)


def _unknown(unit: str, expect: str) -> str:
    """Why ``unit`` is refused where a ``expect`` is wanted: that dimension's units, and the near one."""
    import difflib

    same = [u for u, (dim, _) in UNITS.items() if dim == expect] or list(UNITS)
    near = [u for u in same if u.lower() == unit.lower()] or difflib.get_close_matches(unit, same, 1)
    kind = f"a {expect}'s units" if expect in {d for d, _ in UNITS.values()} else "units"
    return f"unknown unit {unit!r} ({kind}: {', '.join(same)})" + (f"; did you mean {near[0]!r}?" if near else "")


def _example(dimension_name: str) -> str:
    return {"duration": "'10 s'", "length": "'0.5 m'", "angle": "'22.5 deg'", "speed": "'1.0 m/s'"}.get(
        dimension_name, "1.0")
