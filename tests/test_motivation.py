"""The motivational subsystem: clamping, process timing and `during`, rising edges."""

from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl.compiler.fsa import Motivation, Process
from missionctl.motivation.processes import ProcessScheduler
from missionctl.motivation.reactions import EdgeDetector
from missionctl.motivation.vector import MotivationalVector


def test_writes_are_clamped_to_the_range():
    m = MotivationalVector([Motivation("anger", 0.5), Motivation("mood", 0.0, -1.0, 1.0)])
    assert m.write("anger", "+=", 0.7) == 1.0
    assert m.write("anger", "-=", 3.0) == 0.0
    assert m.write("mood", "=", -0.5) == -0.5
    assert m.write("mood", "-=", 2) == -1.0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["+=", "-=", "="]),
                          st.floats(-1e6, 1e6, allow_nan=False)), max_size=40))
def test_motivations_always_stay_in_range(effects):
    m = MotivationalVector([Motivation("curiosity", 0.5), Motivation("x", 2.0, 1.0, 3.0)])
    for op, value in effects:
        m.write("curiosity", op, value)
        m.write("x", op, value)
        assert 0.0 <= m["curiosity"] <= 1.0
        assert 1.0 <= m["x"] <= 3.0


def _schedule(during=()):
    fired = []
    proc = Process("Drift", 10.0, tuple(during), ())
    return ProcessScheduler((proc,), lambda p: lambda: fired.append(None)), fired


def test_a_process_runs_at_each_multiple_of_its_period():
    sched, fired = _schedule()
    times = []
    for k in range(0, 351):  # 35 s at 10 Hz
        t = k * 0.1
        if sched.run_due(t, "Any"):
            times.append(round(t, 1))
    assert times == [10.0, 20.0, 30.0]


def test_a_process_with_during_runs_only_in_those_states_and_skips_missed_firings():
    sched, fired = _schedule(during=("Wait",))
    ran_at = []
    for k in range(0, 601):
        t = k * 0.1
        state = "Wait" if 15 <= t < 45 else "Go"
        if sched.run_due(t, state):
            ran_at.append(round(t, 1))
    assert ran_at == [20.0, 30.0, 40.0]  # 10 and 50 fell outside Wait and are not made up later


def test_reactions_fire_on_rising_edges_only():
    edges = EdgeDetector()
    seen = [edges.rose("r", v) for v in [False, True, True, False, True, True, True]]
    assert seen == [False, True, False, False, True, False, False]
