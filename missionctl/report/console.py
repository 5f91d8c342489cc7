"""A plain running commentary of a run on stderr: what a person at a real robot wants to see."""

from __future__ import annotations

from collections.abc import Callable

from missionctl.events import Event
from missionctl.report.record import as_record

_SHOWN = ("operator", "transition", "exception", "say", "outcome", "fault", "localized", "end")


class EventEcho:
    """A listener writing one line per notable event."""

    def __init__(self, write: Callable[[str], None]) -> None:
        self._write = write

    def __call__(self, e: Event) -> None:
        if e.type not in _SHOWN:
            return
        d = as_record(e)
        text = {
            "operator": lambda: f"operator: {_told(d)}",
            "transition": lambda: f"{d['from']} -> {d['to']}  ({d['cause']})",
            "exception": lambda: f"exception {d['name']} in {d['state']}: {d['target']}",
            "say": lambda: f'says "{d["text"]}"',
            "outcome": lambda: f"outcome {d['name']}",
            "fault": lambda: f"fault ({d['kind']}): {d['detail']}" + (f" at {d['source']}" if d.get("source") else ""),
            "localized": lambda: f"localized at {d['belief']}",
            "end": lambda: f"end: {d['outcome']}",
        }[e.type]()
        self._write(f"{e.t:8.1f} s  {text}")


def _told(d: dict) -> str:
    """An ``operator`` line as the operator would say it."""
    where = f" ({d['place'][0]}, {d['place'][1]})" if "place" in d else ""
    return {"request": f"request {d['name']}" + (f" from{where}" if where else ""),
            "button": f"press {d['name']}",
            "set": f"set {d['name']} = {d.get('value')}",
            "sound": f"a sound of level {d.get('value')} at{where}"}.get(d["kind"], d["kind"])
