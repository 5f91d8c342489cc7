"""MissionLab overlays (``.ovl``) as floor maps.

An overlay is the map MissionLab's console draws and its simulator drives
in: walls, doors, rooms, named points (``PP StartPlace 17.66 14.86``),
objects, in metres. It is read with ``grammar/overlay.lark`` into the same
document a map file of ours holds (``overlay_document``), every value
carrying its overlay line, and validated by ``maps.map_from_dict`` like any
map: so ``--map marc3f.ovl`` and ``missionctl import marc3f.ovl`` give the
same floor. What has no use in a floor map is reported as a warning at its
line; what cannot be read faithfully is an error. docs/missionlab.md has the
rules.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lark import ParseTree, Token, Tree
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import nearest_points

from missionctl import syntax
from missionctl.deliberative.floormap import DOOR_TOLERANCE, FloorMap, door_fault
from missionctl.deliberative.maps import map_from_dict
from missionctl.diagnostics import BadInput, Diagnostic, Span
from missionctl.yamldoc import Spanned

XY = tuple[float, float]

#: MissionLab's walls are lines; ours need an inside. Flat caps keep every door's width.
WALL_THICKNESS = 0.1
#: coordinates are kept to the micrometre, so a converted map reads back exactly
DECIMALS = 6

_CONTROL = frozenset({"AA", "ATK", "AXIS", "BOUNDARY", "ATTRACTOR", "OBJECT", "BASKET", "BP", "GAP", "LDLC", "OBJ",
                      "OBSTACLE", "PL", "PP", "SP", "WALL", "ROOM", "DOOR", "HALLWAY", "WAYPOINT_FILE"})
_INFO = frozenset({"SCENARIO", "SITE", "ORIGIN", "GLOBAL_REF_POINT", "HEADING", "LOAD_MAP", "HEIGHTMAP",
                   "MISSION_AREA", "SET", "SCALE"})
FORMAT = syntax.Format(
    "overlay", "overlay",
    words={"NUMBER": "a number", "ID": "a name", "QSTRING": "a name in quotes", "FILENAME": "a file name",
           "CONTROL_MEASURES": "'CONTROL MEASURES:'", "OBJ_STYLE": "FIXED, MOVABLE or CONTAINER", "$END": "the end"},
    groups=(("a control measure (WALL, DOOR, ROOM, PP, OBJECT, ...)", _CONTROL),
            ("an info statement (MISSION-AREA, SCENARIO, SITE, ORIGIN, ...)", _INFO)))

#: statements kept in the overlay but of no use in a floor map: why, as the warning says it
_IGNORED = {
    "assembly_area": "a military control measure: MissionLab draws it, its robots do not sense it",
    "attack_position": "a military control measure: MissionLab draws it, its robots do not sense it",
    "axis": "a military control measure: MissionLab draws it, its robots do not sense it",
    "battle_position": "a military control measure: MissionLab draws it, its robots do not sense it",
    "boundary": "a military control measure: MissionLab draws it, its robots do not sense it",
    "ldlc": "a military control measure: MissionLab draws it, its robots do not sense it",
    "objective": "a military control measure: MissionLab draws it, its robots do not sense it",
    "phase_line": "a military control measure: MissionLab draws it, its robots do not sense it",
    "attractor": "a foraging target robots pick up: missionctl's world has none",
    "basket": "a foraging basket: missionctl's world has none",
    "hallway": "missionctl's planner finds the free space from the walls",
    "heading": "a geographic reference (for latitude and longitude): coordinates are metres",
    "global_ref_point": "a geographic reference (for latitude and longitude): coordinates are metres",
    "load_map": "a background picture for the console",
    "heightmap": "terrain heights: missionctl's world is flat",
    "zoom_factor": "a console display setting",
    "scale": "a console display setting",
}
_KEYWORD = {"passage_point": "PP", "starting_point": "SP", "objective": "OBJ (objective)",
            "assembly_area": "AA (assembly area)", "attack_position": "ATK (attack position)",
            "battle_position": "BP (battle position)", "phase_line": "PL (phase line)", "ldlc": "LD/LC",
            "zoom_factor": "SET ZOOM-FACTOR", "mission_area": "MISSION-AREA", "load_map": "LOAD-MAP",
            "waypoint_file": "WAYPOINT-FILE", "global_ref_point": "GLOBAL_REF_POINT"}


@dataclass(frozen=True)
class Statement:
    """One overlay statement: its rule, keyword as written, name, point lists and loose numbers."""

    kind: str
    keyword: str
    span: Span
    name: str | None = None
    lists: tuple[tuple[XY, ...], ...] = ()
    numbers: tuple[float, ...] = ()
    words: tuple[str, ...] = ()

    @property
    def points(self) -> tuple[XY, ...]:
        return tuple(p for pts in self.lists for p in pts)

    @property
    def title(self) -> str:
        """``WALL "Rm 360"``, ``PP StartPlace``: how a warning names it."""
        return f"{_KEYWORD.get(self.kind, self.kind.upper())}" + (f" '{self.name}'" if self.name else "")


@dataclass
class Conversion:
    """An overlay as a map document, with what was left out and where each part came from."""

    document: dict[str, Any]
    warnings: list[Diagnostic]
    sources: dict[tuple[str, Any], str] = field(default_factory=dict)  # (section, key or index) -> "line 12: WALL"
    header: list[str] = field(default_factory=list)  # the overlay's opening comment lines


def read_statements(text: str, path: str) -> list[Statement]:
    """The overlay's statements in file order, ORIGIN applied to every coordinate after it."""
    tree = syntax.parse(FORMAT, text, path)
    origin = (0.0, 0.0)
    out: list[Statement] = []
    errors: list[Diagnostic] = []
    for node in syntax.subtrees(tree):
        keyword = node.children[0]
        assert isinstance(keyword, Token)
        name = None
        lists: list[list[XY]] = []
        numbers: list[float] = []
        words: list[str] = []
        last_was_point = False
        for child in node.children[1:]:
            if isinstance(child, Tree) and child.data == "name":
                name = syntax.unquote(syntax.tokens(child)[0]).rstrip("*")  # a trailing * only hides the label
            elif isinstance(child, Tree) and child.data == "point":
                p = _point(child, origin, path, errors)
                if not last_was_point:
                    lists.append([])
                lists[-1].append(p)
                last_was_point = True
                continue
            elif isinstance(child, Tree) and child.data == "utm":
                errors.append(_utm_error(child, path))
            elif isinstance(child, Token) and child.type == "NUMBER":
                numbers.append(float(child))
            elif isinstance(child, Token) and child.type in ("ID", "QSTRING", "OBJ_STYLE", "FILENAME"):
                words.append(syntax.unquote(child))
            last_was_point = False
        st = Statement(str(node.data), str(keyword), syntax.span(keyword, path), name,
                       tuple(tuple(pts) for pts in lists), tuple(numbers), tuple(words))
        if st.kind == "origin" and len(st.numbers) == 2:
            origin = (st.numbers[0], st.numbers[1])
        out.append(st)
    if errors:
        raise BadInput(errors)
    return out


def _point(node: ParseTree, origin: XY, path: str, errors: list[Diagnostic]) -> XY:
    nums = syntax.tokens(node)
    if len(nums) != 2:
        errors.append(_utm_error(syntax.subtrees(node)[0], path))
        return (0.0, 0.0)
    return (round(float(nums[0]) + origin[0], DECIMALS), round(float(nums[1]) + origin[1], DECIMALS))


def _utm_error(node: ParseTree, path: str) -> Diagnostic:
    tok = syntax.tokens(node)[0]
    return Diagnostic("UTM latitude/longitude coordinates are not supported: missionctl's maps are in metres",
                      syntax.span(tok, path), hint="give the point as x y in metres from the overlay's origin")


def overlay_map(text: str, path: str) -> FloorMap:
    """An overlay's text as a validated FloorMap, with the conversion's warnings on it."""
    conv = convert(text, path)
    return map_from_dict(conv.document, name=Path(path).stem, path=path, warnings=tuple(conv.warnings))


def convert(text: str, path: str) -> Conversion:
    """An overlay as the document of a map file; BadInput for what cannot be read faithfully."""
    statements = read_statements(text, path)
    doc: dict[str, Any] = {"name": Path(path).stem, "units": "m"}
    conv = Conversion(doc, [], header=_header_comments(text))
    ignored: dict[str, list[Statement]] = defaultdict(list)
    heights: list[Statement] = []
    errors: list[Diagnostic] = []
    walls: list[Any] = []
    obstacles: list[Any] = []
    places: dict[str, Statement] = {}
    rooms: list[Statement] = []
    doors: list[Statement] = []
    gaps: list[Statement] = []
    for st in statements:
        if st.kind in ("scenario", "site"):
            doc[st.kind] = Spanned(st.name, st.span)
            conv.sources[(st.kind, None)] = _where(st)
        elif st.kind == "mission_area":
            w, h = st.numbers
            if w <= 0 or h <= 0:
                errors.append(Diagnostic(f"MISSION-AREA must have a positive width and height, got {w:g} x {h:g}",
                                         st.span))
            else:
                doc["bounds"] = Spanned([0.0, 0.0, w, h], st.span)
                conv.sources[("bounds", None)] = _where(st) + f" {w:g} {h:g}"
        elif st.kind == "origin":
            conv.sources[("origin", None)] = f"{_where(st)} {' '.join(f'{n:g}' for n in st.numbers)}"
        elif st.kind == "wall":
            walls.append(Spanned({"points": [list(p) for p in st.points], "thickness": WALL_THICKNESS}, st.span))
            conv.sources[("walls", len(walls) - 1)] = _where(st)
            if st.numbers:
                heights.append(st)
        elif st.kind == "obstacle":
            (x, y), r = st.points[0], st.numbers[0]
            obstacles.append(Spanned({"circle": [x, y], "radius": r}, st.span))
            conv.sources[("obstacles", len(obstacles) - 1)] = _where(st)
            if len(st.numbers) > 1:
                heights.append(st)
        elif st.kind == "object":
            (x, y), diameter = st.points[0], st.numbers[0]
            style, colour = st.words
            obstacles.append(Spanned({"circle": [x, y], "radius": diameter / 2, "class": colour}, st.span))
            conv.sources[("obstacles", len(obstacles) - 1)] = f"{_where(st)} {style} {colour}"
            if style.upper() != "FIXED":
                conv.warnings.append(Diagnostic(
                    f"OBJECT {colour} is {style.upper()} in MissionLab (robots may move it); here it is a fixed "
                    "obstacle", st.span, "warning"))
        elif st.kind == "passage_point":
            if st.name in places:
                conv.warnings.append(Diagnostic(
                    f"PP '{st.name}' is given again (first at line {places[st.name].span.line}): the later one is "
                    "used, as in MissionLab", st.span, "warning"))
                del places[st.name]
            places[st.name or ""] = st
        elif st.kind == "room":
            rooms.append(st)
        elif st.kind == "door":
            doors.append(st)
        elif st.kind == "gap":
            gaps.append(st)
        elif st.kind == "starting_point":
            errors.append(Diagnostic("SP is no longer read by MissionLab itself", st.span,
                                     hint=f"write it as a passage point: PP {st.name} x y"))
        elif st.kind == "waypoint_file":
            errors.append(Diagnostic(f"WAYPOINT-FILE '{st.name}' (another overlay read in here) is not supported",
                                     st.span, hint="copy its statements into this overlay"))
        else:
            ignored[st.kind].append(st)
    if errors:
        raise BadInput(errors)
    order = ("name", "units", "site", "scenario", "bounds")
    conv.document = doc = {k: doc[k] for k in order if k in doc}
    if walls:
        doc["walls"] = walls
    if obstacles:
        doc["obstacles"] = obstacles
    solid = map_from_dict({k: v for k, v in doc.items() if k in ("walls", "obstacles")}, path=path).solid
    places = _places_in(places, doc["bounds"].value if "bounds" in doc else None, solid, conv)
    if places:
        doc["places"] = {}
        for name, st in places.items():
            doc["places"][Spanned(name, st.span)] = Spanned(list(st.points[0]), st.span)
            conv.sources[("places", name)] = _where(st)
    found = _rooms(rooms, doors, gaps, statements, solid, conv)
    if found:
        doc["rooms"] = found
    for kind, sts in ignored.items():
        conv.warnings.append(_ignored_warning(sts, _IGNORED[kind]))
    if heights:
        conv.warnings.append(_ignored_warning(heights, "it is for MissionLab's 3-D view, missionctl's world is 2-D",
                                              noun="the height of a WALL or OBSTACLE"))
    conv.warnings.sort(key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0))
    return conv


def _places_in(places: dict[str, Statement], bounds: list[float] | None, solid: Any,
               conv: Conversion) -> dict[str, Statement]:
    """The PPs inside the map (its MISSION-AREA, else the extent of its walls and obstacles); the others, warned
    about, are left out.

    MissionLab's robot-lab1 puts ``north`` 100 m beyond its 15 x 10 m area, a
    direction for a robot to steer toward; no planned GoTo can reach it.
    """
    if bounds is None and solid.is_empty:
        return places
    x0, y0, x1, y1 = bounds if bounds is not None else solid.bounds
    inside = {n: st for n, st in places.items() if x0 <= st.points[0][0] <= x1 and y0 <= st.points[0][1] <= y1}
    outside = [st for n, st in places.items() if n not in inside]
    if outside:
        area = "MISSION-AREA" if bounds is not None else "extent of the walls and obstacles"
        noun = f"PP '{outside[0].name}'" if len(outside) == 1 else "a PP"
        conv.warnings.append(_ignored_warning(
            outside, f"it is outside the {area} (x {x0:g} to {x1:g}, y {y0:g} to {y1:g}), where no planned GoTo "
            "can reach it; it is left out of the map's places", noun=noun))
    return inside


def _rooms(rooms: list[Statement], doors: list[Statement], gaps: list[Statement], statements: list[Statement],
           solid: Any, conv: Conversion) -> dict[Any, Any]:
    """Each ROOM with a name and a door, as the map's rooms; the others are warnings.

    The door is the first DOOR lying on the room's outline, else the opening a
    Gap marks across it (its width, along the outline). A room with neither,
    or whose opening a wall closes, cannot answer door() and is left out.
    """
    out: dict[Any, Any] = {}
    named: dict[str, Statement] = {}
    used: set[int] = set()  # the DOORs and Gaps some room (kept or not) took as its door
    labelled = [st for st in statements if st.kind == "wall" and st.name]
    for st in rooms:
        pts = list(st.points)
        if len(pts) > 3 and pts[0] == pts[-1]:
            pts = pts[:-1]
        outline = Polygon(pts) if len(pts) >= 3 else None
        if outline is None or not outline.is_valid or outline.area <= 0:
            other = next((p for p in pts if p != pts[0]), pts[0])  # a door of some width: the outline is at fault
            door_stub = [list(pts[0]), list(other)]  # the map's validation reports the outline at this line
            out[Spanned(st.name or f"room_{st.span.line}", st.span)] = Spanned(
                {"polygon": [list(p) for p in pts], "door": door_stub}, st.span)
            continue
        name = st.name or _label(outline, labelled, st, conv)
        near = outline.exterior.buffer(DOOR_TOLERANCE)
        door: tuple[XY, XY] | None = None
        source = ""
        for d in doors:
            ends = (d.points[0], d.points[-1])
            if len(d.points) >= 2 and all(near.covers(Point(e)) for e in ends):
                door, source = ends, f"DOOR at line {d.span.line}"
                used.add(id(d))
                break
        if door is None:
            for g in gaps:
                line = LineString(g.points)
                if g.numbers and line.distance(outline.exterior) <= DOOR_TOLERANCE:
                    door, source = _gap_door(outline, line, g.numbers[0]), f"Gap at line {g.span.line}"
                    used.add(id(g))
                    break
        fault = door_fault(outline, door, solid) if door is not None else None
        if door is None or fault is not None:
            why = ("no DOOR or Gap lies on its outline" if door is None else
                   f"its door ({source}) is closed by a wall" if fault and fault.kind == "walled" else
                   f"its door ({source}) is {math.dist(*door):.2f} m wide but the walls leave "
                   f"{math.dist(*fault.opening):.2f} m of it open" if fault and fault.opening else
                   f"its door ({source}) runs off its outline")
            conv.warnings.append(Diagnostic(
                f"ROOM '{name}' is left out of the map's rooms: {why}, so door() and outside() could not answer",
                st.span, "warning"))
            continue
        if name in named:
            conv.warnings.append(Diagnostic(
                f"ROOM '{name}' is given again (first at line {named[name].span.line}): the later one is used",
                st.span, "warning"))
            out = {k: v for k, v in out.items() if k.value != name}
        named[name] = st
        out[Spanned(name, st.span)] = Spanned({"polygon": [list(p) for p in pts], "door": [list(e) for e in door]},
                                              st.span)
        conv.sources[("rooms", name)] = f"{_where(st)}, door from the {source}"
    spare = [d for d in doors + gaps if id(d) not in used]
    if spare:
        conv.warnings.append(_ignored_warning(sorted(spare, key=lambda d: d.span.line),
                                              "it is on no ROOM's outline (or the room has a DOOR already): "
                                              "missionctl's doors belong to rooms", noun="a DOOR or Gap"))
    return out



def _label(outline: Any, labelled: list[Statement], room: Statement, conv: Conversion) -> str:
    """An unnamed room's name: the one labelled WALL lying along its outline, else room_LINE."""
    near = outline.exterior.buffer(DOOR_TOLERANCE)
    labels = {w.name for w in labelled if len(w.points) >= 2 and near.covers(LineString(w.points))}
    if len(labels) == 1:
        (label,) = labels
        conv.warnings.append(Diagnostic(f"ROOM \"\" is named '{label}' after the labelled WALL along its outline",
                                        room.span, "warning"))
        return str(label)
    name = f"room_{room.span.line}"
    conv.warnings.append(Diagnostic(f"ROOM \"\" is named '{name}' (after its line): no single labelled WALL lies "
                                    "along its outline", room.span, "warning"))
    return name


def _gap_door(outline: Any, gap: Any, width: float) -> tuple[XY, XY]:
    """The opening of ``width`` a Gap marks: centred where it crosses the outline, along that side."""
    ring = outline.exterior
    centre = nearest_points(ring, gap.interpolate(0.5, normalized=True))[0]
    coords = list(ring.coords)
    sides = [(a, b) for a, b in zip(coords, coords[1:])]
    a, b = min(sides, key=lambda side: centre.distance(LineString(side)))
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length
    half = width / 2
    r = DECIMALS
    return ((round(centre.x - ux * half, r), round(centre.y - uy * half, r)),
            (round(centre.x + ux * half, r), round(centre.y + uy * half, r)))


def _where(st: Statement) -> str:
    return f"line {st.span.line}: {st.title}"


def _ignored_warning(sts: list[Statement], why: str, noun: str = "") -> Diagnostic:
    """One warning for every statement of a kind: at the first, with the lines of the others."""
    first = sts[0]
    more = f" ({len(sts)} of them, at lines {_lines(sts)})" if len(sts) > 1 else ""
    return Diagnostic(f"{noun or _KEYWORD.get(first.kind, first.kind.upper())} is not used{more}: {why}",
                      first.span, "warning")


def _lines(sts: list[Statement]) -> str:
    lines = [str(s.span.line) for s in sts]
    return ", ".join(lines) if len(lines) <= 8 else ", ".join(lines[:8]) + ", ..."


def _header_comments(text: str) -> list[str]:
    """The overlay's opening ``--`` comment block (up to its first blank line), without its decoration."""
    out: list[str] = []
    for line in text.splitlines():
        s = line.strip()
        if not s.startswith("--"):
            break
        body = s[2:].strip(" -*\t")
        if body or (out and out[-1]):
            out.append(body)
    while out and not out[-1]:
        out.pop()
    return out
