"""Where, as people type it: a place of the map, or ``x,y[,heading_deg]`` in metres and degrees.

The CLI's ``--start``, a scenario's robot start and routes, and an operator's
``request NAME from PLACE`` all read this one form here, so they accept the
same texts and refuse the rest (not numbers, numbers that are not finite,
headings beyond any turn a robot makes) with the same words.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Protocol

from missionctl.diagnostics import did_you_mean
from missionctl.events import Pose

#: the form, as messages name it
FORM = "x,y[,heading_deg]"
#: the largest heading a pose may give, in degrees (ten turns: anything more is a typo, not an orientation)
MAX_HEADING_DEG = 3600.0


class Place(Protocol):
    """A named pose of a map (``deliberative.floormap.Place``)."""

    @property
    def pose(self) -> Pose: ...


class PoseError(ValueError):
    """Why a text names no pose; ``hint`` a did-you-mean or the map's places."""

    def __init__(self, message: str, hint: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.hint = hint


def xy_text(point: tuple[float, ...] | list[float]) -> str:
    """A point as messages show it, ``(1.75, 1.80)``: centimetres, or six figures for a number too large to be
    anywhere on a map (``1e+300`` typed by mistake is not printed as its 301 digits)."""
    return "(" + ", ".join(f"{v:.2f}" if abs(v) < 1e9 else f"{v:.6g}" for v in point[:2]) + ")"


def parse_pose(text: str, places: Mapping[str, Place] | None, map_name: str | None = None) -> Pose:
    """``text`` as (x, y, heading in rad): a place (its heading, else 0) or x,y[,heading_deg].

    ``places`` is None when there is no map: then only numbers name a pose.
    """
    name = text.strip()
    if places is not None and name in places:
        return places[name].pose
    shown = name if len(name) <= 60 else name[:60] + "..."
    try:
        x, y, *rest = (float(v) for v in name.split(","))
        if len(rest) > 1:
            raise ValueError
    except ValueError:
        if places is None:
            raise PoseError(f"'{shown}' is not {FORM} (there is no map to look up a place)") from None
        hint = did_you_mean(name, places) or (
            f"places of map '{map_name}': {', '.join(sorted(places))}" if places else None)
        raise PoseError(f"'{shown}' is not a place of map '{map_name}' nor {FORM}", hint) from None
    return checked_pose(x, y, rest[0] if rest else 0.0, shown)


def checked_pose(x: float, y: float, heading_deg: float, shown: str) -> Pose:
    """(x, y, heading in rad) of numbers someone gave (``shown``, as they gave them); PoseError unless finite."""
    if not all(math.isfinite(v) for v in (x, y, heading_deg)):
        raise PoseError(f"x, y and the heading must be finite numbers, got '{shown}'")
    if abs(heading_deg) > MAX_HEADING_DEG:
        raise PoseError(f"a heading of {heading_deg:g} deg: give it within -{MAX_HEADING_DEG:g}..{MAX_HEADING_DEG:g}")
    return (x, y, math.radians(heading_deg))
