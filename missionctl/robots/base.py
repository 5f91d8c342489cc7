"""The Robot interface: all the executive knows about the body it drives.

The built-in simulator (``robots.sim``) and the Nomad 200 driver
(``robots.nomad``) both implement it; the executive must not know which one it
talks to. One control cycle is: ``sense()``, then ``drive()`` (and maybe
``say()``), then ``advance()``, which lets one tick pass in simulated or
wall-clock time.

Frames: poses are ``(x, y, theta)`` in the map's frame, metres and radians,
theta counter-clockwise from the x axis. Sonar and sound bearings are in the
robot frame (0 = straight ahead, counter-clockwise positive).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, Protocol

from missionctl.events import OperatorKind, Point, Pose
from missionctl.platform import MAX_SPEED, RADIUS


@dataclass(frozen=True)
class OperatorEvent:
    """What a person tells the robot: at the GUI (the console), the terminal, or a scenario's script.

    ``request`` and ``button`` are tested by the mission's ``request(NAME)`` and
    ``button(NAME)``; ``set`` writes a motivation (MissionLab's sliders) and is
    applied by the executive; ``sound`` is a sound made in a simulated world.
    """

    kind: OperatorKind
    name: str  # fax_delivery, fax_loaded, a motivation's name; "" for a sound
    t: float  # mission time it arrived
    place: Point | None = None  # where a request came from (the requester); where a sound is made
    value: float | None = None  # the motivation's new value (set); the sound's level, 0..5 (sound)

    def record(self) -> dict[str, Any]:
        """The event's fields for the log's ``operator`` line (mission time is the line's own ``t``)."""
        out: dict[str, Any] = {"kind": self.kind, "name": self.name}
        if self.place is not None:
            out["place"] = [round(self.place[0], 3), round(self.place[1], 3)]
        if self.value is not None:
            out["value"] = round(self.value, 4)
        return out


class OperatorInput(Protocol):
    """Where operator events come from (terminal, script, console); the robot polls it once a tick."""

    def poll(self, t: float) -> list[OperatorEvent]:
        """The events that arrived by mission time ``t`` and were not returned before."""


@dataclass(frozen=True)
class Sighting:
    """An object the robot sees (a map object, by its class): the nearest point of it, as distance from the
    robot's centre (m) and bearing in the robot frame (rad)."""

    cls: str
    distance: float
    bearing: float


@dataclass
class Percepts:
    """What the robot knows at the start of one tick."""

    t: float  # mission time, s
    clock: float  # time of day, s since midnight
    pose: Pose  # believed pose (odometry, corrected by localization)
    sonar: tuple[float, ...] = ()  # 16 ranges in m, sonar i at bearing i * 22.5 deg; inf = no echo
    #: the believed pose the sonar readings were measured from (the ring fires slower than the tick, so the
    #: robot may have moved and turned since); None: this tick's ``pose``
    sonar_pose: Pose | None = None
    bumped: bool = False  # any bumper in contact
    sound_level: float = 0.0  # loudest sound this tick, 0..5, 0 when silent
    sound_bearing: float = 0.0  # its bearing, robot frame, rad
    sound_source: Point | None = None  # its estimated world position
    nearest_person: float = float("inf")  # distance to the nearest detected person, m
    objects: tuple[Sighting, ...] = ()  # the map's objects in sight (the simulator's camera; none on the Nomad)
    events: list[OperatorEvent] = field(default_factory=list)  # arrived this tick
    localizing: bool = False  # a localization is under way (the belief will jump)
    true_pose: Pose | None = None  # ground truth, where the robot knows it (simulation)


class Robot(ABC):
    """A body the executive can drive: a simulated Nomad 200 or a real one."""

    #: seconds per control cycle (the executive's tick)
    tick: float = 0.1
    #: robot radius in metres (the Nomad 200's is 0.23 m)
    radius: float = RADIUS
    #: the fastest the robot can translate, m/s (the Nomad 200's, as its drivers set it: robots/synchro.py)
    max_speed: float = MAX_SPEED
    #: sonar bearings in the robot frame, rad
    sonar_bearings: tuple[float, ...] = ()

    @abstractmethod
    def sense(self) -> Percepts:
        """Read the sensors and the operator's pending events."""

    @abstractmethod
    def drive(self, vx: float, vy: float, full_speed: float | None = None) -> None:
        """Move along the world-frame velocity (m/s) the assemblage asks for.

        The robot layer turns it into synchro-drive commands: steer towards the
        vector's direction, translate at its magnitude (clipped to the maximum
        speed, and slowed while the heading is far off). ``full_speed`` is the
        speed of a full-strength command (the drive's base speed): weaker ones
        steer proportionally slower (``synchro.steer_command``).
        """

    @abstractmethod
    def say(self, text: str) -> None:
        """Speak (speech synthesizer on hardware; heard by simulated people)."""

    @abstractmethod
    def stop(self) -> None:
        """Stop all motion now."""

    @abstractmethod
    def advance(self) -> float:
        """Let one tick pass (simulated or wall-clock); return the mission time."""

    def set_pose(self, pose: Pose) -> None:
        """Make ``pose`` the believed pose from now on (MissionLab's SETXYTHETA): the robot is told where it is.

        Only the belief changes; the robot does not move.
        """
        raise NotImplementedError(f"{type(self).__name__} cannot be told its pose")

    def localize(self) -> None:  # noqa: B027 (not abstract: a no-op is right for a robot that cannot localize)
        """Ask for the believed pose to be corrected (operator or map, if any).

        While it is under way ``Percepts.localizing`` is true; a robot that
        cannot localize does nothing.
        """

    def close(self) -> None:
        """Stop and release the robot (idempotent)."""
        self.stop()
