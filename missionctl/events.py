"""The event stream: every change in a run is one event, and sinks only listen.

The executive never prints; the JSONL log, the live view, the plots and the
``--json`` summary are listeners on this one stream.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol


@dataclass(frozen=True)
class Event:
    """``type`` is one of sample, transition, exception, trigger, reaction, say, outcome, fault, plan, end."""

    t: float
    type: str
    data: dict[str, Any] = field(default_factory=dict)

    def record(self) -> dict[str, Any]:
        """The event as one JSON object (the log line)."""
        return {"t": round(self.t, 3), "type": self.type, **self.data}


class Listener(Protocol):
    def __call__(self, event: Event) -> None: ...


class EventStream:
    """Fan-out of events to listeners, in subscription order."""

    def __init__(self, listeners: list[Listener] | None = None) -> None:
        self._listeners: list[Listener] = list(listeners or [])

    def emit(self, t: float, type: str, **data: Any) -> None:
        event = Event(t, type, data)
        for listener in self._listeners:
            listener(event)
