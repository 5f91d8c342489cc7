"""The event stream: every change in a run is one typed event, and sinks only listen.

The executive never prints; the JSONL log, the live view, the plots, the
console and the ``--json`` summary are listeners on this one stream. Events
carry values at full precision: how a value is written (to the millimetre, to
four decimals) is the sinks' business (``report.record``), decided in one place.

Each kind of event is a frozen dataclass whose ``kind`` is the log line's
``type``; its fields, in order, are the line's keys (docs/formats.md, "The
log"). A field left ``None`` where the dataclass marks it ``optional`` is not
written at all, so a line says only what the run knew.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

from missionctl.fixedpoint import Exact

Point = tuple[float, float]
Pose = tuple[float, float, float]



def optional() -> Any:
    """A field that is left out of the line when it is ``None``."""
    return field(default=None, metadata={"optional": True})


def written(key: str, default: str) -> Any:
    """A field written under ``key`` in the line: a name Python keeps for itself, or the line's ``kind``."""
    return field(default=default, metadata={"key": key})


#: the mission's own faults, the robot's, and the Ndirect link's (docs/nomad.md, "Faults")
LinkFaultKind = Literal["stray", "checksum", "framing", "link", "watchdog", "late", "nak", "unexpected", "timeout"]
FaultKind = Literal["arithmetic", "plan", "robot"] | LinkFaultKind
OperatorKind = Literal["request", "button", "set", "sound"]


@dataclass(frozen=True)
class Event:
    """An event at mission time ``t`` (s). Subclasses set ``kind``, the log line's ``type``."""

    kind: ClassVar[str] = ""
    t: float

    @property
    def type(self) -> str:
        return self.kind


@dataclass(frozen=True)
class Goal:
    """A goal an ``at_goal`` reads, with its tolerance (m): where the robot believed it arrived."""

    goal: Point
    tolerance: float


@dataclass(frozen=True)
class BlockedPassage:
    """A passage a replan closed: its middle, its width (m), and the door it is, if it is one."""

    at: Point
    width: float
    door: str | None


@dataclass(frozen=True)
class Start(Event):
    """The run's header: the mission, where it starts, and what the plots and tools need to read the rest."""

    kind: ClassVar[str] = "start"
    mission: str = ""
    state: str = ""
    # the scenario's say of the run: its keys are written among the line's own
    about: Mapping[str, Any] = field(default_factory=dict, metadata={"flatten": True})
    source: str = ""
    map: str | None = None
    motivations: Mapping[str, Exact] = field(default_factory=dict)
    ranges: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    thresholds: Mapping[str, list[float]] = field(default_factory=dict)


@dataclass(frozen=True)
class Sample(Event):
    """Every SAMPLE_PERIOD: the true pose (the belief where the truth is unknown), the belief, the motivations."""

    kind: ClassVar[str] = "sample"
    state: str = ""
    pose: Pose = (0.0, 0.0, 0.0)
    belief: Pose = (0.0, 0.0, 0.0)
    motivations: Mapping[str, Exact] = field(default_factory=dict)


@dataclass(frozen=True)
class Write(Event):
    """A write to a motivation, and who wrote it (provenance: ``missionctl why``)."""

    kind: ClassVar[str] = "write"
    name: str = ""
    op: str = "="  # language.ast.AssignOp: "=", "+=", "-="
    before: Exact = Exact(0)
    after: Exact = Exact(0)
    by: str = ""
    source: str | None = None


@dataclass(frozen=True)
class Transition(Event):
    kind: ClassVar[str] = "transition"
    from_: str = written("from", "")
    to: str = ""
    cause: str = ""


@dataclass(frozen=True)
class Trigger(Event):
    """A perceptual trigger that fired, with the values its condition read; where it read an ``at_goal``,
    the goals, the belief and (in simulation) the truth, so the log says whether the robot truly arrived."""

    kind: ClassVar[str] = "trigger"
    name: str = ""
    state: str = ""
    condition: str = ""
    values: Mapping[str, Any] = field(default_factory=dict)
    source: str | None = None
    goals: tuple[Goal, ...] | None = optional()
    belief: Pose | None = optional()
    pose: Pose | None = optional()


@dataclass(frozen=True)
class ExceptionFired(Event):
    """An exception's rising edge and the exception manager's repair: the strategy taken and what it closed."""

    kind: ClassVar[str] = "exception"
    name: str = ""
    state: str = ""
    target: str = ""
    step: int = 0
    blocked: tuple[BlockedPassage, ...] = ()
    failed: tuple[str, ...] = ()
    condition: str = ""
    values: Mapping[str, Any] = field(default_factory=dict)
    source: str | None = None


@dataclass(frozen=True)
class Reaction(Event):
    kind: ClassVar[str] = "reaction"
    label: str = ""
    state: str = ""


@dataclass(frozen=True)
class Say(Event):
    kind: ClassVar[str] = "say"
    text: str = ""
    state: str = ""


@dataclass(frozen=True)
class Outcome(Event):
    kind: ClassVar[str] = "outcome"
    name: str = ""
    state: str = ""


@dataclass(frozen=True)
class Fault(Event):
    """Something went wrong: the mission's arithmetic, a plan, the robot or its link."""

    kind: ClassVar[str] = "fault"
    fault: FaultKind = written("kind", "robot")
    detail: str = ""
    state: str | None = optional()
    source: str | None = optional()


@dataclass(frozen=True)
class Plan(Event):
    kind: ClassVar[str] = "plan"
    state: str = ""
    goal: Point = (0.0, 0.0)
    waypoints: tuple[Point, ...] = ()
    start: Point = (0.0, 0.0)


@dataclass(frozen=True)
class Localized(Event):
    kind: ClassVar[str] = "localized"
    state: str = ""
    belief: Pose = (0.0, 0.0, 0.0)
    by: str | None = optional()


@dataclass(frozen=True)
class Contact(Event):
    """The bumper touched something (one event however long the contact lasts)."""

    kind: ClassVar[str] = "contact"
    state: str = ""
    pose: Pose = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Operator(Event):
    """What a person told the robot, as the mission received it."""

    kind: ClassVar[str] = "operator"
    request: OperatorKind = written("kind", "request")
    name: str = ""
    place: Point | None = optional()
    value: float | None = optional()


#: the outcomes a run gives itself, which no mission may name
TIMEOUT = "timeout"
FAULT = "fault"
RUN_OUTCOMES = {TIMEOUT: "its duration runs out", FAULT: "a run-time fault ends it"}


@dataclass(frozen=True)
class End(Event):
    """The run's ending; where it ended short of a terminal state, the goals it was still pursuing."""

    kind: ClassVar[str] = "end"
    outcome: str = ""
    sim_time: float = field(default=0.0, metadata={"digits": 3})  # the mission time it ended, as ``t``
    ticks: int = 0
    state: str = ""
    motivations: Mapping[str, Exact] = field(default_factory=dict)
    pose_error: float | None = None
    goals: tuple[Goal, ...] | None = optional()
    belief: Pose | None = optional()
    pose: Pose | None = optional()


Listener = Callable[[Event], None]


class EventStream:
    """Fan-out of events to listeners, in subscription order."""

    def __init__(self, listeners: Iterable[Listener] = ()) -> None:
        self._listeners: list[Listener] = list(listeners)

    def emit(self, event: Event) -> None:
        for listener in self._listeners:
            listener(event)
