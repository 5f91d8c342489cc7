"""The motivational vector: one record of variables the whole run shares, in exact fixed point.

The paper keeps the variables "in a database that resides in the shared memory
of all behaviors": processes, triggers, reactions and state actions all read
and write this one record. Every write is clamped to the variable's range.

Values are integers in units of 1e-9 (``SCALE``), not floats: a mission's
effects and thresholds are decimals (``+= 0.04``, ``> 0.76``), and in binary
floating point 0.5 + 19 x 0.04 is 0.7600000000000001, so whether a threshold
met exactly is passed would be decided by rounding. In fixed point every
decimal with at most nine places is exact, sums of them are exact, and the
executive, the timeline analysis and the logs all read the same integers.
Effects that are not decimals (``0.5 - 0.5 * cos(...)``) are computed in
floating point and rounded to the nearest 1e-9 once, where they are written;
a value that is not a finite number (``1e308 * 10``, ``0 * object_distance(c)``
when nothing is in sight) cannot be written: ``fixed`` refuses it, and the
executive ends the run with a fault at the effect that computed it.
"""

from __future__ import annotations

import math
from typing import Iterable

from missionctl.compiler.fsa import Motivation

#: motivation values are integer multiples of 1 / SCALE
SCALE = 10**9


class NotFinite(ArithmeticError):
    """A value that is not a finite number, where a motivation's fixed-point value is wanted."""


def fixed(x: float) -> int:
    """``x`` to the nearest 1e-9: exact for every decimal with at most nine places (0.76 -> 760000000).

    Every finite float has one (from 2**53 up a float is an integer, and ``x * SCALE`` could overflow);
    an infinity or a NaN has none: NotFinite.
    """
    if abs(x) < 2**53:
        return round(x * SCALE)
    if math.isfinite(x):
        return int(x) * SCALE
    raise NotFinite(f"the value is {x}, not a finite number")


def decimal(n: int) -> float:
    """The float nearest ``n`` / SCALE, whose shortest repr is the decimal itself (760000000 -> 0.76)."""
    return n / SCALE


class MotivationalVector(dict[str, int]):
    """Motivation values by name, in units of 1e-9; ``write`` applies an effect and clamps it.

    It is a plain dict for reading, so compiled conditions read ``M["anger"]``
    at the cost of one dictionary lookup.
    """

    def __init__(self, motivations: Iterable[Motivation]):
        motivations = tuple(motivations)
        super().__init__((m.name, fixed(m.initial)) for m in motivations)
        self.ranges: dict[str, tuple[int, int]] = {m.name: (fixed(m.lo), fixed(m.hi)) for m in motivations}

    def write(self, name: str, op: str, value: int) -> int:
        """Apply ``name op value`` (``+=``, ``-=`` or ``=``, ``value`` in units of 1e-9) and clamp; the new value."""
        if op == "+=":
            value = self[name] + value
        elif op == "-=":
            value = self[name] - value
        lo, hi = self.ranges[name]
        value = lo if value < lo else hi if value > hi else value
        self[name] = value
        return value

    def decimals(self) -> dict[str, float]:
        """Every value as its decimal (what the log and the plots show)."""
        return {k: decimal(v) for k, v in self.items()}
