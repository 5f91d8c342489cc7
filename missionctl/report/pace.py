"""``--realtime``: hold the run back to wall-clock speed, to watch it as it would happen."""

from __future__ import annotations

import time

from missionctl.executive.events import Event


class WallClockPace:
    """A listener that sleeps so that mission time never runs ahead of the wall clock."""

    def __init__(self, factor: float = 1.0) -> None:
        self._t0 = time.monotonic()
        self._factor = factor

    def __call__(self, e: Event) -> None:
        if e.type == "sample":
            ahead = e.t / self._factor - (time.monotonic() - self._t0)
            if ahead > 0:
                time.sleep(ahead)
