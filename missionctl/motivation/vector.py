"""The motivational vector: one record of variables the whole run shares.

The paper keeps the variables "in a database that resides in the shared memory
of all behaviors": processes, triggers, reactions and state actions all read
and write this one record. Every write is clamped to the variable's range.
"""

from __future__ import annotations

from typing import Iterable

from missionctl.compiler.fsa import Motivation


class MotivationalVector(dict[str, float]):
    """Motivation values by name; ``write`` applies an effect and clamps it.

    It is a plain dict for reading, so compiled conditions read ``M["anger"]``
    at the cost of one dictionary lookup.
    """

    def __init__(self, motivations: Iterable[Motivation]):
        motivations = tuple(motivations)
        super().__init__((m.name, m.initial) for m in motivations)
        self.ranges: dict[str, tuple[float, float]] = {m.name: (m.lo, m.hi) for m in motivations}

    def write(self, name: str, op: str, value: float) -> float:
        """Apply ``name op value`` (``+=``, ``-=`` or ``=``) and clamp; return the new value."""
        if op == "+=":
            value = self[name] + value
        elif op == "-=":
            value = self[name] - value
        lo, hi = self.ranges[name]
        value = lo if value < lo else hi if value > hi else float(value)
        self[name] = value
        return value
