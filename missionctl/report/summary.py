"""The run summary: what ``sim --json`` prints and what batch runs collect."""

from __future__ import annotations

from typing import Any

from missionctl.executive.events import Event


class Summary:
    """A listener that keeps the transitions, exceptions, speech and the ending of a run."""

    def __init__(self, scenario: str = "", seed: int | None = None) -> None:
        self.data: dict[str, Any] = {
            "scenario": scenario, "seed": seed, "outcome": None, "sim_time": 0.0, "ticks": 0,
            "transitions": [], "exceptions": [], "said": [], "motivations_final": {}, "pose_error": None,
            "faults": [], "contacts": 0,
        }

    def __call__(self, e: Event) -> None:
        d, t = e.data, round(e.t, 3)
        if e.type == "transition":
            self.data["transitions"].append({"t": t, "from": d["from"], "to": d["to"], "cause": d["cause"]})
        elif e.type == "exception":
            self.data["exceptions"].append({"t": t, "name": d["name"], "state": d["state"], "target": d["target"]})
        elif e.type == "say":
            self.data["said"].append({"t": t, "text": d["text"]})
        elif e.type == "fault":
            self.data["faults"].append({"t": t, "kind": d["kind"], "detail": d["detail"]})
        elif e.type == "contact":
            self.data["contacts"] += 1
        elif e.type == "end":
            self.data.update(outcome=d["outcome"], sim_time=d["sim_time"], ticks=d["ticks"],
                             motivations_final=d["motivations"], pose_error=d["pose_error"])
