"""Operator events beyond the scenario's: logged by the executive, a set applied in its tick, a sound made in the world.

The console's input is driven here from the simulation's own thread (``on_tick``),
so the events arrive at known mission times; everything else is the real path:
SimRobot polls the input, the executive logs and applies what it gets.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

from missionctl.app import prepare, simulate
from missionctl.console.controls import ConsoleInput
from missionctl.events import Event
from missionctl.report.record import as_record
from missionctl.robots.base import OperatorEvent

DATA = Path(__file__).parent / "data" / "exec"
MISSION = """
    import "standard.cdl";
    motivation boredom = 0.2;
    process Bored every 5 s { boredom += 0.1; }
    mission Wait {
        start state Idle: Stop();
        state Restless: Stop();
        state Listening: Stop();
        terminal state Done: Stop();
        Idle -> Restless when boredom > 0.8;
        Idle -> Listening when sound_level > 3;
        Restless, Listening -> Done when time_in_state > 1 s;
    }
"""


def run(tmp_path: Path, at: float, event: OperatorEvent) -> tuple[list[Event], list]:
    (tmp_path / "m.cdl").write_text(textwrap.dedent(MISSION))
    (tmp_path / "s.yaml").write_text(f"name: operator_test\nmap: {DATA / 'two_rooms.yaml'}\nmission: m.cdl\n"
                                     "seed: 3\nduration: 20 s\nrobot: {start: home}\n")
    inbox, worlds = ConsoleInput(), []

    def on_tick(world) -> None:
        worlds.append(world)
        if abs(world.t - at) < 1e-9:
            inbox.put(event)

    seen: list[Event] = []
    simulate(prepare(str(tmp_path / "s.yaml")), listeners=[seen.append], operator=inbox, on_tick=on_tick)
    return seen, worlds


def records(events: list[Event], kind: str) -> list[dict]:
    return [as_record(e) for e in events if e.type == kind]


def test_a_set_is_logged_and_applied_by_the_executive_in_the_tick_it_arrives(tmp_path):
    seen, _ = run(tmp_path, 3.0, OperatorEvent("set", "boredom", math.nan, value=0.9))
    assert records(seen, "operator") == [{"t": 3.0, "type": "operator", "kind": "set", "name": "boredom",
                                          "value": 0.9}]
    (tr, *_) = records(seen, "transition")
    assert (tr["t"], tr["to"], tr["cause"]) == (3.0, "Restless", "boredom > 0.8")
    sample = next(r for r in records(seen, "sample") if r["t"] >= 3.0)
    assert sample["t"] == 3.0 and sample["motivations"] == {"boredom": 0.9}


def test_a_sound_is_made_in_the_world_and_heard_at_once(tmp_path):
    seen, worlds = run(tmp_path, 2.0, OperatorEvent("sound", "", math.nan, place=(1.0, 1.0), value=4.0))
    (told,) = records(seen, "operator")
    assert told == {"t": 2.0, "type": "operator", "kind": "sound", "name": "", "place": [1.0, 1.0], "value": 4.0}
    (tr, *_) = records(seen, "transition")
    assert (tr["t"], tr["to"]) == (2.0, "Listening")
    sound = worlds[-1].sounds[-1]
    assert (sound.at, sound.level, sound.start, sound.count) == ((1.0, 1.0), 4.0, 2.0, 1)


def test_a_set_of_a_motivation_the_mission_lacks_is_logged_and_changes_nothing(tmp_path):
    seen, _ = run(tmp_path, 2.0, OperatorEvent("set", "anger", math.nan, value=0.9))
    assert [r["name"] for r in records(seen, "operator")] == ["anger"]
    assert {tuple(r["motivations"]) for r in records(seen, "sample")} == {("boredom",)}
