"""The motivational subsystem: clamping, process timing and `during`, rising edges."""

from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl.compiler.fsa import Motivation, Process
from missionctl.fixedpoint import SCALE, decimal, fixed
from missionctl.motivation.processes import ProcessScheduler
from missionctl.motivation.reactions import EdgeDetector
from missionctl.motivation.vector import MotivationalVector


def test_writes_are_clamped_to_the_range():
    m = MotivationalVector([Motivation("anger", 0.5), Motivation("mood", 0.0, -1.0, 1.0)])
    assert decimal(m.write("anger", "+=", fixed(0.7))) == 1.0
    assert decimal(m.write("anger", "-=", fixed(3.0))) == 0.0
    assert decimal(m.write("mood", "=", fixed(-0.5))) == -0.5
    assert decimal(m.write("mood", "-=", fixed(2))) == -1.0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["+=", "-=", "="]),
                          st.floats(-1e6, 1e6, allow_nan=False)), max_size=40))
def test_motivations_always_stay_in_range(effects):
    m = MotivationalVector([Motivation("curiosity", 0.5), Motivation("x", 2.0, 1.0, 3.0)])
    for op, value in effects:
        m.write("curiosity", op, fixed(value))
        m.write("x", op, fixed(value))
        assert 0 <= m["curiosity"] <= SCALE
        assert SCALE <= m["x"] <= 3 * SCALE


@settings(max_examples=300, deadline=None)
@given(st.integers(-10**6, 10**6), st.integers(1, 10**6), st.integers(1, 60))
def test_sums_of_decimal_effects_are_exact_and_print_as_decimals(start, step, n):
    """n x (+step) from start, both decimals of up to 6 places, is start + n * step exactly."""
    a, b = start / 10**6, step / 10**6
    m = MotivationalVector([Motivation("x", 0.0, -100.0, 100.0)])
    m.write("x", "=", fixed(a))
    for _ in range(n):
        m.write("x", "+=", fixed(b))
    assert m["x"] == (start + n * step) * 1000
    assert repr(decimal(m["x"])) == repr((start + n * step) / 10**6)  # the shortest repr is the decimal


def test_a_threshold_met_exactly_is_not_passed():
    """19 x 0.04 from 0 is 0.7600000000000001 in floats; in the vector it is 0.76, which `> 0.76` is not."""
    from missionctl.compiler import compile_source
    from missionctl.executive.expressions import compile_expr

    fsa = compile_source("motivation h = 0;\nmission M { start state A; terminal state B;\n"
                         "A -> B when h > 0.76; B -> A when h >= 0.76; }")
    m = MotivationalVector(fsa.motivations)
    for _ in range(19):
        m.write("h", "+=", fixed(0.04))
    assert sum([0.04] * 19) > 0.76  # what floating point would have done
    above, at_least = (compile_expr(t.condition, frozenset(m)) for t in fsa.transitions)
    assert not above(None, m, None)
    assert at_least(None, m, None)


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
