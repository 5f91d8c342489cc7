"""People in the office: standing at a place or walking a route, and answering the robot when it speaks.

The paper's fax mission needs three kinds: a requester who asks for a fax
(an operator event) and takes it when the robot says it is there, helpers in
the fax room who load the fax and press a button when the robot asks them,
and passers-by who clap to draw its attention (sounds.py). People are
circles the sonar sees and the bumpers feel; they wait rather than walk into
the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Point = tuple[float, float]

PERSON_RADIUS = 0.25
WALK_SPEED = 1.0  # m/s, an unhurried office walk
EARSHOT = 4.0  # m: how far a person hears the robot's voice (and not through walls)
RESPONSE = 10.0  # s from hearing the robot to pressing the button
#: the buttons a helper and a requester press by default (the fax mission's)
HELPER_BUTTON = "fax_loaded"
REQUESTER_BUTTON = "fax_taken"
#: how close (m) a walker keeps to the robot's rim before waiting
_GIVE_WAY = 0.05


@dataclass(frozen=True)
class Person:
    """One person of a scenario, places already resolved to points."""

    name: str
    route: tuple[Point, ...]  # one point: stands there; more: walks them in a loop
    speed: float = WALK_SPEED
    helps: bool = False  # loads the fax when the robot asks within earshot
    picks_up: bool = False  # the requester: takes the fax when the robot says so within earshot
    button: str | None = None  # pressed on answering; default fax_loaded (helps) or fax_taken (picks_up)
    response: float = RESPONSE
    earshot: float = EARSHOT
    present: float = 1.0  # probability (drawn from the seed) that the person is there at all
    listens_for: str | None = None  # answer only speech containing this text (case-insensitive)
    radius: float = PERSON_RADIUS

    @property
    def answer(self) -> str | None:
        """The button this person presses when the robot speaks to them, None if they do not answer."""
        if self.button is not None:
            return self.button
        if self.helps:
            return HELPER_BUTTON
        if self.picks_up:
            return REQUESTER_BUTTON
        return None

    def hears(self, text: str) -> bool:
        """Whether ``text`` is something this person answers to."""
        return self.listens_for is None or self.listens_for.lower() in text.lower()


class Walker:
    """One person during a run: where they are, where they walk next, and whether they were asked."""

    __slots__ = ("spec", "x", "y", "_leg", "asked_at", "answered")

    def __init__(self, spec: Person):
        self.spec = spec
        self.x, self.y = spec.route[0]
        self._leg = 1 % len(spec.route)
        self.asked_at: float | None = None  # when the robot's request was heard (answer pending)
        self.answered = False

    def walk(self, dt: float, robot_x: float, robot_y: float, robot_radius: float) -> None:
        """Walk ``dt`` seconds along the route, waiting while the robot stands in the way."""
        route = self.spec.route
        if len(route) < 2:
            return
        tx, ty = route[self._leg]
        dx, dy = tx - self.x, ty - self.y
        gap = math.hypot(dx, dy)
        step = self.spec.speed * dt
        if gap <= step:
            nx, ny = tx, ty
            self._leg = (self._leg + 1) % len(route)
        else:
            nx, ny = self.x + dx * step / gap, self.y + dy * step / gap
        if math.hypot(nx - robot_x, ny - robot_y) >= robot_radius + self.spec.radius + _GIVE_WAY:
            self.x, self.y = nx, ny
