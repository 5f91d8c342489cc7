"""Map files: the shipped office, and clear errors (with file:line:col) for maps that cannot be used."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point

from missionctl.deliberative.generate import office, office_data
from missionctl.deliberative.loaders import load_map
from missionctl.deliberative.maps import map_from_dict
from missionctl.diagnostics import BadInput
from missionctl.resources import data_dir

OFFICE = data_dir("maps") / "office.yaml"

GOOD = """\
name: tiny
units: {units}
walls:
  - {{points: [[0, 0], [1000, 0], [1000, 600], [0, 600], [0, 0]], thickness: 15}}
obstacles:
  - {{polygon: [[200, 200], [300, 200], [300, 300], [200, 300]]}}
  - {{circle: [700, 300], radius: 30}}
rooms:
  lab: {{polygon: [[600, 0], [1000, 0], [1000, 600], [600, 600]], door: [[600, 100], [600, 200]]}}
places:
  home: [100, 100, 90]
  lab: [800, 500]
"""


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "m.yaml"
    p.write_text(text)
    return p


def errors(path: Path) -> list[str]:
    with pytest.raises(BadInput) as e:
        load_map(path)
    return [d.render() for d in e.value.diagnostics]


def test_office_has_the_places_the_fax_mission_needs() -> None:
    m = load_map(OFFICE)
    needed = {"home", "fax_room", "corridor_w", "corridor_e"} | {f"office_{i}" for i in range(1, 13)}
    assert needed <= set(m.places)
    assert "fax_room" in m.rooms and sum(r.startswith("office_") for r in m.rooms) >= 12
    for room in m.rooms.values():
        (x0, y0), (x1, y1) = room.door
        assert 0.9 <= math.hypot(x1 - x0, y1 - y0) <= 1.0 + 1e-9
    assert m.obstacles  # furniture
    assert m.places["home"].heading is not None


def test_office_file_is_the_generated_office() -> None:
    shipped, generated = load_map(OFFICE), office(14, seed=3)
    assert shipped.solid.symmetric_difference(generated.solid).area < 1e-9
    assert {n: (p.x, p.y) for n, p in shipped.places.items()} == {n: (p.x, p.y) for n, p in generated.places.items()}


def test_units_scale_every_length(tmp_path: Path) -> None:
    m = load_map(write(tmp_path, GOOD.format(units="cm")))
    assert m.name == "tiny"
    assert m.bounds() == pytest.approx((-0.075, -0.075, 10.075, 6.075))
    assert m.point("home") == pytest.approx((1.0, 1.0))
    assert m.places["home"].heading == pytest.approx(math.pi / 2)
    assert m.obstacles[1].area == pytest.approx(math.pi * 0.3**2, rel=0.1)
    assert np.allclose(m.rooms["lab"].door, ((6.0, 1.0), (6.0, 2.0)))


def test_segments_outline_the_solid() -> None:
    m = load_map(OFFICE)
    segs = m.segments()
    assert segs.ndim == 2 and segs.shape[1] == 4 and len(segs) > 100
    mids = (segs[:, :2] + segs[:, 2:]) / 2
    boundary = m.solid.boundary
    assert max(boundary.distance(Point(p)) for p in mids[::7]) < 1e-9
    assert m.segments() is segs  # cached: the simulator casts rays against it every tick


def test_point_takes_names_and_coordinates() -> None:
    m = load_map(OFFICE)
    assert m.point("fax_room") == (m.places["fax_room"].x, m.places["fax_room"].y)
    assert m.point(" 3.5, 4 ") == (3.5, 4.0)
    with pytest.raises(BadInput) as e:
        m.point("fax_rom")
    assert "did you mean 'fax_room'?" in e.value.diagnostics[0].render()
    with pytest.raises(BadInput):
        m.point("3,nan")


@pytest.mark.parametrize("old, new, message, where", [
    ("units: cm", "unit: cm", "unknown key 'unit' in the map", "2:1"),
    ("units: cm", "units: cms", "unknown length unit 'cms'", "2:8"),
    ("thickness: 15}", "thikness: 15}", "unknown key 'thikness' in wall 1", "4:"),
    ("[300, 200], [300, 300]", "[300, 300], [300, 200]", "obstacle 1 crosses itself near (250, 250) cm", "6:"),
    ("radius: 30", "radius: -30", "the radius of obstacle 2 must be positive, got -30", "7:"),
    ("[[600, 100], [600, 200]]", "[[650, 100], [650, 200]]", "the door of room 'lab' is not on the room's outline",
     "9:"),
    ("home: [100, 100, 90]", "home: [0, 100, 90]", "place 'home' at (0, 100) cm is inside a wall", "11:"),
    ("lab: [800, 500]", "lab: [250, 250]", "place 'lab' at (250, 250) cm is inside an obstacle", "12:"),
])
def test_bad_maps_say_what_and_where(tmp_path: Path, old: str, new: str, message: str, where: str) -> None:
    good = GOOD.format(units="cm")
    assert old in good
    rendered = "\n".join(errors(write(tmp_path, good.replace(old, new))))
    assert message in rendered
    assert f"m.yaml:{where}" in rendered
    assert "^" in rendered  # the caret under the offending text


def test_did_you_mean_for_unknown_keys(tmp_path: Path) -> None:
    text = GOOD.format(units="cm").replace("places:", "place:")
    rendered = "\n".join(errors(write(tmp_path, text)))
    assert "unknown key 'place' in the map" in rendered and "did you mean 'places'?" in rendered


def test_walled_up_door(tmp_path: Path) -> None:
    text = GOOD.format(units="cm").replace("walls:\n", "walls:\n  - {points: [[600, 0], [600, 600]], thickness: 15}\n")
    assert any("the door of room 'lab' is walled up" in e for e in errors(write(tmp_path, text)))


def test_broken_yaml_and_empty_files(tmp_path: Path) -> None:
    assert "not valid YAML" in errors(write(tmp_path, "walls: [[0, 0]\nplaces: {"))[0]
    assert "the map file is empty" in errors(write(tmp_path, ""))[0]
    assert "must be a mapping" in errors(write(tmp_path, "- 1\n- 2\n"))[0]
    assert "cannot read map file" in errors(tmp_path / "missing.yaml")[0]


def test_map_from_dict_validates_too() -> None:
    data = office_data(3)
    data["places"]["lost"] = [0.0, 0.0]
    with pytest.raises(BadInput, match="place 'lost' at \\(0, 0\\) is inside a wall"):
        map_from_dict(data)


def test_generated_offices_scale_and_are_deterministic() -> None:
    big = office(160, pillars=True, seed=5)
    assert sum(r.startswith("office_") for r in big.rooms) == 160
    assert np.array_equal(big.segments(), office(160, pillars=True, seed=5).segments())
    assert not np.array_equal(office(20, seed=1).segments(), office(20, seed=2).segments())


def test_a_map_file_read_again_is_the_same_map_until_its_bytes_change(tmp_path: Path) -> None:
    from missionctl.deliberative.planner import planner_for

    path = write(tmp_path, GOOD.format(units="cm"))
    first = load_map(path)
    assert load_map(path) is first and planner_for(load_map(path)) is planner_for(first)  # planned once
    path.write_text(GOOD.format(units="cm").replace("home: [100, 100, 90]", "home: [200, 100, 90]"))  # same size
    moved = load_map(path)
    assert moved is not first and moved.point("home") == pytest.approx((2.0, 1.0))
    path.write_text(GOOD.format(units="cm").replace("units: cm", "units: parsecs"))
    assert errors(path)  # a bad edit is an error, whatever was read before
    path.write_text(GOOD.format(units="cm"))
    assert load_map(path).point("home") == pytest.approx((1.0, 1.0))


def where(folder: Path, line: int, written: str) -> str:
    """``PATH:LINE:COL: error: `` at the first ``written`` on line ``line`` of the map ``write`` wrote."""
    path = folder / "m.yaml"
    return f"{path}:{line}:{path.read_text().splitlines()[line - 1].index(written) + 1}: error: "


@pytest.mark.parametrize("old, new, message", [
    ("[[600, 0], [1000, 0], [1000, 600], [600, 600]]", "[[600, 0], [1000, 600], [1000, 0], [600, 600]]",
     "the outline of room 'lab' crosses itself near (800, 300) cm"),
    ("[[600, 100], [600, 200]]", "[[600, 100]]", "the door of room 'lab' needs at least 2 points, got 1"),
    ("[[600, 100], [600, 200]]", "[[600, 100], [600, x]]", "a coordinate of a point of the door of room 'lab'"),
])
def test_a_rooms_errors_name_the_room_not_its_key(tmp_path: Path, old: str, new: str, message: str) -> None:
    text = GOOD.format(units="cm").replace(old, new)
    (rendered,) = errors(write(tmp_path, text))
    assert rendered.startswith(where(tmp_path, 9, "[600, x]" if "x" in new else new) + message), rendered


def test_a_door_of_no_width_is_refused_where_it_is_written(tmp_path: Path) -> None:
    text = GOOD.format(units="cm").replace("[[600, 100], [600, 200]]", "[[600, 100], [600, 100]]")
    (rendered,) = errors(write(tmp_path, text))
    assert rendered.startswith(where(tmp_path, 9, "[[600, 100], [600, 100]]")
                               + "the door of room 'lab' has no width: both its end points are (600, 100) cm")


def test_a_door_must_lie_along_its_rooms_outline_not_across_a_corner(tmp_path: Path) -> None:
    text = GOOD.format(units="cm").replace("[[600, 100], [600, 200]]", "[[600, 100], [700, 0]]")
    (rendered,) = errors(write(tmp_path, text))
    assert rendered.startswith(where(tmp_path, 9, "[[600, 100], [700, 0]]") + "the door of room 'lab' is not on the "
                               "room's outline: (650, 50) cm is 50 cm from it"), rendered


def _door_along(door: list[list[float]], grow: float) -> list[list[float]]:
    """``door`` with each end moved ``grow`` m outward along it."""
    (x0, y0), (x1, y1) = door
    ux, uy = (x1 - x0) / math.dist((x0, y0), (x1, y1)), (y1 - y0) / math.dist((x0, y0), (x1, y1))
    return [[x0 - grow * ux, y0 - grow * uy], [x1 + grow * ux, y1 + grow * uy]]


@settings(max_examples=25, deadline=None)
@given(rooms=st.integers(1, 12), pillars=st.booleans(), seed=st.integers(0, 2**16), pick=st.integers(0, 100),
       grow=st.floats(0.06, 1.0))
def test_a_door_wider_than_the_gap_in_its_walls_is_refused_with_the_gap_as_hint(
        rooms: int, pillars: bool, seed: int, pick: int, grow: float) -> None:
    data = office_data(rooms, pillars, seed)
    room = sorted(data["rooms"])[pick % len(data["rooms"])]
    gap = data["rooms"][room]["door"]
    xs = [x for x, _ in data["rooms"][room]["polygon"]]
    (x0, _), (x1, _) = sorted(gap)  # the generated doors run along x
    grow = min(grow, x0 - min(xs), max(xs) - x1)  # still along the room's side
    assume(grow > 0.06)
    data["rooms"][room]["door"] = _door_along(gap, grow)
    with pytest.raises(BadInput) as e:
        map_from_dict(data)
    (d,) = e.value.diagnostics
    width = math.dist(*gap)
    assert d.message == (f"the door of room '{room}' is {round(width + 2 * grow, 6):g} m wide, but walls or "
                         f"obstacles cover all but {round(width, 6):g} m of it: the door must be the opening itself")
    assert d.hint is not None
    assert np.allclose(yaml.safe_load(d.hint.removeprefix("the opening is door: ")), gap, atol=1e-6)
    data["rooms"][room]["door"] = _door_along(gap, -width / 4)  # inside the gap: a door
    assert math.dist(*map_from_dict(data).rooms[room].door) == pytest.approx(width / 2)


def test_a_door_over_a_gap_half_closed_by_an_obstacle_is_refused(tmp_path: Path) -> None:
    gapped = GOOD.format(units="cm").replace("walls:\n", "walls:\n  - {points: [[600, 0], [600, 100]]}\n"
                                             "  - {points: [[600, 200], [600, 600]]}\n")
    assert load_map(write(tmp_path, gapped)).rooms["lab"]
    box = "  - {polygon: [[590, 175], [610, 175], [610, 195], [590, 195]]}\n"
    text = gapped.replace("obstacles:\n", "obstacles:\n" + box)
    (rendered,) = errors(write(tmp_path, text))
    assert "the door of room 'lab' is 100 cm wide, but walls or obstacles cover all but 75 cm of it" in rendered
    assert rendered.endswith("the opening is door: [[600, 100], [600, 175]]"), rendered


@pytest.mark.parametrize("old, new, message", [
    ("walls:\n", "bounds: [0, 0, 900, 400]\nwalls:\n",
     "place 'lab' at (800, 500) cm is outside the map: its bounds [0, 0, 900, 400]"),
    ("lab: [800, 500]", "lab: [1800, 500]", "place 'lab' at (1800, 500) cm is outside the map: its walls and "
     "obstacles span x -7.5 cm to 1007.5 cm, y -7.5 cm to 607.5 cm"),
])
def test_a_place_outside_the_map_is_refused_where_it_is_written(tmp_path: Path, old: str, new: str,
                                                                message: str) -> None:
    text = GOOD.format(units="cm").replace(old, new)
    (rendered,) = errors(write(tmp_path, text))
    line = next(n for n, ln in enumerate(text.splitlines(), 1) if ln.startswith("  lab: ["))
    assert rendered.startswith(where(tmp_path, line, "[") + message), rendered


@settings(max_examples=40, deadline=None)
@given(x=st.floats(-3, 13), y=st.floats(-3, 9), bounded=st.booleans())
def test_a_place_is_taken_exactly_where_the_planner_could_stand_on_it(x: float, y: float, bounded: bool) -> None:
    """The map's check and the planner's agree: a place is refused iff it is outside the map or in the solid."""
    data = yaml.safe_load(GOOD.format(units="m").replace("thickness: 15", "thickness: 0.15"))
    data["bounds"] = [-1, -1, 11, 7] if bounded else None
    data = {k: v for k, v in data.items() if v is not None}
    empty = map_from_dict({**data, "places": {}})
    try:
        map_from_dict({**data, "places": {"p": [x, y]}})
        taken = True
    except BadInput:
        taken = False
    assert taken == (empty.obstruction(x, y, 0.0) is None)


GRID = st.tuples(st.integers(0, 2), st.integers(0, 2))


@settings(max_examples=150, deadline=None)
@given(points=st.lists(GRID, min_size=3, max_size=6), as_room=st.booleans())
def test_an_outline_that_is_no_simple_polygon_is_said_in_our_words_not_geos(points: list[tuple[int, int]],
                                                                            as_room: bool) -> None:
    outline = [list(p) for p in points]
    data = ({"rooms": {"r3": {"polygon": outline, "door": [outline[0], [9, 9]]}}} if as_room else
            {"obstacles": [{"polygon": outline}]})
    try:
        map_from_dict(data)
        return
    except BadInput as e:
        messages = [d.message for d in e.diagnostics]
    shape = [m for m in messages if ("outline of room 'r3'" if as_room else "obstacle 1") in m]
    assert shape or as_room, messages  # an obstacle is refused for its outline alone; a room may be for its door
    for m in shape:
        assert not re.search(r"geometry|component|Self-intersection|Ring|\[", m), m
        assert re.search(r"needs at least 3 distinct points|has no area|crosses itself near \(|touches itself near \(",
                         m), m


def test_a_place_no_mission_can_name_is_a_warning_at_its_key(tmp_path):
    """`pi`, `requester` and a keyword mean something else in a mission; `office 3` and `` are no names there."""
    path = tmp_path / "names.yaml"
    path.write_text("name: names\nwalls:\n  - {points: [[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]}\n"
                    "places:\n  pi: [1, 1]\n  'office 3': [2, 2]\n  requester: [3, 3]\n  ok_one: [4, 4]\n"
                    "  state: [5, 5]\n  '': [6, 6]\n  door: [7, 7]\n")  # door(ROOM) is only called: no warning
    fm = load_map(path)
    assert set(fm.places) == {"pi", "office 3", "requester", "ok_one", "state", "", "door"}  # kept: plan --from
    assert [(w.span.line, w.severity, w.message.split(":")[0]) for w in fm.warnings] == [
        (5, "warning", "place 'pi' cannot be named by a mission"),
        (6, "warning", "place 'office 3' is not a name a mission can write"),
        (7, "warning", "place 'requester' cannot be named by a mission"),
        (9, "warning", "place 'state' cannot be named by a mission"),
        (10, "warning", "place '' is not a name a mission can write")]
    assert not load_map(Path(__file__).parents[1] / "maps" / "office.yaml").warnings


def test_an_obstacle_that_only_touches_a_door_leaves_it_open_from_end_to_end():
    """A point of contact split the door's line in two, and the door was refused as narrower than its gap."""
    from shapely.geometry import Polygon

    from missionctl.deliberative.floormap import door_fault

    outline = Polygon([(0, 0), (4, 0), (4, 6), (0, 6)])
    tip = Polygon([(4, 3.0), (5, 2.5), (5, 3.5)])  # a corner on the door's line, off its middle
    assert door_fault(outline, ((4, 1.5), (4, 3.5)), tip) is None
    block = Polygon([(3.9, 3.0), (4.1, 3.0), (4.1, 3.6), (3.9, 3.6)])  # across the door's last 0.5 m
    assert door_fault(outline, ((4, 1.5), (4, 3.5)), block).opening == ((4.0, 1.5), (4.0, 3.0))


def test_a_wall_of_no_length_is_refused_at_its_points(tmp_path):
    """It has no area: the map would show a wall where nothing stands."""
    path = tmp_path / "zero.yaml"
    path.write_text("name: zero\nunits: cm\nwalls:\n  - {points: [[0, 0], [1000, 0], [1000, 1000], [0, 0]]}\n"
                    "  - {points: [[300, 300], [300, 300], [300, 300]]}\n")
    with pytest.raises(BadInput) as e:
        load_map(path)
    [d] = e.value.diagnostics
    assert (d.span.line, d.span.col, d.message) == (5, 14, "wall 2 has no length: all its points are one")
