"""The run summary: what ``sim --json`` prints and what batch runs collect."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from missionctl import events as ev
from missionctl.report.record import as_record

#: a logged belief within a goal's tolerance by this much (m) is within it: positions are logged to the millimetre
_ROUNDING = 2e-3


@dataclass
class RunSummary:
    """A run's transitions, exceptions, speech and ending, as the log has them (rounded as it writes them).

    Where the truth is known (the simulator), it also keeps every goal the robot believed it reached
    (``arrivals``) and, for a run that ended short of a terminal state, the goals it was still pursuing
    (``pursued``), each with the true distance to the goal and the belief's error: what docs/trials.md
    judges dead reckoning by.
    """

    scenario: str = ""
    seed: int | None = None
    outcome: str | None = None
    sim_time: float = 0.0
    ticks: int = 0
    transitions: list[dict[str, Any]] = field(default_factory=list)
    exceptions: list[dict[str, Any]] = field(default_factory=list)
    said: list[dict[str, Any]] = field(default_factory=list)
    motivations_final: dict[str, float] = field(default_factory=dict)
    pose_error: float | None = None
    faults: list[dict[str, Any]] = field(default_factory=list)
    contacts: int = 0
    outcome_t: float | None = None
    arrivals: list[dict[str, Any]] = field(default_factory=list)
    pursued: list[dict[str, Any]] = field(default_factory=list)

    def as_json(self) -> dict[str, Any]:
        """The summary as ``sim --json`` prints it (docs/formats.md)."""
        return dataclasses.asdict(self)


class Summary:
    """A listener that builds a run's ``RunSummary`` from its events."""

    _KEPT = (ev.Transition, ev.Trigger, ev.ExceptionFired, ev.Say, ev.Outcome, ev.Fault, ev.Contact, ev.End)

    def __init__(self, scenario: str = "", seed: int | None = None) -> None:
        self.result = RunSummary(scenario, seed)

    def __call__(self, e: ev.Event) -> None:
        if not isinstance(e, self._KEPT):
            return
        s, d = self.result, as_record(e)
        t = d["t"]
        if isinstance(e, ev.Transition):
            s.transitions.append({"t": t, "from": d["from"], "to": d["to"], "cause": d["cause"]})
        elif isinstance(e, ev.Trigger) and "pose" in d:
            s.arrivals += [{"t": t, "state": d["state"], **g} for g in _judged(d)
                           if math.dist(d["belief"][:2], g["goal"]) <= g["tolerance"] + _ROUNDING]
        elif isinstance(e, ev.ExceptionFired):
            s.exceptions.append({"t": t, "name": d["name"], "state": d["state"], "target": d["target"]})
        elif isinstance(e, ev.Say):
            s.said.append({"t": t, "text": d["text"]})
        elif isinstance(e, ev.Outcome):
            s.outcome_t = t
        elif isinstance(e, ev.Fault):
            s.faults.append({"t": t, "kind": d["kind"], "detail": d["detail"]})
        elif isinstance(e, ev.Contact):
            s.contacts += 1
        elif isinstance(e, ev.End):
            s.outcome, s.sim_time, s.ticks = d["outcome"], d["sim_time"], d["ticks"]
            s.motivations_final, s.pose_error = d["motivations"], d["pose_error"]
            if s.outcome_t is None:  # the ending is a terminal state's name, or the timeout
                s.outcome_t = d["sim_time"]
            if "pose" in d:
                s.pursued = [{"state": d["state"], **g} for g in _judged(d)]


def _judged(d: dict[str, Any]) -> list[dict[str, Any]]:
    """An event's goals, each with the true distance to it and the belief's error (m); a goal not known yet
    (``requester`` before any request said where, logged as null) is none to judge."""
    error = round(math.dist(d["belief"][:2], d["pose"][:2]), 3)
    return [{"goal": g["goal"], "tolerance": g["tolerance"], "distance": round(math.dist(d["pose"][:2], g["goal"]), 3),
             "error": error} for g in d["goals"] if None not in g["goal"]]
