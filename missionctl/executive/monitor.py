"""The process monitor: is the active plan getting anywhere?

It watches the remaining distance along the current plan (to the current
waypoint, then along the legs still ahead) and answers the percept
``no_progress(window, distance)``: the goal got less than ``distance`` closer
during the last ``window`` seconds. The exception manager then repairs the plan.
"""

from __future__ import annotations

from bisect import bisect_right


class ProcessMonitor:
    """Remaining-distance history of the plan being followed, sampled every tick."""

    def __init__(self) -> None:
        self.reset(0.0)

    def reset(self, t: float) -> None:
        """A new plan (or a repaired one) starts being followed at ``t``."""
        self._t0 = t
        self._times: list[float] = []
        self._remaining: list[float] = []

    def observe(self, t: float, remaining: float) -> None:
        self._times.append(t)
        self._remaining.append(remaining)
        if len(self._times) > 4096:  # keep memory bounded on long plans
            del self._times[:2048], self._remaining[:2048]

    def no_progress(self, t: float, window: float, distance: float) -> bool:
        """True when, over the last ``window`` s of following a plan, it got less than ``distance`` closer."""
        if not self._times or t - self._t0 < window:
            return False
        i = bisect_right(self._times, t - window) - 1
        if i < 0:
            return False
        return self._remaining[i] - self._remaining[-1] < distance
