"""The run summary: what ``sim --json`` prints and what batch runs collect."""

from __future__ import annotations

import math
from typing import Any

from missionctl.events import Event

#: a logged belief within a goal's tolerance by this much (m) is within it: positions are logged to the millimetre
_ROUNDING = 2e-3


class Summary:
    """A listener that keeps the transitions, exceptions, speech and the ending of a run.

    Where the truth is known (the simulator), it also keeps every goal the robot believed it reached
    (``arrivals``) and, for a run that ended short of a terminal state, the goals it was still pursuing
    (``pursued``), each with the true distance to the goal and the belief's error: what docs/trials.md
    judges dead reckoning by.
    """

    def __init__(self, scenario: str = "", seed: int | None = None) -> None:
        self.data: dict[str, Any] = {
            "scenario": scenario, "seed": seed, "outcome": None, "sim_time": 0.0, "ticks": 0,
            "transitions": [], "exceptions": [], "said": [], "motivations_final": {}, "pose_error": None,
            "faults": [], "contacts": 0, "outcome_t": None, "arrivals": [], "pursued": [],
        }

    def __call__(self, e: Event) -> None:
        d, t = e.data, round(e.t, 3)
        if e.type == "transition":
            self.data["transitions"].append({"t": t, "from": d["from"], "to": d["to"], "cause": d["cause"]})
        elif e.type == "trigger" and "pose" in d:
            self.data["arrivals"] += [{"t": t, "state": d["state"], **g} for g in _judged(d)
                                      if math.dist(d["belief"][:2], g["goal"]) <= g["tolerance"] + _ROUNDING]
        elif e.type == "exception":
            self.data["exceptions"].append({"t": t, "name": d["name"], "state": d["state"], "target": d["target"]})
        elif e.type == "say":
            self.data["said"].append({"t": t, "text": d["text"]})
        elif e.type == "outcome":
            self.data["outcome_t"] = t
        elif e.type == "fault":
            self.data["faults"].append({"t": t, "kind": d["kind"], "detail": d["detail"]})
        elif e.type == "contact":
            self.data["contacts"] += 1
        elif e.type == "end":
            self.data.update(outcome=d["outcome"], sim_time=d["sim_time"], ticks=d["ticks"],
                             motivations_final=d["motivations"], pose_error=d["pose_error"])
            if self.data["outcome_t"] is None:  # the ending is a terminal state's name, or the timeout
                self.data["outcome_t"] = d["sim_time"]
            if "pose" in d:
                self.data["pursued"] = [{"state": d["state"], **g} for g in _judged(d)]


def _judged(d: dict[str, Any]) -> list[dict[str, Any]]:
    """An event's goals, each with the true distance to it and the belief's error (m)."""
    error = round(math.dist(d["belief"][:2], d["pose"][:2]), 3)
    return [{"goal": g["goal"], "tolerance": g["tolerance"], "distance": round(math.dist(d["pose"][:2], g["goal"]), 3),
             "error": error} for g in d["goals"]]
