"""Scenario files: what they resolve to, and the errors a user sees for bad ones."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from missionctl.diagnostics import BadInput
from missionctl.resources import data_dir, scenario_names
from missionctl.robots.sim.scenario import build_robot, load_scenario

DATA = Path(__file__).parent / "data"


def write(tmp_path: Path, body: str) -> Path:
    (tmp_path / "room.yaml").write_text((DATA / "sim_room.yaml").read_text())
    (tmp_path / "m.cdl").write_text("")
    p = tmp_path / "s.yaml"
    p.write_text("map: room.yaml\nmission: m.cdl\n" + body)
    return p


def errors(path: Path) -> list[str]:
    with pytest.raises(BadInput) as e:
        load_scenario(str(path))
    return [d.render() for d in e.value.diagnostics]


def test_a_scenario_resolves_places_units_and_the_clock():
    s = load_scenario(str(DATA / "sim_scenario.yaml"))
    assert (s.name, s.seed, s.tick, s.duration, s.clock) == ("sim_test", 7, 0.1, 60.0, 9.5 * 3600)
    assert s.start == (1.0, 2.0, 0.0) and s.map_path.name == "sim_room.yaml"
    assert s.odometry.heading_sigma == pytest.approx(math.radians(1.0))
    assert s.odometry.drift == pytest.approx(math.radians(0.5))
    helper, walker, maybe = s.people
    assert helper.helps and helper.response == 3.0 and helper.answer == "fax_loaded"
    assert walker.route == ((8.0, 1.0), (9.0, 3.0)) and walker.speed == 0.8
    assert maybe.route == ((3.0, 3.0),) and maybe.present == 0.5
    assert s.sounds[0].source == "walker" and s.sounds[0].count == 3
    assert [(e.at, e.kind, e.name, e.place) for e in s.events] == [
        (0.5, "request", "fax_delivery", (8.0, 1.0)), (20.0, "button", "fax_taken", None)]
    assert s.localization == "operator" and s.localization_delay == 2.0
    robot = build_robot(s)
    assert robot.tick == 0.1 and robot.sense().clock == 9.5 * 3600


def test_unknown_keys_point_at_the_line_with_a_did_you_mean(tmp_path):
    p = write(tmp_path, "seed: 1\npeople:\n  - {name: a, at: west, spead: 1 m/s}\n")
    (msg,) = errors(p)
    assert f"{p}:5:" in msg and "unknown key 'spead'" in msg and "did you mean 'speed'?" in msg
    assert "^" in msg


def test_unknown_places_and_people_are_named(tmp_path):
    p = write(tmp_path, "robot: {start: hom}\npeople:\n  - {name: a, at: weest}\n"
                        "sounds:\n  - {source: b, start: 1 s, level: 4}\n")
    msgs = "\n".join(errors(p))
    assert "'hom' is not a place" in msgs and "did you mean 'home'?" in msgs
    assert "'weest' is not a place" in msgs and "did you mean 'west'?" in msgs
    assert "no person called 'b'" in msgs


def test_bad_quantities_and_modes(tmp_path):
    p = write(tmp_path, "tick: 0.1 m\nclock: '25:00'\nlocalization: operater\n")
    msgs = "\n".join(errors(p))
    assert "tick: expected a duration" in msgs
    assert "clock: expected a time of day" in msgs
    assert "did you mean 'operator'?" in msgs


def test_impossible_worlds_are_refused(tmp_path):
    p = write(tmp_path, "robot: {start: [5, 0.7, 0]}\npeople:\n  - {name: a, route: [west, east]}\n")
    msgs = "\n".join(errors(p))
    assert "cannot start at (5.00, 0.70)" in msgs
    assert "walk through a wall" in msgs


def test_missing_files_and_unknown_scenarios(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("map: nowhere.yaml\nmission: m.cdl\n")
    assert "the map file nowhere.yaml does not exist" in errors(p)[0]
    with pytest.raises(BadInput) as e:
        load_scenario("no_helper")
    assert "no scenario named 'no_helper'" in str(e.value) and "no_helpers" in str(e.value)


def test_broken_yaml_says_where(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("map: [room.yaml\n")
    assert f"{p}:2:1" in errors(p)[0] or f"{p}:1:" in errors(p)[0]


@pytest.mark.skipif(not (data_dir("maps") / "office.yaml").exists(), reason="maps/office.yaml not shipped yet")
@pytest.mark.parametrize("name", scenario_names())
def test_shipped_scenarios_load_and_build(name):
    robot = build_robot(load_scenario(name))
    assert robot.sense().sonar


def test_a_person_standing_on_the_robot_is_a_bad_input_at_the_person_not_a_crash(tmp_path):
    p = write(tmp_path, "people:\n  - {name: a, at: home}\n")
    with pytest.raises(BadInput) as e:
        load_scenario(str(p))
    [d] = e.value.diagnostics
    assert "person 'a' at (1.00, 2.00) stands on the robot's start (1.00, 2.00)" in d.message  # home
    assert (d.span.line, d.span.col) == (p.read_text().splitlines().index("  - {name: a, at: home}") + 1, 19)


def test_a_request_or_button_the_mission_never_tests_is_said_where_it_is_written(tmp_path):
    """A typo of a request or button name would leave the run waiting for it in vain, silently."""
    from missionctl.app import prepare

    mission = data_dir("missions") / "fax_delivery.cdl"
    p = tmp_path / "typos.yaml"
    p.write_text(f"map: office\nmission: {mission}\nduration: 8 s\n"
                 "people:\n  - {name: p, at: office_12, button: fax_takn}\n"
                 "events:\n  - {at: 1 s, request: fax_delivry, from: office_12}\n  - {at: 3 s, button: lunch}\n")
    with pytest.raises(BadInput) as e:
        prepare(str(p))
    assert [(d.message, d.span.line, d.span.col, d.hint) for d in e.value.diagnostics] == [
        ("mission FaxDelivery tests no request 'fax_delivry'", 7, 24, "did you mean 'fax_delivery'?"),
        ("mission FaxDelivery tests no button 'fax_takn'", 5, 38, "did you mean 'fax_taken'?")]
    p.write_text(p.read_text().replace("fax_takn", "fax_taken").replace("fax_delivry", "fax_delivery"))
    [w] = [w for w in prepare(str(p)).mission.warnings if "lunch" in w.message]  # far from any: nothing hears it
    assert w.severity == "warning" and (w.span.line, w.span.col) == (8, 23)
    assert w.message == ("mission FaxDelivery tests no button 'lunch', so nothing hears it "
                         "(it tests fax_loaded, fax_taken)")
