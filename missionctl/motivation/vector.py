"""The motivational vector: one record of variables the whole run shares, in exact fixed point.

The paper keeps the variables "in a database that resides in the shared memory
of all behaviors": processes, triggers, reactions and state actions all read
and write this one record. Every write is clamped to the variable's range.

Values are integers in units of 1e-9, not floats (``missionctl.fixedpoint``:
why), so the executive, the timeline analysis and the logs all read the same
exact decimals; a value that is not a finite number (``1e308 * 10``) cannot be
written, and the executive ends the run with a fault at the effect that
computed it.
"""

from __future__ import annotations

from collections.abc import Iterable

from missionctl.compiler.fsa import Motivation
from missionctl.fixedpoint import Exact, decimal, fixed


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

    def decimals(self) -> dict[str, Exact]:
        """Every value as its decimal (what the log and the plots show)."""
        return {k: decimal(v) for k, v in self.items()}
