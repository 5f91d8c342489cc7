"""The console's listener: what the page shows, kept from the event stream and handed to the web server.

``Hub`` is one more listener of the executive's stream, called in the run's
thread. It keeps every event's record (the log's lines, so a page opened late
or reconnecting sees the whole run), the state ``GET /api/state`` returns, and
in simulation a live view of the world (true pose, people, sounds) taken after
every tick. Open pages subscribe with an asyncio queue of the server's event
loop; the run's thread hands them records with ``call_soon_threadsafe``, so
the two threads share nothing but this hub's lock and those queues (and the
map's geometry, which the server only reads: ``Controls`` asks where a
request's place is free).
"""

from __future__ import annotations

import asyncio
import threading
import time
from collections.abc import Callable
from typing import Any

from missionctl.compiler.fsa import FSA
from missionctl.events import Event
from missionctl.report.record import as_record

#: how often (wall-clock s) the live view of a simulated world is sent to the pages
LIVE_PERIOD = 0.05
#: a sound is drawn for this long (mission s) after it was last heard
SOUND_SHOWN = 2.0

Item = tuple[str, int | None, dict[str, Any]] | None  # (SSE event name, id, data); None ends a stream


class Hub:
    """Listener of one run for its console; thread-safe."""

    def __init__(self, simulated: bool, mission: FSA | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        """``mission`` (the compiled FSA) gives the state before the run's first event: its name, its start
        state and the initial motivations, so a page opened at once sees the mission, not an empty state."""
        self.simulated = simulated
        self._clock = clock
        self._lock = threading.Lock()
        self._records: list[dict[str, Any]] = []
        self._subscribers: dict[asyncio.Queue, asyncio.AbstractEventLoop] = {}
        self._closed = False
        self._last_live = -1e9
        self._heard: dict[int, float] = {}
        self.state: dict[str, Any] = {"t": 0.0, "mission": None, "state": None, "pose": None, "belief": None,
                                      "motivations": {}, "said": [], "outcome": None, "plan": None,
                                      "running": True, "people": [], "sounds": []}
        if mission is not None:
            from missionctl.motivation.vector import MotivationalVector

            self.state.update(mission=mission.name, state=mission.start.name,
                              motivations=MotivationalVector(mission.motivations).decimals())
        self.live: dict[str, Any] | None = None

    # -- the run's thread ----------------------------------------------------------------------------

    def __call__(self, e: Event) -> None:
        record = as_record(e)
        with self._lock:
            self._apply(record)
            self._records.append(record)
            item: Item = ("log", len(self._records) - 1, record)
            subscribers = list(self._subscribers.items())
        for q, loop in subscribers:
            _hand(loop, q, item)

    def _apply(self, r: dict[str, Any]) -> None:
        s, kind = self.state, r["type"]
        s["t"] = max(s["t"], r["t"])
        if kind == "start":
            s["mission"], s["state"], s["motivations"] = r["mission"], r["state"], r["motivations"]
        elif kind == "sample":
            s["state"], s["motivations"] = r["state"], r["motivations"]
            if self.live is None:  # the world's live view is fresher where there is one
                s["belief"] = r["belief"]
                s["pose"] = r["pose"] if self.simulated else None
        elif kind == "transition":
            s["state"] = r["to"]
        elif kind == "say":
            s["said"].append({"t": r["t"], "text": r["text"]})
        elif kind == "plan":
            s["plan"] = {"state": r["state"], "waypoints": [r["start"], *r["waypoints"]]}
        elif kind == "outcome":
            s["outcome"] = r["name"]
        elif kind == "end":
            s["outcome"], s["state"], s["motivations"] = r["outcome"], r["state"], r["motivations"]
            s["running"] = False

    def watch(self, world: Any, force: bool = False) -> None:
        """After a tick of a simulated world: the robot's poses, the people and the sounds, for the map.

        Sent to the pages at most every ``LIVE_PERIOD`` of wall-clock time (or now, with ``force``).
        """
        t = world.t
        sounds = []
        for i, s in enumerate(world.sounds):
            where = world.sound_at(s)
            if where is None:
                continue
            if s.sounding(t):
                self._heard[i] = t
            ago = t - self._heard[i] if i in self._heard else None
            if s.at is not None or (ago is not None and ago <= SOUND_SHOWN):
                sounds.append({"at": [round(where[0], 3), round(where[1], 3)], "level": s.level,
                               "ago": None if ago is None else round(ago, 2)})
        live = {"t": round(t, 3), "pose": _pose(world.true_pose), "belief": _pose(world.odometry_pose),
                "people": [{"name": w.spec.name, "at": [round(w.x, 3), round(w.y, 3)]} for w in world.people],
                "sounds": sounds}
        now = self._clock()
        with self._lock:
            self.live = live
            self.state.update(t=max(self.state["t"], live["t"]), pose=live["pose"], belief=live["belief"],
                              people=live["people"], sounds=sounds)
            if not force and now - self._last_live < LIVE_PERIOD:
                return
            self._last_live = now
            subscribers = list(self._subscribers.items())
        for q, loop in subscribers:
            _hand(loop, q, ("live", None, live))

    def flush(self) -> None:
        """Send the latest live view now (the simulation is held: show where it stopped)."""
        with self._lock:
            live = self.live
            subscribers = list(self._subscribers.items())
        if live is None:
            return
        for q, loop in subscribers:
            _hand(loop, q, ("live", None, live))

    def close(self) -> None:
        """The run is over: every stream ends after what it has been sent."""
        with self._lock:
            self._closed = True
            self.state["running"] = False
            subscribers = list(self._subscribers.items())
            self._subscribers.clear()
        for q, loop in subscribers:
            _hand(loop, q, None)

    # -- the server's event loop ---------------------------------------------------------------------

    def snapshot(self) -> dict[str, Any]:
        """``GET /api/state``: a copy, so the server never reads what the run's thread is writing."""
        with self._lock:
            s = dict(self.state)
            s["said"] = list(s["said"])
            return s

    @property
    def running(self) -> bool:
        with self._lock:
            return bool(self.state["running"])

    def subscribe(self, q: asyncio.Queue, after: int = -1) -> tuple[list[Item], bool]:
        """Register a stream's queue; return the records it missed (ids > ``after``) and whether the run is over."""
        loop = asyncio.get_running_loop()
        with self._lock:
            backlog: list[Item] = [("log", i, r) for i, r in enumerate(self._records) if i > after]
            if self.live is not None:
                backlog.append(("live", None, self.live))
            if not self._closed:
                self._subscribers[q] = loop
            return backlog, self._closed

    def unsubscribe(self, q: asyncio.Queue) -> None:
        with self._lock:
            self._subscribers.pop(q, None)


def _hand(loop: asyncio.AbstractEventLoop, q: asyncio.Queue, item: Item) -> None:
    try:
        loop.call_soon_threadsafe(q.put_nowait, item)
    except RuntimeError:  # the server's loop has closed: nobody is listening any more
        pass


def _pose(p: tuple[float, float, float]) -> list[float]:
    return [round(p[0], 3), round(p[1], 3), round(p[2], 4)]
