"""The log's documented keys are the events' own: docs/formats.md's table is checked against missionctl.events."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

from missionctl import events as ev
from missionctl.fixedpoint import decimal
from missionctl.report.record import as_record

DOC = Path(__file__).parent.parent / "docs" / "formats.md"


def documented() -> dict[str, list[str]]:
    rows = re.findall(r"^\s*\| `(\w+)` \| (.*) \|\s*$", DOC.read_text(), re.M)
    return {kind: re.findall(r"`(\w+)`", keys) for kind, keys in rows}


def kinds() -> dict[str, type[ev.Event]]:
    return {c.kind: c for c in vars(ev).values() if isinstance(c, type) and issubclass(c, ev.Event) and c.kind}


def test_every_kind_of_event_is_in_the_table_with_its_keys_in_order():
    table = documented()
    assert set(kinds()) <= set(table)
    for kind, cls in kinds().items():
        line = as_record(cls(1.0))
        keys = [k for k in line if k not in ("t", "type")]
        listed = [k for k in table[kind] if k in keys]
        assert listed == keys, kind


def test_values_are_rounded_by_their_meaning_and_exact_decimals_stay_exact():
    e = ev.Sample(12.34567, state="Go", pose=(1.23456, -2.0004, 0.123456), belief=(math.nan, 0.0, 3.14159265),
                  motivations={"m": decimal(123456789)})
    line = json.loads(json.dumps(as_record(e), allow_nan=False))
    assert line == {"t": 12.346, "type": "sample", "state": "Go", "pose": [1.235, -2.0, 0.1235],
                    "belief": [None, 0.0, 3.1416], "motivations": {"m": 0.123456789}}
    fault = as_record(ev.Fault(0.0, fault="plan", detail="no route"))
    assert fault == {"t": 0.0, "type": "fault", "kind": "plan", "detail": "no route"}  # no state: not written
