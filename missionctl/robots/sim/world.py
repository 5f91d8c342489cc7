"""The simulated world: one Nomad 200 in a floor plan with people, sounds, an operator and a clock.

``World`` is usable on its own, below the Robot interface: the software Nomad
(``nomad-sim``) drives it with raw (translation, steering) commands through
``step``, and reads ``sonar()``, ``bumpers()``, ``odometry_pose`` and
``true_pose``. ``SimRobot`` (robot.py) wraps it for the executive.

Every random draw comes from the seed, split into independent streams (sonar,
odometry, presence, hearing, operator), so that how often one part is asked
does not change another's draws: the same seed and the same calls give the
same run, bit for bit.

The sonar ring fires every ``sonar_period`` (0.4 s), not every step; the
readings a caller sees are the latest firing's, and ``sonar_pose`` is the
believed pose they were measured from.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from missionctl.poses import xy_text
from missionctl.robots.base import OperatorEvent, Sighting
from missionctl.robots.localization import MapLocalizer, field_for, odometry_delta
from missionctl.robots.sim import sounds as sound_law
from missionctl.robots.sim.body import BUMPER_TRAVEL, BUMPERS, SynchroBody
from missionctl.robots.sim.camera import CAMERA_RANGE, Camera
from missionctl.robots.sim.grid import SegmentGrid, grid_for, nearest
from missionctl.robots.sim.infrared import RANGE as INFRARED_RANGE
from missionctl.robots.sim.infrared import InfraredRing
from missionctl.robots.sim.noise import Normals
from missionctl.robots.sim.odometry import Odometry, OdometryModel
from missionctl.robots.sim.people import Person, Walker
from missionctl.robots.sim.sonar import BEARINGS, SonarRing
from missionctl.robots.sim.sounds import Sound

if TYPE_CHECKING:
    from missionctl.deliberative.floormap import FloorMap

Pose = tuple[float, float, float]
Point = tuple[float, float]

#: the sonar ring fires every 0.4 s (see docs/simulator.md for why)
SONAR_PERIOD = 0.4
#: how far (m) the robot notices a person it has a line of sight to (its camera's useful range)
PERSON_SENSING = CAMERA_RANGE
#: how far (m, robot and person together) either may move before their line of sight is checked again
SIGHT_RECHECK = 0.2
#: the operator's delay and error when telling the robot where it is (``localization: operator``)
LOCALIZATION_DELAY = 5.0
LOCALIZATION_SIGMA = 0.05  # m, each axis
LOCALIZATION_HEADING_SIGMA = math.radians(1.0)
LOCALIZATION_MODES = ("none", "operator", "map")
#: ``localization: map``: the filter takes a firing once the belief moved this far (m) or turned this much
MAP_UPDATE_MOVE = 0.25
MAP_UPDATE_TURN = math.radians(5.0)
#: ``recover localize`` with the map: the believed position is doubted this much (m) and the robot scans this
#: long (s). Not the heading: standing still, the sonar cannot tell it to better than its 25 deg beam (a wall
#: square to a transducer reads the same across it); the filter recovers it from the track once the robot moves.
MAP_DOUBT_SIGMA = 0.5
MAP_LOCALIZE_TIME = 2.0
#: the filter's estimate replaces the belief only when its particles agree within this (m, rms)
MAP_ADOPT_SPREAD = 0.3


@dataclass(frozen=True)
class ScheduledEvent:
    """An operator event of the scenario: a request (from a place) or a button press, at a mission time."""

    at: float
    kind: Literal["request", "button"]
    name: str
    place: Point | None = None


@dataclass(frozen=True)
class Hearing:
    """The loudest sound at the robot this instant, as its microphones measure it."""

    level: float  # 0..5
    bearing: float  # robot frame, rad, with measurement error
    distance: float  # estimated from the level, m


class World:
    """Time, the robot's body and sensors, people, sounds and the operator, stepped together."""

    def __init__(self, floor_map: FloorMap, start: Pose, *, seed: int = 0,
                 odometry: OdometryModel = OdometryModel(), people: Sequence[Person] = (),
                 sounds: Sequence[Sound] = (), events: Sequence[ScheduledEvent] = (),
                 localization: str = "none", localization_delay: float = LOCALIZATION_DELAY,
                 sonar_period: float = SONAR_PERIOD, noise: bool = True, grid: SegmentGrid | None = None):
        if localization not in LOCALIZATION_MODES:
            raise ValueError(f"localization must be one of {', '.join(LOCALIZATION_MODES)}, got {localization!r}")
        streams = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(5)]
        sonar_rng, odometry_rng, presence_rng, hearing_rng, operator_rng = streams
        self.floor_map = floor_map
        self.grid = grid if grid is not None else grid_for(floor_map)
        self.t = 0.0
        self.body = SynchroBody(*start)
        self.odometry = Odometry(odometry, start, Normals(odometry_rng) if noise else None)
        self.ring = SonarRing(self.grid, Normals(sonar_rng) if noise else None, radius=self.body.radius)
        self.infrared_ring = InfraredRing(self.grid, radius=self.body.radius)
        self.camera = Camera(floor_map.objects, self.grid)
        drawn = presence_rng.random(len(people))
        #: the people who turned up (each scenario person is there with probability ``present``)
        self.people = [Walker(p) for p, u in zip(people, drawn) if u < p.present]
        self._by_name = {w.spec.name: w for w in self.people}
        self._sight: dict[str, tuple[float, float, float, float, bool]] = {}
        self.sounds = tuple(sounds)
        self._events = sorted(events, key=lambda e: e.at)
        self._next_event = 0
        self._pressed: list[OperatorEvent] = []
        self.localization = localization
        self.localization_delay = localization_delay
        self._localize_due: float | None = None
        self._map: MapLocalizer | None = None
        if localization == "map":  # its own stream (the 6th child), so the other five draw as before
            self._map = MapLocalizer(field_for(floor_map), start, seed=np.random.SeedSequence(seed).spawn(6)[5],
                                     radius=self.body.radius)
            self._map_ref = start
        self._hearing = Normals(hearing_rng, block=256)
        self._operator = Normals(operator_rng, block=64)
        self._noise = noise
        # the wall clearance known at a point, so most moves need no geometry at all
        self._known_x, self._known_y = start[0], start[1]
        self._known_clear = self.grid.clearance(start[0], start[1])
        if self._clearance(start[0], start[1]) < 0.0:
            raise ValueError(f"the robot's start {xy_text(start)} overlaps a wall, "
                             "an obstacle or a person")
        # the ring fires at t = 0, then every sonar_period (every step if 0)
        self._sonar_period = sonar_period
        self._next_fire = sonar_period
        #: the believed pose at the instant the ring last fired: where its readings were measured from
        self.sonar_pose: Pose = self.odometry.pose
        self._fire()

    # -- what the world looks like ----------------------------------------------------------------

    @property
    def true_pose(self) -> Pose:
        return self.body.pose

    @property
    def odometry_pose(self) -> Pose:
        """The believed pose: dead reckoning, corrected by localizations."""
        return self.odometry.pose

    @property
    def localizing(self) -> bool:
        return self._localize_due is not None

    def sonar(self) -> tuple[float, ...]:
        """The 16 latest sonar ranges (m from the transducer face; inf = no echo), sonar i at i * 22.5 deg."""
        return self._sonar

    def infrared(self) -> tuple[float, ...]:
        """The 16 latest infrared ranges (m from the rim, whole inches; inf = none within 14 in), sonars' bearings."""
        return self._infrared

    def ranges(self) -> tuple[float, ...]:
        """The sonar ranges with the infrared's merged in where nearer, as the Nomad driver merges them."""
        return self._ranges

    def bumped(self) -> bool:
        """Whether any bumper is pressed (the cheap question, asked every tick)."""
        x, y, _ = self.body.pose
        touch = self.body.radius + BUMPER_TRAVEL
        if self._known_clear - math.hypot(x - self._known_x, y - self._known_y) > touch and all(
                math.hypot(w.x - x, w.y - y) - w.spec.radius > touch for w in self.people):
            return False
        return any(self.bumpers())

    def bumpers(self) -> tuple[bool, ...]:
        """The 20 bumpers, bumper i centred on bearing i * 18 deg of the robot frame."""
        x, y, th = self.body.pose
        touch = self.body.radius + BUMPER_TRAVEL
        contacts: list[tuple[float, float]] = []
        if self._known_clear - math.hypot(x - self._known_x, y - self._known_y) <= touch:
            d, cx, cy = nearest(self.grid.near(x, y), x, y)
            if d <= touch:
                contacts.append((cx, cy))
        for w in self.people:
            gap = math.hypot(w.x - x, w.y - y)
            if gap - w.spec.radius <= touch:
                contacts.append((w.x, w.y))
        pressed = [False] * BUMPERS
        for cx, cy in contacts:
            bearing = math.atan2(cy - y, cx - x) - th
            pressed[round(bearing / (2.0 * math.pi / BUMPERS)) % BUMPERS] = True
        return tuple(pressed)

    def nearest_person(self) -> float:
        """Centre-to-centre distance to the nearest person in sight within ``PERSON_SENSING``, else inf."""
        x, y, _ = self.body.pose
        near = sorted((d, i) for i, w in enumerate(self.people)
                      if (d := math.hypot(w.x - x, w.y - y)) <= PERSON_SENSING)
        for d, i in near:
            if self._in_sight(self.people[i], x, y):
                return d
        return math.inf

    def objects_in_sight(self) -> tuple[Sighting, ...]:
        """The map's objects the camera sees now (camera.py), nearest first."""
        return self.camera.sightings(*self.body.pose)

    def hearing(self) -> Hearing | None:
        """The loudest sound at the robot right now, or None in silence."""
        x, y, th = self.body.pose
        loudest: tuple[float, float, float] | None = None
        for s in self.sounds:
            if not s.sounding(self.t):
                continue
            where = self.sound_at(s)
            if where is None:
                continue
            sx, sy = where
            d = math.hypot(sx - x, sy - y)
            level = sound_law.heard_level(s.level, d, self.grid.entries(x, y, sx, sy) if d > 0 else 0)
            if level > 0.0 and (loudest is None or level > loudest[0]):
                loudest = (level, sx, sy)
        if loudest is None:
            return None
        level, sx, sy = loudest
        error = sound_law.BEARING_SIGMA * self._hearing.scalar() if self._noise else 0.0
        bearing = math.remainder(math.atan2(sy - y, sx - x) - th + error, 2.0 * math.pi)
        return Hearing(level, bearing, sound_law.estimated_distance(level))

    def sound_at(self, s: Sound) -> Point | None:
        """Where a sound comes from now: its point, or its person (None if that person did not turn up)."""
        if s.source is None:
            return s.at
        who = self._by_name.get(s.source)
        return None if who is None else (who.x, who.y)

    # -- what happens in it -----------------------------------------------------------------------

    def step(self, dt: float, trans_v: float, turn_rate: float) -> None:
        """Let ``dt`` seconds pass with the motors commanded to (trans_v m/s, turn_rate rad/s)."""
        ds, dth = self.body.step(dt, trans_v, turn_rate, self._clearance)
        self.odometry.update(ds, dth)
        x, y, th = self.body.pose
        r = self.body.radius
        self.t = t = round(self.t + dt, 9)  # so that ten 0.1 s ticks make exactly 1 s
        for w in self.people:
            w.walk(dt, x, y, r)
            due = w.asked_at + w.spec.response if w.asked_at is not None else None
            if due is not None and t >= due:
                self._answer(w, due)
        if t >= self._next_fire:
            self._fire()
            if self._map is not None:
                self._map_track()
            if self._sonar_period == 0.0:
                self._next_fire = t
            while self._next_fire <= t and self._sonar_period > 0.0:
                self._next_fire = round(self._next_fire + self._sonar_period, 9)
        if self._localize_due is not None and t >= self._localize_due:
            if self._map is not None:
                self._localize_due = None
            else:
                self._operator_localizes()

    def hear(self, text: str) -> None:
        """The robot speaks: people within earshot (and in the same room) who answer to it will respond."""
        x, y, _ = self.body.pose
        for w in self.people:
            if (w.spec.answer is None or w.answered or w.asked_at is not None or not w.spec.hears(text)
                    or not self._within_earshot(w, x, y)):
                continue
            w.asked_at = self.t

    def make_sound(self, at: Point, level: float) -> None:
        """A sound of ``level`` (0..5) made at a point now, once (an operator's click on the console's map)."""
        self.sounds = (*self.sounds, Sound(start=self.t, level=level, at=at))

    def pop_events(self) -> list[OperatorEvent]:
        """Operator events that arrived since the last call (scenario events and people's button presses)."""
        events, i = self._events, self._next_event
        if not self._pressed and (i >= len(events) or events[i].at > self.t + 1e-9):
            return []
        out = self._pressed
        self._pressed = []
        while i < len(events) and events[i].at <= self.t + 1e-9:
            e = events[i]
            out.append(OperatorEvent(e.kind, e.name, e.at, e.place))
            i += 1
        self._next_event = i
        out.sort(key=lambda e: e.t)
        return out

    def localize(self) -> None:
        """Ask the operator where the robot is (``operator``), or doubt the belief and scan (``map``)."""
        if self.localization == "operator" and self._localize_due is None:
            self._localize_due = self.t + self.localization_delay
        elif self._map is not None and self._localize_due is None:
            self._map.relocalize(self.odometry.pose, MAP_DOUBT_SIGMA, 0.0)
            self._map_ref = self.odometry.pose
            self._localize_due = self.t + MAP_LOCALIZE_TIME

    def set_pose(self, pose: Pose) -> None:
        """The robot is told where it is (MissionLab's SETXYTHETA): the belief becomes ``pose``, the body stays."""
        self._believe(pose)
        if self._map is not None:  # the filter starts again from what it was told
            self._map.relocalize(pose, 0.0, 0.0)
            self._map_ref = pose

    # -- inside -----------------------------------------------------------------------------------

    def _clearance(self, x: float, y: float) -> float:
        """Gap between the robot's rim at (x, y) and the nearest wall, obstacle or person (< 0: overlap)."""
        r = self.body.radius
        walls = self._known_clear - math.hypot(x - self._known_x, y - self._known_y)
        if walls < r + BUMPER_TRAVEL:
            walls = self.grid.clearance(x, y)
            self._known_x, self._known_y, self._known_clear = x, y, walls
        gap = walls - r
        for w in self.people:
            g = math.hypot(w.x - x, w.y - y) - w.spec.radius - r
            if g < gap:
                gap = g
        return gap

    def _fire(self) -> None:
        """The sonar ring fires, and the infrared ring is read, from the true pose; the belief is noted."""
        x, y, th = self.body.pose
        people = self._people_circles()
        self.ring.fire(x, y, th, people)
        walls = self._known_clear - math.hypot(x - self._known_x, y - self._known_y)
        if walls < self.body.radius + INFRARED_RANGE:  # a lower bound only: is a wall really that near?
            walls = self.grid.clearance(x, y)
            self._known_x, self._known_y, self._known_clear = x, y, walls
        self.infrared_ring.sense(x, y, th, walls, people)
        self.sonar_pose = self.odometry.pose
        self._sonar = tuple(self.ring.ranges.tolist())
        self._infrared = tuple(self.infrared_ring.ranges.tolist())
        self._ranges = tuple(np.minimum(self.ring.ranges, self.infrared_ring.ranges).tolist())

    def _people_circles(self) -> list[tuple[float, float, float]]:
        return [(w.x, w.y, w.spec.radius) for w in self.people]

    def _in_sight(self, w: Walker, x: float, y: float) -> bool:
        """Line of sight to a person, re-checked only when one of the two has moved ``SIGHT_RECHECK``."""
        seen = self._sight.get(w.spec.name)
        if seen is not None and (abs(seen[0] - x) + abs(seen[1] - y) + abs(seen[2] - w.x) + abs(seen[3] - w.y)
                                 < SIGHT_RECHECK):
            return seen[4]
        visible = self.grid.entries(x, y, w.x, w.y) == 0
        self._sight[w.spec.name] = (x, y, w.x, w.y, visible)
        return visible

    def _within_earshot(self, w: Walker, x: float, y: float) -> bool:
        return (math.hypot(w.x - x, w.y - y) <= w.spec.earshot
                and self.grid.entries(x, y, w.x, w.y) == 0)

    def _answer(self, w: Walker, due: float) -> None:
        """A person asked a while ago answers (at ``due``), if the robot is still there to be handed the fax."""
        x, y, _ = self.body.pose
        w.asked_at = None
        if self._within_earshot(w, x, y):
            w.answered = True
            self._pressed.append(OperatorEvent("button", w.spec.answer or "", due))

    def _map_track(self) -> None:
        """``localization: map``: give the filter this firing if the robot moved, and adopt its estimate if sure."""
        assert self._map is not None
        delta = odometry_delta(self._map_ref, self.odometry.pose)
        if math.hypot(delta[0], delta[1]) < MAP_UPDATE_MOVE and abs(delta[2]) < MAP_UPDATE_TURN \
                and self._localize_due is None:
            return
        estimate = self._map.update(delta, self.ring.ranges, BEARINGS)
        if self._map.spread < MAP_ADOPT_SPREAD:
            self._believe(estimate)
        self._map_ref = self.odometry.pose

    def _operator_localizes(self) -> None:
        x, y, th = self.body.pose
        if self._noise:
            x += LOCALIZATION_SIGMA * self._operator.scalar()
            y += LOCALIZATION_SIGMA * self._operator.scalar()
            th += LOCALIZATION_HEADING_SIGMA * self._operator.scalar()
        self._believe((x, y, math.remainder(th, 2.0 * math.pi)))
        self._localize_due = None

    def _believe(self, pose: Pose) -> None:
        """Replace the belief (a localization); the pose the latest readings were measured from moves with it."""
        fwd, left, turn = odometry_delta(self.odometry.pose, self.sonar_pose)
        self.odometry.reset(pose)
        x, y, th = pose
        c, s = math.cos(th), math.sin(th)
        self.sonar_pose = (x + c * fwd - s * left, y + s * fwd + c * left, math.remainder(th + turn, 2.0 * math.pi))
