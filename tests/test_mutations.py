"""Mutated missions (tokens deleted, duplicated, swapped, repeated) never end in a traceback.

Every mutant goes the whole ``missionctl check`` way (parse, imports, analysis,
lowering); it may be fine or wrong, but the answer is exit 0 or a diagnostic
and exit 1, never a Python exception, and soon: a token repeated 300 times
(``not not ...``, ``- - -``, a trigger's name in its own condition) meets the
language's limits, which every mutant is checked under a time limit against.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from limits import time_limit
from mutation import mutate, tokens

from missionctl.cli import main
from missionctl.resources import data_dir

SOURCES = [(data_dir("missions") / "fax_delivery.cdl").read_text(encoding="utf-8"),
           (data_dir("behaviors") / "standard.cdl").read_text(encoding="utf-8") + """
motivation curiosity = 0.5 range 0 .. 1;
motivation fatigue = 0.2;
process Rhythm every 1 min during A { curiosity = 0.5 - 0.5 * cos(2 * pi * clock / 24 h); }
process Tire every 10 s { fatigue = clamp(exp(t / 1 h) / (1 + curiosity), 0, 1); }
trigger Tired(level = 0.8) = fatigue > level and not bumped;
mission Tour {
    start state A: Wander(noise_gain = 0.5) { every 5 s { curiosity += 0.1; } }
    state B: GoTo((3 m, 4 m)) { on exit { say "bye"; } }
    terminal state C;
    A -> B when DetectSoundMotivated and not bumped;
    any -> C when t > 10 min or Tired(0.9) { outcome gave_up; }
    B -> previous when AtGoal((3 m, 4 m), tolerance = 1 m);
    exception Lost when no_progress() during B -> replan;
}
"""]
TOKENS = [tokens(text) for text in SOURCES]
WORK = Path(tempfile.mkdtemp(prefix="missionctl-mutants-"))


@st.composite
def mutants(draw: st.DrawFn) -> str:
    return "\n".join(mutate(draw, TOKENS[draw(st.integers(0, len(TOKENS) - 1))], 3, repeat=300))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=mutants())
def test_a_mutated_mission_is_checked_without_a_traceback(text: str) -> None:
    path = WORK / "mutant.cdl"
    path.write_text(text, encoding="utf-8")
    with time_limit(20):
        result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"{type(result.exception).__name__}: {result.exception}\n--- mission:\n{text}")
    assert result.exit_code in (0, 1), result.output
    assert "Traceback" not in result.output
    if result.exit_code == 1:
        assert ": error: " in result.output


def test_the_unmutated_sources_are_fine() -> None:
    for text in SOURCES:
        path = WORK / "original.cdl"
        path.write_text("\n".join(tokens(text)), encoding="utf-8")
        result = CliRunner().invoke(main, ["check", str(path)])
        assert result.exit_code == 0, result.output
