"""Sounds the robot hears: claps and calls, with a level that falls with distance and walls.

The paper's robot had a binaural microphone pair and a DSP board giving a
sound's direction and magnitude. Levels are on the mission language's 0..5
scale. The law: a source of level L (its level at 1.25 m) is heard at
distance d through n walls at

    heard = L - log2(max(d, 1.25) / 1.25) - n * WALL_LOSS,   clipped to 0..5,

one level per doubling of distance, which is the free-field inverse-square
law at 6 dB per level (intensity falls 6 dB per doubling). So a clap of
level 4 is heard above 3 only within 2.5 m, and at 2 at 5 m. Bearings are
measured with a Gaussian error of 3 degrees (a two-microphone time-difference
estimate is good to a few degrees near the front). Each occurrence lasts
0.25 s, long enough for a 10 Hz executive to see it at least twice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Point = tuple[float, float]

REFERENCE_DISTANCE = 1.25  # m, where a source's level is its nominal level
WALL_LOSS = 1.0  # levels lost per wall between source and robot
BEARING_SIGMA = math.radians(3.0)
CLAP_LENGTH = 0.25  # s
MAX_LEVEL = 5.0
#: the level the robot assumes a source has when it estimates how far away it is (a clap)
NOMINAL_LEVEL = 4.0


@dataclass(frozen=True)
class Sound:
    """A repeating sound: ``count`` occurrences ``every`` seconds from ``start``, from a person or a point."""

    start: float
    level: float
    every: float = 0.0
    count: int = 1
    source: str | None = None  # a person's name: the sound moves with them (absent person: no sound)
    at: Point | None = None  # or a fixed point
    length: float = CLAP_LENGTH

    def sounding(self, t: float) -> bool:
        """Whether an occurrence is under way at time ``t``."""
        if t < self.start:
            return False
        k = int((t - self.start) // self.every) if self.every > 0 else 0
        return k < self.count and t - (self.start + k * self.every) < self.length


def heard_level(level: float, distance: float, walls: int) -> float:
    """The level at the robot of a source of ``level`` at ``distance`` behind ``walls`` walls (0..5)."""
    falloff = math.log2(max(distance, REFERENCE_DISTANCE) / REFERENCE_DISTANCE)
    return max(0.0, min(MAX_LEVEL, level - falloff - walls * WALL_LOSS))


def estimated_distance(heard: float) -> float:
    """How far the robot guesses a sound is, inverting the law for a source of the nominal level."""
    return REFERENCE_DISTANCE * 2.0 ** max(0.0, NOMINAL_LEVEL - heard)
