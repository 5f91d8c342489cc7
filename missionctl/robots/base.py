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

Pose = tuple[float, float, float]
Point = tuple[float, float]


@dataclass(frozen=True)
class OperatorEvent:
    """A request or button press from a person at the GUI (or the terminal)."""

    kind: str  # "request" | "button"
    name: str  # fax_delivery, fax_loaded, ...
    t: float  # mission time it arrived
    place: Point | None = None  # where a request came from (the requester)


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
    events: list[OperatorEvent] = field(default_factory=list)  # arrived this tick
    localizing: bool = False  # a localization is under way (the belief will jump)
    true_pose: Pose | None = None  # ground truth, where the robot knows it (simulation)


class Robot(ABC):
    """A body the executive can drive: a simulated Nomad 200 or a real one."""

    #: seconds per control cycle (the executive's tick)
    tick: float = 0.1
    #: robot radius in metres (the Nomad 200's is 0.23 m)
    radius: float = 0.23
    #: sonar bearings in the robot frame, rad
    sonar_bearings: tuple[float, ...] = ()

    @abstractmethod
    def sense(self) -> Percepts:
        """Read the sensors and the operator's pending events."""

    @abstractmethod
    def drive(self, vx: float, vy: float) -> None:
        """Move along the world-frame velocity (m/s) the assemblage asks for.

        The robot layer turns it into synchro-drive commands: steer towards the
        vector's direction, translate at its magnitude (clipped to the maximum
        speed, and slowed while the heading is far off).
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

    def localize(self) -> None:
        """Ask for the believed pose to be corrected (operator or map, if any).

        While it is under way ``Percepts.localizing`` is true; a robot that
        cannot localize does nothing.
        """

    def close(self) -> None:
        """Stop and release the robot (idempotent)."""
        self.stop()
