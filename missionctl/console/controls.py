"""The operator's controls, made from the mission itself, and the check every page request passes.

One control per ``request(NAME)`` and per ``button(NAME)`` the compiled FSA's
transitions and exceptions consume (``Transition.consumes``); in simulation
also a sound at a point with a level; and a slider per motivation. What the
page posts (``POST /api/event``) becomes an ``OperatorEvent`` only here: a
bad or unknown event is a ``ValueError`` with the reason, and never reaches
the mission. Accepted events wait in ``ConsoleInput`` until the robot's next
poll, the same path the terminal's commands and a scenario's events take.
"""

from __future__ import annotations

import math
import queue
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from missionctl.diagnostics import did_you_mean
from missionctl.robots.base import OperatorEvent, Point

#: the loudest sound there is (the mission language's 0..5 scale)
MAX_LEVEL = 5.0
#: how far outside the map's walls a clicked point may lie (m)
MARGIN = 1.0
#: what each kind of event may carry
_FIELDS = {"request": ("kind", "name", "place"), "press": ("kind", "name"), "sound": ("kind", "at", "level"),
           "set": ("kind", "name", "value")}


@dataclass(frozen=True)
class Controls:
    """What the page may ask of this run: the mission's requests and buttons, its motivations, the map's places."""

    requests: tuple[str, ...]
    buttons: tuple[str, ...]
    motivations: dict[str, tuple[float, float]]  # name -> (lo, hi)
    places: dict[str, Point]
    bounds: tuple[float, float, float, float]
    simulated: bool  # sounds exist only in a simulated world
    #: why a point is no place to stand (``FloorMap.obstruction`` for a disc of radius 0), None where it is
    obstruction: Callable[[float, float, float], str | None] | None = None

    @classmethod
    def of(cls, mission: Any, floor_map: Any, simulated: bool) -> Controls:
        return cls(requests=mission.operator_names("request"), buttons=mission.operator_names("button"),
                   motivations={m.name: (m.lo, m.hi) for m in mission.motivations},
                   places={name: (p.x, p.y) for name, p in floor_map.places.items()},
                   bounds=floor_map.bounds(), simulated=simulated, obstruction=floor_map.obstruction)

    def kinds(self) -> tuple[str, ...]:
        return ("request", "press", "set", "sound") if self.simulated else ("request", "press", "set")

    def describe(self) -> dict[str, Any]:
        """The controls for ``GET /api/mission``."""
        return {"requests": list(self.requests), "buttons": list(self.buttons), "kinds": list(self.kinds()),
                "set": {n: [lo, hi] for n, (lo, hi) in self.motivations.items()},
                "sound": {"level": [0, MAX_LEVEL]} if self.simulated else None}

    # -- the check ---------------------------------------------------------------------------------

    def event(self, data: Any) -> OperatorEvent:
        """The operator event a posted JSON object stands for; ValueError (the reason) if it stands for none."""
        if not isinstance(data, dict):
            raise ValueError(f"expected a JSON object like {{\"kind\": \"press\", \"name\": ...}}, "
                             f"got {type(data).__name__}")
        kind = data.get("kind")
        if kind not in self.kinds():
            hint = did_you_mean(str(kind), self.kinds()) if isinstance(kind, str) else None
            why = "only in simulation" if kind == "sound" else "unknown"
            raise ValueError(f"'kind' {json_text(kind)} is {why}" + (f" ({hint})" if hint else "")
                             + f"; expected one of: {', '.join(self.kinds())}")
        extra = [k for k in data if k not in _FIELDS[kind]]
        if extra:
            raise ValueError(f"a {kind} has no field '{extra[0]}'; its fields: {', '.join(_FIELDS[kind])}")
        if kind == "request":
            name = self._name(data, self.requests, "request")
            place = self._point(data["place"], "place") if data.get("place") is not None else None
            return OperatorEvent("request", name, math.nan, place)
        if kind == "press":
            return OperatorEvent("button", self._name(data, self.buttons, "button"), math.nan)
        if kind == "set":
            name = self._name(data, tuple(self.motivations), "motivation")
            lo, hi = self.motivations[name]
            value = _number(data.get("value"), "value")
            if not lo <= value <= hi:
                raise ValueError(f"{name} ranges {lo:g} .. {hi:g}, got {value:g}")
            return OperatorEvent("set", name, math.nan, value=value)
        if "at" not in data:
            raise ValueError("a sound needs 'at': [x, y] in metres or a place of the map")
        at = self._point(data["at"], "at")
        level = _number(data.get("level"), "level")
        if not 0 < level <= MAX_LEVEL:
            raise ValueError(f"a sound's level is above 0 and at most {MAX_LEVEL:g}, got {level:g}")
        return OperatorEvent("sound", "", math.nan, at, level)

    def _name(self, data: dict[str, Any], known: tuple[str, ...], what: str) -> str:
        name = data.get("name")
        if not isinstance(name, str) or not name:
            raise ValueError(f"a {data['kind']} needs 'name': one of the mission's {what}s")
        if name not in known:
            hint = did_you_mean(name, known)
            listed = f"the mission's {what}s: {', '.join(known)}" if known else f"the mission has no {what}s"
            raise ValueError(f"unknown {what} '{name}'" + (f" ({hint})" if hint else "") + f"; {listed}")
        return name

    def _point(self, value: Any, what: str) -> Point:
        if isinstance(value, str):
            if value in self.places:
                return self.places[value]
            hint = did_you_mean(value, self.places)
            raise ValueError(f"'{what}': '{value}' is not a place of the map" + (f" ({hint})" if hint else ""))
        if not (isinstance(value, list) and len(value) == 2):
            raise ValueError(f"'{what}' is a place of the map or [x, y] in metres, got {json_text(value)}")
        x, y = (_number(v, what) for v in value)
        x0, y0, x1, y1 = self.bounds
        if not (x0 - MARGIN <= x <= x1 + MARGIN and y0 - MARGIN <= y <= y1 + MARGIN):
            raise ValueError(f"'{what}' ({x:g}, {y:g}) is off the map ({x0:g} .. {x1:g}, {y0:g} .. {y1:g})")
        why = self.obstruction(x, y, 0.0) if self.obstruction is not None and what == "place" else None
        if why is not None:  # a request comes from where someone stands, on the map: as a scenario's or a file's
            raise ValueError(f"'{what}' ({x:g}, {y:g}) cannot be reached: {why}")
        return (x, y)


def _number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"'{what}' must be a number, got {json_text(value)}")
    return float(value)


def json_text(value: Any) -> str:
    """A value as the JSON it came as, for messages."""
    import json

    return json.dumps(value)[:60]


class ConsoleInput:
    """The console's operator events, from the web server's thread to the robot's (an ``OperatorInput``)."""

    def __init__(self) -> None:
        self._queue: queue.SimpleQueue[OperatorEvent] = queue.SimpleQueue()

    def put(self, event: OperatorEvent) -> None:
        """Any thread: the event reaches the mission at the robot's next tick."""
        self._queue.put(event)

    def poll(self, t: float) -> list[OperatorEvent]:
        """The robot's thread: everything put since the last poll, arrived at mission time ``t``."""
        out = []
        while True:
            try:
                out.append(replace(self._queue.get_nowait(), t=t))
            except queue.Empty:
                return out
