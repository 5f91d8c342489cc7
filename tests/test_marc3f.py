"""The paper's own floor: the MaRC 3rd floor map and the fax mission's scenarios there (issue 11)."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from missionctl.app import prepare, simulate
from missionctl.cli import main
from missionctl.deliberative.loaders import load_map
from missionctl.deliberative.places import outside
from missionctl.resources import data_dir
from missionctl.robots.sim.scenario import load_scenario

SCENARIOS = ("marc3f_no_helpers", "marc3f_helpers", "marc3f_clapping")


def test_the_fax_missions_names_are_the_overlays_places_and_rooms() -> None:
    fm = load_map(data_dir("maps") / "marc3f.yaml")
    lab, copy = fm.rooms["Mobile Robotics Lab"].polygon, fm.rooms["Copy Room"].polygon
    assert lab.contains(_point(fm, "home")) and copy.contains(_point(fm, "fax_room"))  # as the paper says
    assert fm.rooms["fax_room"].door == fm.rooms["Copy Room"].door and fm.rooms["fax_room"].polygon == copy
    x, y = outside(fm, "fax_room", 1.0)
    assert (round(x, 3), round(y, 3)) == (28.815, 18.3)  # in the hallway, 1 m out of the Copy Room's door
    assert lab.contains(_point(fm, "P3"))  # the requester, in the lab (Fig. 6h-i)


def _point(fm, name):  # type: ignore[no-untyped-def]
    from shapely.geometry import Point

    return Point(fm.places[name].x, fm.places[name].y)


def test_the_fax_mission_checks_on_the_marc_floor() -> None:
    r = CliRunner().invoke(main, ["check", str(data_dir("missions") / "fax_delivery.cdl"), "--map", "marc3f"])
    assert r.exit_code == 0, r.output
    assert "fax_delivery.cdl: ok" in r.output


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_marc_scenarios_load_on_the_marc_floor(name: str) -> None:
    sc = load_scenario(name)
    assert sc.map_path.name == "marc3f.yaml" and sc.start[:2] == (17.66, 14.86)  # home, the overlay's StartPlace


@pytest.mark.slow
def test_no_helpers_on_the_marc_floor_tells_fig_7s_story_in_order() -> None:
    summary = simulate(prepare("marc3f_no_helpers"))
    assert [(t["from"], t["to"]) for t in summary.transitions] == [
        ("Idle", "GoToFaxRoom"), ("GoToFaxRoom", "AskForHelp"), ("AskForHelp", "GoToCorridor"),
        ("GoToCorridor", "WaitInCorridor"), ("WaitInCorridor", "GiveUp"), ("GiveUp", "Home")]
    assert summary.outcome == "returned_home"
    assert [e["name"] for e in summary.exceptions] == ["Frustrated"]


@pytest.mark.slow
def test_with_helpers_on_the_marc_floor_the_fax_is_delivered_and_clapping_is_attended_then_warned_against() -> None:
    assert simulate(prepare("marc3f_helpers")).outcome == "delivered"
    clapping = simulate(prepare("marc3f_clapping"))
    assert clapping.outcome == "delivered"
    said = [s["text"] for s in clapping.said]
    assert "Yes? I heard you." in said and "Please stop clapping. I am working." in said
