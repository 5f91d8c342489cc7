"""MissionLab overlays (.ovl) as maps: every construct of the grammar, broken overlays, the import, `missionctl map`.

The overlays here are small ones of our own (tests/data/missionlab/, and text
in the tests). MissionLab's own examples are read too when they are at hand:
$MISSIONLAB_EXAMPLES, by default the team's shared copy; those tests skip
when it is not there.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import pytest
import test_broken as broken_corpus
import yaml
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString

from missionctl import syntax
from missionctl.cli import main
from missionctl.deliberative.floormap import FloorMap
from missionctl.deliberative.loaders import load_map
from missionctl.deliberative.places import door, outside
from missionctl.deliberative.planner import plan_between
from missionctl.diagnostics import BadInput
from missionctl.missionlab.convert import import_file
from missionctl.resources import data_dir

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "missionlab"
LAB = DATA / "lab.ovl"
EXAMPLES = Path(os.environ.get("MISSIONLAB_EXAMPLES", "/work/shared/missionlab/examples"))
needs_examples = pytest.mark.skipif(not (EXAMPLES / "marc3f.ovl").is_file(),
                                    reason="MissionLab's examples are not here (set MISSIONLAB_EXAMPLES)")


def overlay(tmp_path: Path, measures: str, info: str = "MISSION-AREA 20 10") -> Path:
    """A small overlay: one room with a door on a corridor wall, a place in it, plus ``measures``."""
    p = tmp_path / "t.ovl"
    p.write_text(f"""{info}
CONTROL MEASURES:
WALL "" 0 0 20 0 20 10 0 10 0 0
WALL "" 0 4 3 4
WALL "" 4 4 8 4
WALL "" 8 0 8 4
ROOM Lab 0 0 8 0 8 4 0 4
DOOR "" 3 4 4 4
PP base 2 2
{measures}
""")
    return p


def load(path: Path) -> FloorMap:
    return load_map(path)


def warnings(fm: FloorMap) -> list[str]:
    return [f"{d.span.line}: {d.message}" for d in fm.warnings]


def error(path: Path) -> str:
    with pytest.raises(BadInput) as e:
        load_map(path)
    return "\n".join(d.render() for d in e.value.diagnostics)


# ---------------------------------------------------------------- every construct, used or reported
def _used_place(fm: FloorMap) -> bool:
    return fm.places["spot"].x == 5 and fm.places["spot"].y == 8


IGNORED = [  # (statement, the words of its warning)
    ("AA alpha 1 6 2 6 2 7 0.5", "AA (assembly area) is not used"),
    ("ATK bravo 1 6 2 7", "ATK (attack position) is not used"),
    ("AXIS charlie 1 6 5 6 0.3", "AXIS is not used"),
    ("BP delta 1 6 2 7 1.0", "BP (battle position) is not used"),
    ('Boundary "zone" 1 6 9 6 9 9', "BOUNDARY is not used"),
    ("LDLC echo 1 6 9 6", "LD/LC is not used"),
    ("LD/LC foxtrot 1 7 9 7", "LD/LC is not used"),
    ('Obj "" 4 4 0.6', "OBJ (objective) is not used"),
    ("PL golf 1 8 9 8", "PL (phase line) is not used"),
    ("ATTRACTOR 5 6 0.3", "ATTRACTOR is not used"),
    ("BASKET 5 7", "BASKET is not used"),
    ("HALLWAY hall* CENTERLINE 0 5 20 5 WIDTH 2 EXTENTS 0 4 20 4 20 6 0 6", "HALLWAY is not used"),
    ("WALL \"\" 10 6 12 6 2.5", "the height of a WALL or OBSTACLE is not used"),
    ("OBSTACLE 15 7 0.4 1.2", "the height of a WALL or OBSTACLE is not used"),
    ('Gap "" 14 6.2 14 5.8 1.0', "a DOOR or Gap is not used"),
    ('DOOR "" 14 9 15 9', "a DOOR or Gap is not used"),
    ("OBJECT 16 8 0.5 MOVABLE orange", "OBJECT orange is MOVABLE in MissionLab"),
    ("OBJECT 16 6 0.5 CONTAINER green", "OBJECT green is CONTAINER in MissionLab"),
]
IGNORED_INFO = [
    ("HEADING 90", "HEADING is not used"),
    ("GLOBAL_REF_POINT 33.77 -84.39", "GLOBAL_REF_POINT is not used"),
    ("LOAD-MAP campus", "LOAD-MAP is not used"),
    ("HEIGHTMAP terrain.pgm 0 0 10 10", "HEIGHTMAP is not used"),
    ("SET ZOOM-FACTOR 50", "SET ZOOM-FACTOR is not used"),
    ("SCALE 100", "SCALE is not used"),
]


@pytest.mark.parametrize("statement,words", IGNORED, ids=[s.split()[0] for s, _ in IGNORED])
def test_a_control_measure_with_no_use_in_a_map_is_a_warning_at_its_line(tmp_path: Path, statement: str,
                                                                         words: str) -> None:
    fm = load(overlay(tmp_path, statement))
    assert any(w.startswith(f"10: {words}") for w in warnings(fm)), warnings(fm)
    assert set(fm.places) == {"base"} and set(fm.rooms) == {"Lab"}  # and the rest of the map is read


@pytest.mark.parametrize("statement,words", IGNORED_INFO, ids=[s.split()[0] for s, _ in IGNORED_INFO])
def test_an_info_statement_with_no_use_in_a_map_is_a_warning_at_its_line(tmp_path: Path, statement: str,
                                                                         words: str) -> None:
    fm = load(overlay(tmp_path, "", info=f"MISSION-AREA 20 10\n{statement}"))
    assert any(w.startswith(f"2: {words}") for w in warnings(fm)), warnings(fm)


def test_used_constructs_become_the_maps_walls_rooms_doors_places_objects_and_bounds() -> None:
    fm = load(LAB)
    assert (fm.name, fm.site, fm.scenario) == ("lab", "missionctl test lab", "LabTests")  # SITE, SCENARIO
    assert fm.bounds() == (0.0, 0.0, 12.0, 8.0)  # MISSION-AREA
    assert (fm.places["StartPlace"].x, fm.places["StartPlace"].y) == (2.5, 2.0)  # PP, ORIGIN 1 0.5, star dropped
    assert set(fm.places) == {"StartPlace", "Desk", "Bench", "Shelf"}
    assert len(fm.walls) == 8  # WALL
    assert [o.cls for o in fm.objects] == ["Purple"] and len(fm.obstacles) == 2  # OBJECT (a class), OBSTACLE
    purple = fm.objects[0].polygon
    assert purple.contains(purple.centroid) and abs(math.sqrt(purple.area / math.pi) - 0.3) < 0.02  # diameter 0.6
    assert set(fm.rooms) == {"West Lab", "East Lab", "Store"}  # ROOM; "" named after its labelled wall
    assert fm.rooms["West Lab"].door == ((2.5, 3.5), (3.5, 3.5))  # DOOR on its outline
    (a, b), (c, d) = fm.rooms["East Lab"].door  # a Gap's opening: 1.0 m wide, centred where it crosses
    assert sorted([a, c]) == [7.5, 8.5] and b == d == 3.5
    assert door(fm, "Store") == (5.5, 4.5) and outside(fm, "Store", 1.0) == (5.5, 3.5)
    assert [w for w in warnings(fm)] == ["25: ROOM \"\" is named 'East Lab' after the labelled WALL along its "
                                         "outline"]


def test_keywords_are_read_in_any_case_and_comments_anywhere(tmp_path: Path) -> None:
    p = tmp_path / "c.ovl"
    p.write_text("mission-area 10 10 -- the world\nControl Measures:\nwall \"\" 0 0 10 0 -- a wall\n"
                 "pp Spot* 5 5 -- a place\n--PP Commented 1 1\n")
    fm = load(p)
    assert set(fm.places) == {"Spot"} and len(fm.walls) == 1


def test_a_place_given_twice_is_the_later_one_with_a_warning(tmp_path: Path) -> None:
    fm = load(overlay(tmp_path, "PP spot 1 8\nPP spot 5 8"))
    assert _used_place(fm)
    assert any(w.startswith("11: PP 'spot' is given again (first at line 10)") for w in warnings(fm))


def test_a_room_without_a_door_or_with_its_door_walled_up_is_left_out_with_a_warning(tmp_path: Path) -> None:
    fm = load(overlay(tmp_path, 'ROOM Closet 12 6 14 6 14 8 12 8\n'
                                'ROOM Vault 15 6 17 6 17 8 15 8\nGap "" 16 6.2 16 5.8 1.0\nWALL "" 15 6 17 6'))
    assert set(fm.rooms) == {"Lab"}
    assert any(w.startswith("10: ROOM 'Closet' is left out of the map's rooms: no DOOR or Gap") for w in warnings(fm))
    assert any(w.startswith("11: ROOM 'Vault' is left out") and "closed by a wall" in w for w in warnings(fm))


def test_a_room_whose_door_is_wider_than_the_gap_in_its_wall_is_left_out_with_a_warning(tmp_path: Path) -> None:
    path = overlay(tmp_path, "")
    path.write_text(path.read_text().replace('DOOR "" 3 4 4 4', 'DOOR "" 2.5 4 4.5 4'))
    fm = load(path)
    assert fm.rooms == {}
    assert "7: ROOM 'Lab' is left out of the map's rooms: its door (DOOR at line 8) is 2.00 m wide but the walls " \
           "leave 1.00 m of it open, so door() and outside() could not answer" in warnings(fm)


def test_a_pp_outside_the_mission_area_is_left_out_of_the_places_with_a_warning(tmp_path: Path) -> None:
    fm = load(overlay(tmp_path, "PP far 3 100\nPP spot 5 8"))
    assert set(fm.places) == {"base", "spot"}
    assert "10: PP 'far' is not used: it is outside the MISSION-AREA (x 0 to 20, y 0 to 10), where no planned GoTo " \
           "can reach it; it is left out of the map's places" in warnings(fm)
    path = overlay(tmp_path, "PP far 3 100\nPP spot 5 8", info="ORIGIN 0 0")  # no MISSION-AREA: the walls' extent
    assert set(load(path).places) == {"base", "spot"}


@needs_examples
def test_robot_lab1s_compass_points_100_m_off_are_warned_about_not_refused() -> None:
    fm = load(EXAMPLES / "robot-lab1.ovl")
    assert {"north", "south", "east", "west"}.isdisjoint(fm.places) and {"StartPlace", "NearDoor"} <= set(fm.places)
    assert any(w.startswith("34: a PP is not used (4 of them, at lines 34, 35, 36, 37)") for w in warnings(fm))


def test_every_rule_of_the_overlay_grammar_is_covered_by_these_tests() -> None:
    """A rule added to grammar/overlay.lark needs a decision (used, warned, error) and a test here."""
    rules = {r.origin.name for r in syntax._parser("overlay").rules if not str(r.origin.name).startswith("_")}
    statements = {"control_measure", "info_statement", "start", "name", "point"}
    tested = {"assembly_area", "attack_position", "axis", "battle_position", "boundary", "ldlc", "objective",
              "phase_line", "attractor", "basket", "hallway", "gap", "door", "object", "obstacle", "wall", "room",
              "passage_point", "heading", "global_ref_point", "load_map", "heightmap", "zoom_factor", "scale",
              "mission_area", "scenario", "site", "origin", "starting_point", "waypoint_file", "utm"}
    assert rules - statements == tested


# ---------------------------------------------------------------- broken overlays: file:line:col, exit 1
BROKEN = sorted((DATA / "broken").glob("*.ovl"))


def expectations(path: Path) -> list[tuple[int, int, str]]:
    return broken_corpus.expectations(path, comment="--")


@pytest.mark.parametrize("path", BROKEN, ids=[p.stem for p in BROKEN])
def test_a_broken_overlay_is_reported_where_it_is_wrong(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    shown = str(path.relative_to(ROOT))
    result = CliRunner().invoke(main, ["map", shown])
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    (line, col, message), = expectations(path)
    lines = result.output.splitlines()
    at = [i for i, ln in enumerate(lines) if ln.startswith(f"{shown}:{line}:{col}: error: ")]
    assert at and message in lines[at[0]], f"expected {shown}:{line}:{col}: ...{message}\ngot:\n{result.output}"
    assert lines[at[0] + 2].strip().startswith("^"), result.output  # the source line, then the caret


def test_the_broken_corpus_has_a_case_for_each_kind_of_mistake() -> None:
    assert len(BROKEN) >= 15 and all(len(expectations(p)) == 1 for p in BROKEN)


# ---------------------------------------------------------------- import: the same floor, either way
def same_floor(a: FloorMap, b: FloorMap) -> None:
    assert len(a.walls) == len(b.walls) and all(x.equals_exact(y, 1e-9) for x, y in zip(a.walls, b.walls))
    assert len(a.obstacles) == len(b.obstacles)
    assert all(x.equals_exact(y, 1e-9) for x, y in zip(a.obstacles, b.obstacles))
    assert [o.cls for o in a.objects] == [o.cls for o in b.objects]
    assert {n: (r.door, list(r.polygon.exterior.coords)) for n, r in a.rooms.items()} == \
        {n: (r.door, list(r.polygon.exterior.coords)) for n, r in b.rooms.items()}
    assert a.places == b.places
    assert (a.bounds(), a.site, a.scenario) == (b.bounds(), b.site, b.scenario)


def imported(path: Path, tmp_path: Path) -> FloorMap:
    (out,), _ = import_file(path, tmp_path)
    target = tmp_path / out.name
    target.write_text(out.text)
    return load_map(target)


def test_an_imported_overlay_is_the_same_floor_as_the_overlay_read_directly(tmp_path: Path) -> None:
    same_floor(imported(LAB, tmp_path), load(LAB))


def test_the_imported_map_says_where_each_line_came_from(tmp_path: Path) -> None:
    (out,), _ = import_file(LAB, tmp_path)
    text = out.text
    assert text.startswith("# lab: converted by `missionctl import` from the MissionLab overlay lab.ovl")
    assert "#   line 25: ROOM \"\" is named 'East Lab'" in text  # the warnings, in the header
    assert "lab.ovl: a small floor in MissionLab's overlay format" in text  # the overlay's own opening comment
    assert re.search(r'StartPlace: \[2\.5, 2\.0\]  # line 33: PP \'StartPlace\'', text)
    assert re.search(r'"East Lab": .*# line 25: ROOM, door from the Gap at line 27', text)
    assert yaml.safe_load(text)["places"]["Bench"] == [9.0, 2.0]


@st.composite
def corridor_floors(draw: st.DrawFn) -> tuple[str, list[tuple[str, float, float, str]]]:
    """An overlay of n rooms below a corridor, each door a DOOR or a Gap at a random place on its wall."""
    n = draw(st.integers(2, 4))
    widths = [draw(st.floats(3.0, 6.0)) for _ in range(n)]
    depth = draw(st.floats(3.0, 5.0))
    origin = (draw(st.floats(0, 5)), draw(st.floats(0, 5)))  # MISSION-AREA is 0 .. w, 0 .. h after it
    x, lines, rooms = 0.0, [], []
    total = sum(widths)
    for i, w in enumerate(widths):
        d0 = draw(st.floats(0.3, w - 1.5))
        dw = draw(st.floats(0.9, min(1.5, w - d0 - 0.3)))
        a, b = round(x + d0, 3), round(x + d0 + dw, 3)
        lines += [f'WALL "" {x:.3f} {depth:.3f} {a} {depth:.3f}', f'WALL "" {b} {depth:.3f} {x + w:.3f} {depth:.3f}',
                  f'WALL "" {x + w:.3f} 0 {x + w:.3f} {depth:.3f}',
                  f"ROOM r{i} {x:.3f} 0 {x + w:.3f} 0 {x + w:.3f} {depth:.3f} {x:.3f} {depth:.3f}"]
        if draw(st.booleans()):
            lines.append(f'DOOR "" {a} {depth:.3f} {b} {depth:.3f}')
        else:
            mid = (a + b) / 2
            lines.append(f'Gap "" {mid:.4f} {depth + 0.1:.3f} {mid:.4f} {depth - 0.1:.3f} {b - a:.4f}')
        px = round(x + w / 2, 3)
        lines.append(f"PP p{i} {px} {depth / 2:.3f}")
        rooms.append((f"r{i}", a + origin[0], b + origin[0], f"p{i}"))
        x += w
    outer = f'WALL "" 0 0 {total:.3f} 0 {total:.3f} {depth + 2:.3f} 0 {depth + 2:.3f} 0 0'
    text = (f"MISSION-AREA {total + 20:.1f} {depth + 20:.1f}\nORIGIN {origin[0]:.3f} {origin[1]:.3f}\n"
            "CONTROL MEASURES:\n" + "\n".join([outer, *lines]) + "\n")
    return text, [(r, a, b, p) for r, a, b, p in rooms]


@settings(max_examples=25, deadline=None)
@given(corridor_floors())
def test_generated_overlays_import_to_the_same_floor_and_every_room_is_reached_through_its_door(floor) -> None:
    import tempfile

    text, rooms = floor
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "gen.ovl"
        path.write_text(text)
        direct = load_map(path)
        same_floor(imported(path, Path(d)), direct)
    for name, a, b, _ in rooms:
        (x0, _), (x1, _) = direct.rooms[name].door
        assert sorted([x0, x1]) == pytest.approx([a, b], abs=1e-3)
    first, last = rooms[0], rooms[-1]
    plan = plan_between(direct, first[3], last[3])
    path_line = LineString(plan.waypoints)
    for name, *_ in (first, last):
        assert path_line.intersects(LineString(direct.rooms[name].door))  # out of one door, in at the other


# ---------------------------------------------------------------- every --map takes an overlay
def test_compile_check_and_plan_take_an_overlay_as_the_map(tmp_path: Path) -> None:
    mission = tmp_path / "m.cdl"
    mission.write_text('import "standard.cdl";\nmission M {\n    start state Go: GoTo(Bench);\n'
                       "    terminal state Done: Stop();\n    Go -> Done when AtGoal(Bench);\n}\n")
    for command, says in (("check", "m.cdl: ok"), ("compile", "planned goal: Bench")):
        r = CliRunner().invoke(main, [command, str(mission), "--map", str(LAB)])
        assert r.exit_code == 0, r.output
        assert "lab.ovl:25:1: warning: ROOM \"\" is named 'East Lab'" in r.output  # the map's warnings, shown
        assert says in r.output, r.output
    r = CliRunner().invoke(main, ["plan", "--map", str(LAB), "--from", "StartPlace", "--to", "Bench", "--json"])
    assert r.exit_code == 0, r.output
    plan = json.loads(r.stdout)
    assert plan["waypoints"][0] == [2.5, 2.0] and plan["waypoints"][-1] == [9.0, 2.0]


def test_an_unknown_place_of_an_overlay_gets_a_did_you_mean(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["plan", "--map", str(LAB), "--from", "StartPlace", "--to", "Bnech"])
    assert r.exit_code == 1 and "did you mean 'Bench'?" in r.output and "Traceback" not in r.output


# ---------------------------------------------------------------- missionctl map
def test_map_text_lists_rooms_doors_places_bounds_and_aliases() -> None:
    r = CliRunner().invoke(main, ["map", "marc3f"])
    assert r.exit_code == 0, r.output
    out = r.stdout
    assert out.startswith("marc3f (")
    assert "bounds: x 0 .. 50, y 0 .. 50 m (the map's own)" in out
    assert re.search(r"Copy Room\s+door \(28\.08, 17\.3\)-\(29\.55, 17\.3\), 1\.47 m wide", out)
    assert re.search(r"StartPlace\s+\(17\.66, 14\.86\)  in Mobile Robotics Lab", out)
    assert re.search(r"fax_room\s+= place P1, room Copy Room", out)


def test_map_json_has_the_documented_shape_and_the_overlays_warnings() -> None:
    r = CliRunner().invoke(main, ["map", str(LAB), "--json"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert set(data) == {"format", "name", "path", "site", "scenario", "bounds", "bounds_given", "walls", "obstacles",
                         "rooms", "doors", "places", "aliases", "warnings"}
    assert data["format"] == "missionctl-map/1" and data["bounds"] == [0, 0, 12, 8] and data["bounds_given"]
    assert data["places"]["Bench"] == {"x": 9.0, "y": 2.0, "heading_deg": None, "room": "East Lab"}
    assert data["rooms"]["Store"]["door"] == [[5.0, 4.5], [6.0, 4.5]] and data["rooms"]["Store"]["door_width"] == 1
    assert {d["room"] for d in data["doors"]} == {"West Lab", "East Lab", "Store"}
    assert [o["class"] for o in data["obstacles"]] == ["Purple", None]
    assert data["warnings"] == [{"file": str(LAB), "line": 25, "col": 1,
                                 "message": "ROOM \"\" is named 'East Lab' after the labelled WALL along its outline"}]


def test_map_plot_draws_a_png(tmp_path: Path) -> None:
    png = tmp_path / "lab.png"
    r = CliRunner().invoke(main, ["map", str(LAB), "--plot", str(png)])
    assert r.exit_code == 0, r.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000


# ---------------------------------------------------------------- aliases (our map format)
def test_aliases_name_places_and_rooms_of_the_map(tmp_path: Path) -> None:
    fm = load_map(data_dir("maps") / "marc3f.yaml")
    assert fm.aliases["home"].place == "StartPlace" and fm.aliases["home"].room is None
    assert (fm.places["home"].x, fm.places["home"].y) == (fm.places["StartPlace"].x, fm.places["StartPlace"].y)
    assert fm.rooms["fax_room"].door == fm.rooms["Copy Room"].door
    assert (fm.places["fax_room"].x, fm.places["fax_room"].y) == (28.8, 14.0)


@pytest.mark.parametrize("aliases,message", [
    ("{home: Nowhere}", "alias 'home': 'Nowhere' is neither a place nor a room of the map"),
    ("{home: {room: base}}", "alias 'home': 'base' is not a room of the map"),
    ("{base: Lab}", "alias 'base': the map already has a place called 'base'"),
    ("{x: {door: Lab}}", "unknown key 'door' in alias 'x'"),
])
def test_a_bad_alias_is_an_error_at_its_line(tmp_path: Path, aliases: str, message: str) -> None:
    p = tmp_path / "a.yaml"
    p.write_text("walls:\n  - {points: [[4, 4], [8, 4], [8, 0], [0, 0], [0, 4], [3, 4]]}\n"
                 "rooms:\n  Lab: {polygon: [[0, 0], [8, 0], [8, 4], [0, 4]], door: [[3, 4], [4, 4]]}\n"
                 f"places:\n  base: [2, 2]\n  Lab: [5, 2]\naliases: {aliases}\n")
    with pytest.raises(BadInput) as e:
        load_map(p)
    assert any(message in d.message and d.span.line == 8 for d in e.value.diagnostics), e.value


# ---------------------------------------------------------------- MissionLab's own overlays, when at hand
@needs_examples
def test_the_marc_floor_plans_from_the_lab_through_its_door_and_the_hallway_to_p1() -> None:
    fm = load_map(EXAMPLES / "marc3f.ovl")
    r = CliRunner().invoke(main, ["plan", "--map", str(EXAMPLES / "marc3f.ovl"), "--from", "StartPlace",
                                  "--to", "P1", "--json"])
    assert r.exit_code == 0, r.output
    route = LineString(json.loads(r.stdout)["waypoints"])
    assert route.intersects(LineString(fm.rooms["Mobile Robotics Lab"].door))
    assert route.intersects(LineString(fm.rooms["Copy Room"].door))
    hallway = [(x, y) for x, y in route.coords if 17.3 < y < 18.95]
    assert hallway and max(x for x, _ in hallway) - min(x for x, _ in hallway) > 10  # along the hallway


@needs_examples
def test_the_shipped_marc_map_is_the_import_of_marc3f_ovl_plus_its_aliases(tmp_path: Path) -> None:
    shipped = (data_dir("maps") / "marc3f.yaml").read_text()
    (out,), _ = import_file(EXAMPLES / "marc3f.ovl", tmp_path)
    generated = yaml.safe_load(out.text)
    data = yaml.safe_load(shipped)
    assert data.pop("aliases") == {"home": "StartPlace", "fax_room": {"place": "P1", "room": "Copy Room"}}
    assert data == generated
    body = [ln for ln in out.text.splitlines() if not ln.startswith("#")]
    assert "\n".join(body) in shipped  # unedited, comments and all


@needs_examples
@pytest.mark.parametrize("name", ["Empty.ovl", "robot-lab1.ovl", "marc3f.ovl"])
def test_missionlabs_example_overlays_read_and_import_to_the_same_floor(name: str, tmp_path: Path) -> None:
    same_floor(imported(EXAMPLES / name, tmp_path), load_map(EXAMPLES / name))
