"""Reactions: behaviors that write motivations on a rising edge of a condition.

``on sound_level > 3 and curiosity <= 0.4 { anger += 0.1; }`` runs once each
time its condition turns from false to true, which is how continued clapping
after habituation slowly turns into anger.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable


class EdgeDetector:
    """Remembers each condition's last value and reports rising edges."""

    def __init__(self) -> None:
        self._last: dict[Hashable, bool] = {}

    def rose(self, key: Hashable, value: bool) -> bool:
        """True when ``value`` is true and was false (or unknown) last time."""
        before = self._last.get(key, False)
        self._last[key] = value
        return value and not before

    def forget(self, keys: Callable[[Hashable], bool]) -> None:
        """Drop the memory of some conditions (state-local reactions on leaving a state)."""
        for k in [k for k in self._last if keys(k)]:
            del self._last[k]
