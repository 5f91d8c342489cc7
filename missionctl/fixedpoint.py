"""Exact decimals for motivations: values in units of 1e-9, the same in the executive, the timeline and the logs.

A mission's effects and thresholds are decimals (``+= 0.04``, ``> 0.76``), and in
binary floating point 0.5 + 19 x 0.04 is 0.7600000000000001, so whether a
threshold met exactly is passed would be decided by rounding. In fixed point
every decimal with at most nine places is exact, and sums of them are exact.
Effects that are not decimals (``0.5 - 0.5 * cos(...)``) are computed in
floating point and rounded to the nearest 1e-9 once, where they are written; a
value that is not a finite number cannot be: ``fixed`` refuses it.
"""

from __future__ import annotations

import math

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


class Exact(float):
    """A float that stands for an exact decimal (a fixed-point value): the sinks write it as it is, unrounded."""

    __slots__ = ()


def decimal(n: int) -> Exact:
    """The float nearest ``n`` / SCALE, whose shortest repr is the decimal itself (760000000 -> 0.76)."""
    return Exact(n / SCALE)
