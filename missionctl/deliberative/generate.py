"""Generated office floors: double-loaded corridors joined by a cross corridor.

The shipped ``maps/office.yaml`` is ``office_data(14, seed=3)``; the
simulator and the benchmarks use bigger ones (160 rooms). Layout: wings of
offices (3.5 x 4 m) on both sides of a 2 m corridor, stacked north, joined by
a 2 m cross corridor half-way along; wing 0 also holds the charging room
(place ``home``) at its west end and the ``fax_room``. Offices are numbered
along the south side west to east, then back along the north side, wing by
wing, as a person walking the corridor would. Doors are 0.9 to 1.0 m wide.
With ``pillars`` the corridors are 3 m wide with free-standing columns along
their middle, and each office gains a round pillar (holes in free space).
For benchmarks that nobody tuned against: ``doors`` sets the range door
widths are drawn from, ``corridor`` the corridor width, and ``clutter`` adds
that many boxes (bins, chairs) to each office and to each corridor stretch
between two doors, clear of the doors (from a stream of its own, so the
other draws, and so the shipped office, do not change).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from missionctl.deliberative.floormap import FloorMap
from missionctl.deliberative.maps import map_from_dict

ROOM_WIDTH = 3.5
ROOM_DEPTH = 4.0
CORRIDOR = 2.0
CORRIDOR_WITH_PILLARS = 3.0
WALL = 0.15
OUTER_WALL = 0.25
ROOMS_PER_SIDE = 20  # per wing: a 70 m corridor at most


def office(rooms: int, pillars: bool = False, seed: int = 0, **kw: Any) -> FloorMap:
    """A validated office floor with ``rooms`` offices plus the fax room and the charging room."""
    return map_from_dict(office_data(rooms, pillars, seed, **kw), name=f"office{rooms}")


def office_data(rooms: int, pillars: bool = False, seed: int = 0, *, doors: tuple[float, float] = (0.9, 1.0),
                corridor: float | None = None, clutter: int = 0) -> dict[str, Any]:
    """The same floor as a dict shaped like a map file (to write it out as YAML)."""
    if rooms < 1:
        raise ValueError("an office needs at least one room")
    rng = np.random.default_rng(seed)
    mess = np.random.default_rng([seed, 1])
    slots = rooms + 2  # the charging room and the fax room take a slot each
    wings = max(1, math.ceil(slots / (2 * ROOMS_PER_SIDE)))
    cols = max(2, math.ceil(slots / (2 * wings)))
    corridor = corridor or (CORRIDOR_WITH_PILLARS if pillars else CORRIDOR)
    wing_h = 2 * ROOM_DEPTH + corridor
    cross_at = cols // 2  # the cross corridor runs west of this column
    left = [c * ROOM_WIDTH + (CORRIDOR if c >= cross_at else 0.0) for c in range(cols)]
    length = cols * ROOM_WIDTH + CORRIDOR
    cx0, cx1 = cross_at * ROOM_WIDTH, cross_at * ROOM_WIDTH + CORRIDOR
    height = wings * wing_h

    walls: list[dict[str, Any]] = [
        {"points": [[0, 0], [length, 0], [length, height], [0, height], [0, 0]], "thickness": OUTER_WALL}]
    obstacles: list[dict[str, Any]] = []
    room_defs: dict[str, Any] = {}
    places: dict[str, list[float]] = {}
    number = 0
    for w in range(wings):
        y0 = w * wing_h
        ys, yn = y0 + ROOM_DEPTH, y0 + ROOM_DEPTH + corridor  # the corridor's south and north walls
        mid = (ys + yn) / 2
        # The south row from west to east, then the north row back: the numbering order.
        order = [("S", c) for c in range(cols)] + [("N", c) for c in reversed(range(cols))]
        gaps: dict[str, list[tuple[float, float]]] = {"S": [(cx0, cx1)], "N": [(cx0, cx1)]}
        for side, c in order:
            x0 = left[c]
            if w == 0 and (side, c) == ("S", 0):
                name, kind = "charging", "charging"
            elif w == 0 and (side, c) == ("N", cols - 2):
                name, kind = "fax_room", "fax"
            elif number < rooms:
                number += 1
                name, kind = f"office_{number}", "office"
            else:
                continue
            width = round(float(rng.uniform(*doors)), 2)
            hinge_west = bool(rng.integers(2))
            dx0 = x0 + 0.4 if hinge_west else x0 + ROOM_WIDTH - 0.4 - width
            door_x = (round(dx0, 3), round(dx0 + width, 3))
            wall_y = ys if side == "S" else yn
            back_y = y0 if side == "S" else yn + ROOM_DEPTH
            inward = -1.0 if side == "S" else 1.0  # from the door into the room
            gaps[side].append(door_x)
            room_defs[name] = {
                "polygon": _rect(x0, min(wall_y, back_y), x0 + ROOM_WIDTH, max(wall_y, back_y)),
                "door": [[door_x[0], wall_y], [door_x[1], wall_y]],
            }
            obstacles += _furniture(kind, x0, back_y, inward, rng, pillars)
            if kind == "office":
                obstacles += _room_clutter(mess, clutter, x0, wall_y, inward, door_x)
            inside = round(wall_y + inward * (1.6 if kind == "office" else 2.2), 3)
            px = round(x0 + ROOM_WIDTH / 2, 3)
            if kind == "charging":
                places["home"] = [px, inside, 90.0 if side == "S" else -90.0]
            elif kind == "fax":
                places["fax_room"] = [px, inside]
            else:
                places[name] = [px, inside]
        for side, wall_y in (("S", ys), ("N", yn)):
            for a, b in _solid_runs(0.0, length, gaps[side]):
                walls.append({"points": [[a, wall_y], [b, wall_y]], "thickness": WALL})
        for x in sorted(set(left) | {left[c] + ROOM_WIDTH for c in range(cols)}):
            if 0 < x < length:
                walls.append({"points": [[round(x, 3), y0], [round(x, 3), ys]], "thickness": WALL})
                walls.append({"points": [[round(x, 3), yn], [round(x, 3), yn + ROOM_DEPTH]], "thickness": WALL})
        if w > 0:  # the wall between this wing's south rooms and the last wing's north rooms
            for a, b in _solid_runs(0.0, length, [(cx0, cx1)]):
                walls.append({"points": [[a, y0], [b, y0]], "thickness": WALL})
        obstacles += _corridor_clutter(mess, clutter, length, ys, yn, gaps)
        if pillars:
            for x in np.arange(3.0, length - 1.0, 7.0):
                if not cx0 - 0.5 < x < cx1 + 0.5:
                    obstacles.append({"polygon": _rect(x - 0.2, mid - 0.2, x + 0.2, mid + 0.2)})
        if w == 0:
            places["corridor_w"] = [1.0, mid]
            places["corridor_e"] = [round(length - 1.0, 3), mid]
            places["junction"] = [(cx0 + cx1) / 2, mid]
    return {"name": f"office{rooms}", "units": "m", "walls": walls, "obstacles": obstacles,
            "rooms": room_defs, "places": places}


def _furniture(kind: str, x0: float, back_y: float, inward: float, rng: np.random.Generator,
               pillars: bool) -> list[dict[str, Any]]:
    """A room's furniture against its back wall, clear of the door side."""
    y_in = back_y - inward * (WALL / 2 + 0.05)  # the back wall's inner face, plus a gap
    out: list[dict[str, Any]] = []
    if kind == "office":
        w, d = 1.6, 0.8
        dx = float(rng.uniform(0.2, ROOM_WIDTH - w - 0.2))
        out.append({"polygon": _rect(x0 + dx, y_in, x0 + dx + w, y_in - inward * d)})
        if rng.integers(2):  # a cabinet against a side wall
            cx = x0 + WALL / 2 + 0.05 if rng.integers(2) else x0 + ROOM_WIDTH - WALL / 2 - 0.55
            out.append({"polygon": _rect(cx, y_in - inward * 1.2, cx + 0.5, y_in - inward * 2.0)})
        if pillars:
            out.append({"circle": [round(x0 + ROOM_WIDTH / 2 + float(rng.uniform(-0.6, 0.6)), 3),
                                   round(y_in - inward * 1.6, 3)], "radius": 0.2})
    elif kind == "fax":
        out.append({"polygon": _rect(x0 + 1.2, y_in, x0 + 2.2, y_in - inward * 0.6)})  # the fax machine's table
    else:
        out.append({"polygon": _rect(x0 + 1.55, y_in, x0 + 1.95, y_in - inward * 0.3)})  # the charging dock
    return out


def _room_clutter(rng: np.random.Generator, n: int, x0: float, wall_y: float, inward: float,
                  door_x: tuple[float, float]) -> list[dict[str, Any]]:
    """``n`` boxes in the office's half away from its door, clear of the place in its middle."""
    out = []
    east = (door_x[0] + door_x[1]) / 2 < x0 + ROOM_WIDTH / 2  # the door is in the west half
    for _ in range(n):
        size = float(rng.uniform(0.3, 0.5))
        lo, hi = (x0 + ROOM_WIDTH / 2 + 0.7, x0 + ROOM_WIDTH - 0.25 - size) if east else (
            x0 + 0.25, x0 + ROOM_WIDTH / 2 - 0.7 - size)
        cx = float(rng.uniform(lo, max(lo, hi)))
        cy = wall_y + inward * float(rng.uniform(1.0, 1.8))
        out.append({"polygon": _rect(cx, cy, cx + size, cy + inward * size)})
    return out


def _corridor_clutter(rng: np.random.Generator, n: int, length: float, ys: float, yn: float,
                      gaps: dict[str, list[tuple[float, float]]]) -> list[dict[str, Any]]:
    """``n`` bins against the corridor walls between each two doors, never in front of one."""
    out = []
    for side, wall_y, inward in (("S", ys, 1.0), ("N", yn, -1.0)):
        edges = [0.0, *sorted(x for gap in gaps[side] for x in gap), length]
        for a, b in zip(edges[::2], edges[1::2]):  # the solid stretches between openings
            for _ in range(n if b - a > 2.0 else 0):
                size = float(rng.uniform(0.3, 0.45))
                cx = float(rng.uniform(a + 0.5, b - 0.5 - size))
                cy = wall_y + inward * (WALL / 2 + 0.05)
                out.append({"polygon": _rect(cx, cy, cx + size, cy + inward * size)})
    return out


def _rect(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    xa, xb, ya, yb = (float(v) for v in sorted((x0, x1)) + sorted((y0, y1)))
    return [[round(xa, 3), round(ya, 3)], [round(xb, 3), round(ya, 3)], [round(xb, 3), round(yb, 3)],
            [round(xa, 3), round(yb, 3)]]


def _solid_runs(a: float, b: float, gaps: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The stretches of [a, b] outside the gaps: one wall polyline each."""
    runs, x = [], a
    for g0, g1 in sorted(gaps):
        if g0 > x:
            runs.append((round(x, 3), round(g0, 3)))
        x = max(x, g1)
    if x < b:
        runs.append((round(x, 3), round(b, 3)))
    return runs
