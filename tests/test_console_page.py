"""The operator console in headless Chromium: the paper's fax mission watched and driven from the page.

Each test starts a real `missionctl sim` (or `run` against `nomad-sim`) with
``--console`` and clicks what a person would click. Simulations run at 20 to
100 x real time (as fast as each test's window allows: fax_loaded must be pressed within the 30 s of
AskForHelp); what the page shows is checked against the run's JSONL log.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, console_run

expect = pytest.importorskip("playwright.sync_api", reason="the playwright package is missing: "
                             "pip install -e '.[test]'").expect

pytestmark = pytest.mark.slow  # each test is a real run served to a real browser, seconds of mission each

FAX_ROOM_AREA = (23.0, 6.0, 26.5, 10.0)  # maps/office.yaml's fax_room polygon: x0, y0, x1, y1
OFFICE_12 = (8.75, 7.6)


def text(page, testid: str) -> str:
    return page.get_by_test_id(testid).text_content() or ""


def seconds(page) -> float:
    return float(text(page, "time").split()[0])


def wait_past(page, t: float, timeout: float = 30.0) -> None:
    """Until the page shows mission time past ``t`` (polled here: the page's CSP forbids evaluating strings)."""
    deadline = time.monotonic() + timeout
    while seconds(page) <= t:
        assert time.monotonic() < deadline, f"the page still shows {text(page, 'time')}"
        page.wait_for_timeout(50)


def no_helpers(log: Path, speed: float = 40):
    """The no_helpers scenario at ``speed`` x real time, serving its console, logging to ``log``."""
    return console_run("sim", "--scenario", "no_helpers", "--quiet", "--console", "0", "--speed", str(speed),
                       "--log", str(log))


def hold_past(page, t: float) -> None:
    """Let the run pass mission time ``t``, then pause it from the page."""
    wait_past(page, t)
    page.get_by_test_id("pause").click()
    expect(page.get_by_test_id("clock-state")).to_have_text("paused")


def log_lines(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines() if x.endswith("}")]


def robot_at(page, testid: str) -> tuple[float, float]:
    g = page.get_by_test_id(testid)
    return float(g.get_attribute("data-x")), float(g.get_attribute("data-y"))


def near_the_fax_room(tmp_path: Path, name: str = "no_helpers", requested: bool = True) -> Path:
    """A shipped scenario with the robot starting in the corridor 3 m short of the fax room's door, and without
    its request unless ``requested``: at the fax room in about 15 s of mission time instead of 80 (the trip
    there is the simulator's, not the console's, to test)."""
    scenario = yaml.safe_load((ROOT / "missions" / "scenarios" / f"{name}.yaml").read_text())
    scenario.update(map=str(ROOT / "maps" / "office.yaml"), mission=str(ROOT / "missions" / "fax_delivery.cdl"))
    scenario["robot"]["start"] = [21.0, 5.0, 0.0]
    if not requested:
        del scenario["events"]
    (tmp_path / "near_fax.yaml").write_text(yaml.safe_dump(scenario))
    return tmp_path / "near_fax.yaml"


def test_the_no_helpers_robot_reaches_the_fax_room_and_fax_loaded_sends_it_to_deliver(page, tmp_path):
    log = tmp_path / "run.jsonl"
    with console_run("sim", "--scenario", str(near_the_fax_room(tmp_path)), "--quiet", "--console", "0",
                     "--speed", "40", "--log", str(log)) as s:
        page.goto(s.url)
        # watched frame by frame (expect's polling slows down to once a second): it asks for help only
        # until it is frustrated, 30 s of mission time
        page.wait_for_selector('[data-testid="state"]:text-is("AskForHelp")', timeout=30_000)
        page.get_by_test_id("pause").click()
        expect(page.get_by_test_id("clock-state")).to_have_text("paused")
        assert text(page, "state") == "AskForHelp"
        x, y = robot_at(page, "robot-pose")
        x0, y0, x1, y1 = FAX_ROOM_AREA
        assert x0 < x < x1 and y0 < y < y1  # the true pose on the map is in the fax room
        assert page.locator('#fsa .node.current').get_attribute("data-state") == "AskForHelp"
        expect(page.get_by_test_id("say-log")).to_contain_text("Could somebody please put the fax on my tray?")
        page.get_by_test_id("press-fax_loaded").click()
        expect(page.get_by_test_id("feedback")).to_have_text("sent: press fax_loaded")
        page.get_by_test_id("resume").click()
        expect(page.get_by_test_id("state")).to_have_text("DeliverFax")
        expect(page.get_by_test_id("say-log")).to_contain_text("I have the fax. I am bringing it to you.")
    lines = log_lines(log)
    pressed = [x for x in lines if x["type"] == "operator" and x["kind"] == "button"]
    assert [x["name"] for x in pressed] == ["fax_loaded"]
    taken = [x for x in lines if x["type"] == "transition" and x["to"] == "DeliverFax"]
    assert taken[0]["from"] == "AskForHelp" and taken[0]["cause"] == "button(fax_loaded)"
    assert taken[0]["t"] == pressed[0]["t"]  # consumed in the tick it arrived


def test_a_request_from_the_page_starts_the_helpers_mission_and_it_delivers_to_the_chosen_place(page, tmp_path):
    log = tmp_path / "run.jsonl"  # nobody asks: the request must come from the page
    with console_run("sim", "--scenario", str(near_the_fax_room(tmp_path, "helpers", requested=False)), "--quiet",
                     "--console", "0", "--speed", "100", "--log", str(log), "--hold") as s:
        page.goto(s.url)
        expect(page.get_by_test_id("time")).not_to_have_text("0.0 s")
        wait_past(page, 10)
        assert text(page, "state") == "Idle"  # ten seconds and nothing happens without a request
        page.get_by_test_id("request-place").select_option("office_12")
        page.get_by_test_id("request-fax_delivery").click()
        expect(page.get_by_test_id("state")).to_have_text("GoToFaxRoom")
        expect(page.get_by_test_id("outcome")).to_have_text("delivered", timeout=60_000)
    lines = log_lines(log)
    (request,) = [x for x in lines if x["type"] == "operator" and x["kind"] == "request"]
    assert request["place"] == list(OFFICE_12) and request["t"] > 10
    # the helpers' own presses are operator events too, from the simulated people
    assert [x["name"] for x in lines if x["type"] == "operator" and x["kind"] == "button"] == [
        "fax_loaded", "fax_taken"]
    delivery = [x for x in lines if x["type"] == "plan" and x["state"] == "DeliverFax"]
    assert delivery and delivery[0]["goal"] == list(OFFICE_12)  # the requester is where the page said


def sampled_after_set(lines: list[dict]) -> bool:
    sets = [x["t"] for x in lines if x["type"] == "operator" and x["kind"] == "set"]
    return bool(sets) and any(x["type"] == "sample" and x["t"] >= sets[0] for x in lines)


def test_the_motivation_bars_track_the_logs_values_and_a_slider_sets_one(page, tmp_path):
    log = tmp_path / "run.jsonl"
    with no_helpers(log) as s:
        page.goto(s.url)
        hold_past(page, 25)

        def shown() -> dict[str, float]:
            return {m: float(text(page, f"motivation-{m}")) for m in last["motivations"]}

        deadline = time.monotonic() + 10
        while True:  # the run is held: the page catches up with the log's last sample and stays there
            last = [x for x in log_lines(log) if x["type"] == "sample"][-1]
            if (shown() == last["motivations"] and seconds(page) >= last["t"]) or time.monotonic() > deadline:
                break
            time.sleep(0.05)
        time.sleep(0.2)
        assert shown() == last["motivations"] and [x for x in log_lines(log) if x["type"] == "sample"][-1] == last
        assert last["motivations"]["curiosity"] > 0.5  # it has been rising, 0.045 every 10 s
        width = page.locator("#fill-curiosity").evaluate("e => e.getBoundingClientRect().width")
        track = page.locator("#fill-curiosity").evaluate("e => e.parentElement.getBoundingClientRect().width")
        assert width / track == pytest.approx(last["motivations"]["curiosity"], abs=0.01)

        t0 = seconds(page)
        page.get_by_test_id("step").click()  # one tick, and held again
        expect(page.get_by_test_id("time")).to_have_text(f"{t0 + 0.1:.1f} s")
        time.sleep(0.2)
        assert text(page, "time") == f"{t0 + 0.1:.1f} s" and text(page, "clock-state") == "paused"

        page.get_by_test_id("set-curiosity").fill("0.2")  # MissionLab's slider
        expect(page.get_by_test_id("feedback")).to_have_text("sent: set curiosity = 0.2")
        page.get_by_test_id("resume").click()  # the executive applies it at its next tick; the next sample shows it
        expect(page.get_by_test_id("motivation-curiosity")).not_to_have_text(
            str(last["motivations"]["curiosity"]))
        deadline = time.monotonic() + 10  # the page shows the set's write at once; the run goes on to a sample
        while not sampled_after_set(log_lines(log)):
            assert time.monotonic() < deadline, "no sample after the set"
            time.sleep(0.05)
    lines = log_lines(log)
    (told,) = [x for x in lines if x["type"] == "operator"][1:]  # after the scenario's own request
    assert told == {"t": told["t"], "type": "operator", "kind": "set", "name": "curiosity", "value": 0.2}
    after = next(x for x in lines if x["type"] == "sample" and x["t"] >= told["t"])
    rises = sum(1 for k in range(1, 100) if told["t"] <= 10 * k <= after["t"])  # the Curiosity process, every 10 s
    assert after["motivations"]["curiosity"] == pytest.approx(0.2 + 0.045 * rises)


def test_a_sound_made_on_the_map_is_attended_while_curious(page, tmp_path):
    log = tmp_path / "run.jsonl"
    with no_helpers(log) as s:
        page.goto(s.url)
        hold_past(page, 20)
        assert text(page, "state") == "GoToFaxRoom"
        assert float(text(page, "motivation-curiosity")) > 0.4  # curious
        page.get_by_test_id("map-mode").select_option("sound")
        page.get_by_test_id("sound-level").fill("5")
        page.get_by_test_id("robot-pose").click()  # a clap right beside the robot
        expect(page.get_by_test_id("feedback")).to_contain_text("sent: a sound of level 5 at")
        page.get_by_test_id("resume").click()
        expect(page.get_by_test_id("state")).to_have_text("AttendSound")
        expect(page.get_by_test_id("say-log")).to_contain_text("Yes? I heard you.")
        expect(page.locator("#map .sound")).to_have_count(1)
    lines = log_lines(log)
    (sound,) = [x for x in lines if x["type"] == "operator" and x["kind"] == "sound"]
    attended = next(x for x in lines if x["type"] == "transition" and x["to"] == "AttendSound")
    assert sound["value"] == 5 and attended["cause"] == "DetectSoundMotivated" and attended["t"] == sound["t"]
    # the clap was beside the robot: the last sample before it (at most 1 s, 0.5 m of driving, earlier)
    pose = [x for x in lines if x["type"] == "sample" and x["t"] <= sound["t"]][-1]["pose"]
    assert math.dist(sound["place"], pose[:2]) < 1.5


def test_the_same_page_runs_a_nomad_against_nomad_sim(page, tmp_path):
    sim = subprocess.Popen([sys.executable, "-m", "missionctl", "nomad-sim", "--pty", "--scenario", "helpers",
                            "--speed", "20"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=ROOT)
    try:
        port = sim.stdout.readline().strip()
        assert port.startswith("/dev/")
        log = tmp_path / "run.jsonl"
        with console_run("run", "--robot", "nomad", "--port", port, "--map", "office", "--speed", "20", "--quiet",
                         "--console", "0", "--log", str(log), str(ROOT / "missions" / "fax_delivery.cdl")) as s:
            page.goto(s.url)
            expect(page.get_by_test_id("state")).to_have_text("Idle")
            expect(page.get_by_test_id("robot-belief")).to_have_count(1)
            expect(page.get_by_test_id("robot-pose")).to_have_count(0)  # no true pose on a real robot
            assert page.locator("#clock").is_hidden() and page.locator("#sound").is_hidden()
            home = robot_at(page, "robot-belief")
            page.get_by_test_id("request-place").select_option("office_12")
            page.get_by_test_id("request-fax_delivery").click()
            expect(page.get_by_test_id("state")).to_have_text("GoToFaxRoom")
            expect(page.get_by_test_id("say-log")).to_contain_text("I will fetch the fax.")
            wait_past(page, 20)
            assert math.dist(robot_at(page, "robot-belief"), home) > 2.0  # it is on its way
    finally:
        sim.terminate()
        sim.wait(10)
        sim.stdout.close()
    lines = log_lines(log)
    (request,) = [x for x in lines if x["type"] == "operator"]
    assert request["kind"] == "request" and request["place"] == list(OFFICE_12)
