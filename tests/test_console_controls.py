"""The console's controls come from the mission, and only good events get through to it."""

from __future__ import annotations

import math
import threading
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from missionctl.compiler import compile_file, compile_source
from missionctl.console.controls import ConsoleInput, Controls
from missionctl.deliberative.loaders import load_map

ROOT = Path(__file__).resolve().parents[1]
OFFICE = load_map(ROOT / "maps" / "office.yaml")
FAX = compile_file(ROOT / "missions" / "fax_delivery.cdl", floor_map=OFFICE)
SIM = Controls.of(FAX, OFFICE, simulated=True)
ROBOT = Controls.of(FAX, OFFICE, simulated=False)


def test_one_control_per_request_and_button_the_mission_consumes():
    assert SIM.requests == ("fax_delivery",) and SIM.buttons == ("fax_loaded", "fax_taken")
    assert set(SIM.motivations) == {"curiosity", "frustration", "homesickness", "anger"}
    mission = compile_source('import "standard.cdl";\nmotivation calm = 0.2 range 0 .. 2;\n'
                             "mission M {\n  start state A: Stop();\n  state B: Stop();\n  terminal state C;\n"
                             "  A -> B when request(tea) or request(coffee);\n  B -> C when button(done);\n"
                             "  exception Abort when button(abort) -> C;\n}\n")
    c = Controls.of(mission, OFFICE, simulated=False)
    assert c.requests == ("tea", "coffee") and c.buttons == ("done", "abort")
    assert c.motivations == {"calm": (0.0, 2.0)}
    assert c.describe()["kinds"] == ["request", "press", "set"] and c.describe()["sound"] is None
    heard = compile_source('import "standard.cdl";\nmotivation calm = 0.2;\n'
                           "mission M {\n  start state A: Stop();\n  terminal state C;\n"
                           "  on button(ping) { calm += 0.1; }\n  A -> C when button(done);\n}\n")
    assert Controls.of(heard, OFFICE, simulated=False).buttons == ("done", "ping")  # a reaction's too, as a scenario


def test_good_events_become_operator_events():
    e = SIM.event({"kind": "request", "name": "fax_delivery", "place": "office_12"})
    assert (e.kind, e.name, e.place) == ("request", "fax_delivery", (8.75, 7.6)) and math.isnan(e.t)
    assert SIM.event({"kind": "request", "name": "fax_delivery", "place": [3, 4.5]}).place == (3.0, 4.5)
    assert SIM.event({"kind": "request", "name": "fax_delivery"}).place is None
    assert SIM.event({"kind": "press", "name": "fax_taken"}).kind == "button"
    e = SIM.event({"kind": "set", "name": "anger", "value": 1})
    assert (e.kind, e.name, e.value) == ("set", "anger", 1.0)
    e = SIM.event({"kind": "sound", "at": [10, 5], "level": 4.5})
    assert (e.kind, e.place, e.value) == ("sound", (10.0, 5.0), 4.5)


@pytest.mark.parametrize("data, reason", [
    ({"kind": "press", "name": "fax_loded"}, "unknown button 'fax_loded' (did you mean 'fax_loaded'?)"),
    ({"kind": "press"}, "a press needs 'name'"),
    ({"kind": "press", "name": "fax_loaded", "place": "home"}, "a press has no field 'place'"),
    ({"kind": "request", "name": "pizza"}, "unknown request 'pizza'; the mission's requests: fax_delivery"),
    ({"kind": "request", "name": "fax_delivery", "place": [1, "2"]}, "'place' must be a number"),
    ({"kind": "request", "name": "fax_delivery", "place": [1, 2, 3]}, "'place' is a place of the map or [x, y]"),
    ({"kind": "set", "name": "curiosty", "value": 0.5}, "did you mean 'curiosity'?"),
    ({"kind": "set", "name": "curiosity", "value": -0.1}, "curiosity ranges 0 .. 1, got -0.1"),
    ({"kind": "set", "name": "curiosity", "value": True}, "'value' must be a number, got true"),
    ({"kind": "set", "name": "curiosity", "value": float("nan")}, "'value' must be a number"),
    ({"kind": "sound", "level": 3}, "a sound needs 'at'"),
    ({"kind": "sound", "at": [10, 5], "level": 6}, "at most 5"),
    ({"kind": "sound", "at": [10, 5], "level": 0}, "above 0"),
    ({"kind": "sound", "at": [10, 50], "level": 3}, "off the map"),
    ({"kind": "request", "name": "fax_delivery", "place": [3.5, 2]},
     "'place' (3.5, 2) cannot be reached: it is in a wall or an obstacle"),
    ({"kind": "request", "name": "fax_delivery", "place": [-0.5, 2]}, "'place' (-0.5, 2) cannot be reached: it is "
                                                                      "outside the map"),
    ({"kind": "Press", "name": "fax_loaded"}, "did you mean 'press'?"),
    ({"name": "fax_loaded"}, "'kind' null is unknown"),
    ("press fax_loaded", "expected a JSON object"),
])
def test_bad_events_are_refused_with_the_reason(data, reason):
    with pytest.raises(ValueError) as e:
        SIM.event(data)
    assert reason in str(e.value)


def test_a_real_robot_has_no_sounds():
    with pytest.raises(ValueError, match="'kind' \"sound\" is only in simulation"):
        ROBOT.event({"kind": "sound", "at": [10, 5], "level": 4})
    assert ROBOT.event({"kind": "set", "name": "anger", "value": 0.1}).value == 0.1


json_values = st.recursive(st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=12),
                           lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner,
                                                                                        max_size=3), max_leaves=8)
names = st.sampled_from(["fax_delivery", "fax_loaded", "fax_taken", "curiosity", "anger", "office_12", "x", ""])
events = st.fixed_dictionaries(
    {"kind": st.sampled_from(["request", "press", "set", "sound", "other"])},
    optional={"name": names | json_values, "place": names | st.lists(st.floats(-5, 40), max_size=3) | json_values,
              "at": names | st.lists(st.floats(-5, 40), min_size=2, max_size=2) | json_values,
              "level": st.floats(-1, 7) | json_values, "value": st.floats(-1, 2) | json_values})


@given(events | json_values)
def test_anything_posted_is_either_a_valid_event_or_a_reason(data):
    try:
        e = SIM.event(data)
    except ValueError as why:
        assert str(why)
        return
    assert e.kind in ("request", "button", "set", "sound")
    if e.kind == "request":
        assert e.name in SIM.requests
    elif e.kind == "button":
        assert e.name in SIM.buttons
    elif e.kind == "set":
        lo, hi = SIM.motivations[e.name]
        assert lo <= e.value <= hi
    else:
        assert 0 < e.value <= 5
    for p in (e.place,) if e.place is not None else ():
        assert all(math.isfinite(v) for v in p)
        assert -1.2 <= p[0] <= 31.2 and -1.2 <= p[1] <= 11.2


def test_the_console_input_hands_every_event_once_stamped_with_the_robots_time():
    inbox = ConsoleInput()
    event = SIM.event({"kind": "press", "name": "fax_loaded"})
    threads = [threading.Thread(target=lambda: [inbox.put(event) for _ in range(100)]) for _ in range(4)]
    got = []
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):  # polled while the web threads put
        got += inbox.poll(12.5)
    for t in threads:
        t.join()
    got += inbox.poll(12.6)
    assert len(got) == 400 and {e.t for e in got} <= {12.5, 12.6} and inbox.poll(13.0) == []
