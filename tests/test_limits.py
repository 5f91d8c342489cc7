"""The language's limits (docs/language.md, Limits) and run-time arithmetic faults.

Up to each limit a mission is checked, compiled and evaluated (no RecursionError, no hang, no
gigabytes); one step beyond, it is an error at ``file:line:col``. The broken corpus
(tests/broken/limit_*, constant_*) has one small file per limit; here are the boundaries, the
inputs too big to keep in files, and the faults a run meets: each ends the run with a ``fault``
event at the expression, outcome ``fault``, the robot stopped and exit 1.
"""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st
from limits import subprocess_limits, time_limit

from missionctl.cli import main
from missionctl.compiler import compile_source, structure
from missionctl.executive.expressions import compile_effect, compile_expr, compile_reads
from missionctl.fixedpoint import SCALE, NotFinite, fixed
from missionctl.language import ast
from missionctl.language.limits import MAX_DEPTH, MAX_EDGES, MAX_EXCEPTIONS, MAX_SIZE

ROOT = Path(__file__).resolve().parents[1]
MOTIVATED = "motivation m = 0.5;\n"


def checked(tmp_path: Path, text: str) -> tuple[int, str, str]:
    """``missionctl check`` of ``text`` (in process, under a time limit): exit code, output, the file's path."""
    path = tmp_path / "m.cdl"
    path.write_text(text, encoding="utf-8")
    with time_limit(20):
        result = CliRunner().invoke(main, ["check", str(path)])
    assert "Traceback" not in result.output and "internal error" not in result.output, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result.exit_code, result.output, str(path)


def checked_in_a_process(path: Path, seconds: float = 30, megabytes: int = 1024) -> subprocess.CompletedProcess:
    """``missionctl check PATH`` in a process of at most ``megabytes`` of address space (over ``seconds``: a
    TimeoutExpired, the test fails)."""
    return subprocess.run([sys.executable, "-m", "missionctl", "check", str(path)], capture_output=True, text=True,
                          timeout=seconds, preexec_fn=lambda: subprocess_limits(megabytes), cwd=ROOT)


def where(text: str, expression: str) -> tuple[int, int]:
    """The line and column where ``expression`` first is in ``text``."""
    for i, line in enumerate(text.splitlines(), 1):
        if expression in line:
            return i, line.index(expression) + 1
    raise AssertionError(expression)


def mission(condition: str = "t > 1 s", before: str = "", state: str = "Stop()") -> str:
    end = "" if state.endswith("}") else ";"
    return (f"{before}\nmission M {{\n    start state A: {state}{end}\n    terminal state B;\n"
            f"    A -> B when {condition};\n}}\n")


# ------------------------------------------------------------------ depth and length of expressions
def nested(kind: str, depth: int) -> str:
    """An expression of ``kind`` whose AST is exactly ``depth`` levels deep (leaves: ``true``, ``m``)."""
    n = depth - 1
    if kind in ("and", "or"):
        return f" {kind} ".join(["true"] * (n + 1))
    if kind in ("+", "-", "*", "/"):
        return f" {kind} ".join(["m"] * (n + 1))
    if kind == "not":
        return "not " * n + "true"
    if kind == "negation":
        return "-" * n + "m"
    if kind == "call":
        return "abs(" * n + "m" + ")" * n
    assert kind == "right-nested"
    return "m - (" * n + "m" + ")" * n


BOOL_KINDS = ("and", "or", "not")
KINDS = (*BOOL_KINDS, "+", "-", "*", "/", "negation", "call", "right-nested")


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_of_expression_nests_to_the_limit_and_compiles_and_runs(kind: str) -> None:
    """At MAX_DEPTH, the executive's code generation (Python's compiler refuses 200 nested brackets)
    compiles and evaluates it: the condition, the effect and what the log reads of it."""
    e = nested(kind, MAX_DEPTH)
    if kind in BOOL_KINDS:
        fsa = compile_source(mission(e))
        expr = fsa.transitions[0].condition
        assert expr.depth == MAX_DEPTH
        assert compile_expr(expr, frozenset())(None, {}, None) is (kind != "not" or MAX_DEPTH % 2 == 1)
        compile_reads(expr, frozenset())(None, {}, None)
    else:
        fsa = compile_source(mission(before=MOTIVATED + f"process P every 1 s {{ m = {e}; }}"))
        expr = fsa.processes[0].effects[0].value
        assert expr.depth == MAX_DEPTH
        names = frozenset({"m"})
        M = {"m": fixed(0.5)}
        assert math.isfinite(compile_expr(expr, names)(None, M, None))
        assert isinstance(compile_effect(expr, names)(None, M, None), int)


@pytest.mark.parametrize("kind", KINDS)
def test_one_level_more_is_an_error_at_its_line(tmp_path: Path, kind: str) -> None:
    e = nested(kind, MAX_DEPTH + 1)
    text = mission(e) if kind in BOOL_KINDS else mission(before=MOTIVATED + f"process P every 1 s {{ m = {e}; }}")
    code, output, path = checked(tmp_path, text)
    assert code == 1
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if e in ln)
    assert f"{path}:{line}:" in output and "expression nested too deeply" in output, output


def balanced(leaves: int) -> str:
    """A sum of ``leaves`` motivations, as a balanced tree (shallow, long)."""
    if leaves == 1:
        return "m"
    half = leaves // 2
    return f"({balanced(half)} + {balanced(leaves - half)})"


def test_an_expression_longer_than_the_limit_is_an_error_and_one_at_it_is_not(tmp_path: Path) -> None:
    at = balanced((MAX_SIZE + 1) // 2)  # n leaves and n - 1 sums
    assert compile_source(mission(before=MOTIVATED + f"process P every 1 s {{ m = {at}; }}"))
    text = mission(f"{balanced(MAX_SIZE // 2 + 1)} > 1", MOTIVATED)
    code, output, path = checked(tmp_path, text)
    line, col = where(text, "m + m")  # the sum begins at its first operand, inside the parentheses
    assert code == 1 and f"{path}:{line}:{col}: error: expression too long: more than 10,000" in output, output


# ------------------------------------------------------------------ triggers and assemblages written out
def chain(n: int, reverse: bool = False) -> str:
    """Triggers T0 = T1, ..., T(n-1) = bumped: written out, n levels."""
    lines = [f"trigger T{i} = T{i + 1};" for i in range(n - 1)] + [f"trigger T{n - 1} = bumped;"]
    return "\n".join(reversed(lines) if reverse else lines)


@pytest.mark.parametrize("reverse", [False, True], ids=["used before declared", "declared before used"])
def test_a_chain_of_triggers_nests_to_the_limit_and_no_deeper(tmp_path: Path, reverse: bool) -> None:
    """The condition is a level, each trigger another: MAX_DEPTH - 1 triggers fit; one more is an error (where
    the chain is first checked whole, or where a trigger already checked is used too deep)."""
    code, output, _ = checked(tmp_path, mission("T0", chain(MAX_DEPTH - 1, reverse)))
    assert code == 0, output
    code, output, path = checked(tmp_path, mission("T0", chain(MAX_DEPTH, reverse)))
    assert code == 1 and "nested too deeply" in output and f"{path}:" in output, output


def test_a_chain_of_assemblages_nests_to_the_limit_and_no_deeper(tmp_path: Path) -> None:
    def assemblages(n: int) -> str:
        return "\n".join([f"assemblage A{i} {{ A{i + 1} * 0.5; }}" for i in range(n - 1)]
                         + [f"assemblage A{n - 1} {{ Noise(); }}"])

    fsa = compile_source(mission(before=assemblages(MAX_DEPTH - 1), state="A0()"))
    weight = fsa.states[0].behavior.schemas[0].weight  # 0.5 * 0.5 * ...: one factor a level
    assert compile_expr(weight, frozenset())(None, {}, None) == 0.5 ** (MAX_DEPTH - 2)
    code, output, path = checked(tmp_path, mission(before=assemblages(MAX_DEPTH + 1), state="A0()"))
    assert code == 1 and "nested too deeply" in output, output


def test_a_trigger_whose_parameter_is_used_twice_nested_in_itself_is_an_error_not_a_hang(tmp_path: Path) -> None:
    """X(X(X(...))) with X(c) = c and c doubles at every level: 2^40 terms written out."""
    condition = "X(" * 40 + "bumped" + ")" * 40
    code, output, path = checked(tmp_path, mission(condition, "trigger X(c) = c and c;"))
    assert code == 1 and f"{path}:5:5: error: this transition, written out" in output and "too long" in output


def test_triggers_and_assemblages_that_double_at_every_level_are_errors_in_bounded_time_and_memory(
        tmp_path: Path) -> None:
    triggers = "trigger D0 = bumped;\n" + "\n".join(f"trigger D{i + 1} = D{i} or D{i};" for i in range(40))
    (tmp_path / "t.cdl").write_text(mission("D40", triggers))
    result = checked_in_a_process(tmp_path / "t.cdl")
    assert result.returncode == 1 and "too long: more than 10,000" in result.stderr, result.stderr
    nests = "assemblage B0 { Noise(); }\n" + "\n".join(f"assemblage B{i + 1} {{ B{i}; B{i}; }}" for i in range(40))
    (tmp_path / "a.cdl").write_text(mission(before=f'import "standard.cdl";\n{nests}', state="B40()"))
    result = checked_in_a_process(tmp_path / "a.cdl")
    assert result.returncode == 1 and "flattens to more than 1,000 motor schemas" in result.stderr, result.stderr


# ------------------------------------------------------------------ big inputs
BIG = [  # what, the mission (made when the test runs), what check says (None: it is fine)
    ("a 10 MB string", lambda: mission(state=f'Stop() {{ on enter {{ say "{"x" * 10_000_000}"; }} }}'),
     ":3:44: error: string too long: 10,000,000 characters, at most 4,096"),
    ("a 10 MB number", lambda: mission(f"t > 1{'0' * 10_000_000} s"), ":5:21: error: number too large"),
    ("a 10 MB name", lambda: mission(f"{'n' * 10_000_000} > 1"),
     ":5:17: error: name too long: 10,000,000 characters"),
    ("2 million comment lines", lambda: "// x\n" * 2_000_000 + mission(), None),
    ("10 MB of blanks", lambda: " \n" * 5_000_000 + mission(), None),
]


@pytest.mark.parametrize("what, text, expect", BIG, ids=[b[0] for b in BIG])
def test_megabytes_of_input_are_read_in_bounded_time_and_memory(tmp_path: Path, what: str,
                                                                text: Callable[[], str], expect: str | None) -> None:
    """Python's regex engine took 4.5 GB for a 10 MB string (a backtracking entry per character)."""
    path = tmp_path / "big.cdl"
    path.write_text(text(), encoding="utf-8")
    result = checked_in_a_process(path, seconds=60)
    if expect is None:
        assert result.returncode == 0, result.stderr[:500]
    else:
        assert result.returncode == 1 and f"{path}{expect}" in result.stderr, result.stderr[:500]
        assert max(len(line) for line in result.stderr.splitlines()) < 400  # a window of the line, not 10 MB


# ------------------------------------------------------------------ how many
def test_exceptions_beyond_the_limit_are_an_error_at_the_first_too_many(tmp_path: Path) -> None:
    exceptions = "\n".join(f"    exception X{i} when t > {i} s -> B;" for i in range(MAX_EXCEPTIONS + 1))
    text = f"mission M {{\n    start state A: Stop();\n    terminal state B;\n{exceptions}\n}}\n"
    code, output, path = checked(tmp_path, text)
    assert code == 1 and f"{path}:{4 + MAX_EXCEPTIONS}:15: error: too many exceptions: 201, at most 200" in output
    code, output, _ = checked(tmp_path, text.replace(f"    exception X{MAX_EXCEPTIONS} when", "// "))
    assert code == 0, output


def ring(states: int, anys: int, exceptions: int = 0) -> str:
    out = ["mission M {"] + [f"    {'start ' if i == 0 else ''}state S{i};" for i in range(states)]
    out += ["    terminal state End;"] + [f"    S{i} -> S{(i + 1) % states} when time_in_state > 1 s;"
                                        for i in range(states)]
    out += [f"    any -> End when t > {j + 1} s;" for j in range(anys)]
    out += [f"    exception X{j} when t > {j + 1} min -> End;" for j in range(exceptions)]
    return "\n".join(out + ["}"]) + "\n"


def test_any_and_exceptions_beyond_the_edges_limit_are_an_error_where_it_is_crossed(tmp_path: Path) -> None:
    """`any` is one edge per other non-terminal state, an exception one per state it guards: 250 states
    x 200 `any` lines reach MAX_EDGES exactly with the ring's 250, one line more is beyond."""
    states = 250
    anys = (MAX_EDGES - states) // states
    code, output, path = checked(tmp_path, ring(states, anys + 1))
    line = 2 + states + states + anys + 1
    assert code == 1 and f"{path}:{line}:5: error: too many transitions and exceptions" in output, output
    code, output, path = checked(tmp_path, ring(states, anys - 1, exceptions=2))  # the second one is too many
    assert code == 1 and f"{path}:{line}:5: error: too many transitions and exceptions" in output, output


def test_a_mission_at_the_edges_limit_is_accepted(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(structure, "MAX_EDGES", 30 * 30)  # the same count as at 50,000, faster
    code, output, _ = checked(tmp_path, ring(30, 29))
    assert code == 0, output
    code, output, _ = checked(tmp_path, ring(30, 30))
    assert code == 1 and "too many transitions" in output


# ------------------------------------------------------------------ constants check can know
@pytest.mark.parametrize("value", ["exp(709)", "1e308 * 1", "0 / 1", "1 / 1e-300", "-1e308 - 1e291", "exp(-1e300)"])
def test_constants_within_the_range_of_numbers_are_accepted(tmp_path: Path, value: str) -> None:
    code, output, _ = checked(tmp_path, mission(before=MOTIVATED + f"process P every 1 s {{ m = {value}; }}"))
    assert code == 0, output


@pytest.mark.parametrize("value, message", [
    ("m / (1 - 1)", "division by zero: the divisor is the constant 0"),
    ("1e300 * 1e10", "the constant 1e+300 * 1e+10 overflows"),
    ("-1e308 - 1e308", "overflows"),
    ("exp(709 + 1)", "the constant exp(710) overflows"),
    ("m * exp(exp(7))", "overflows"),
])
def test_constant_arithmetic_that_cannot_be_done_is_an_error(tmp_path: Path, value: str, message: str) -> None:
    code, output, path = checked(tmp_path, mission(before=MOTIVATED + f"process P every 1 s {{ m = {value}; }}"))
    assert code == 1 and f"{path}:2:" in output and message in output, output


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_every_finite_number_has_a_fixed_point_value(x: float) -> None:
    n = fixed(x)
    assert isinstance(n, int) and abs(Fraction(n) - Fraction(x) * SCALE) <= max(1, abs(x) * SCALE * 2 ** -52)


@pytest.mark.parametrize("x", [math.inf, -math.inf, math.nan])
def test_no_infinity_or_nan_has_one(x: float) -> None:
    with pytest.raises(NotFinite):
        fixed(x)


# ------------------------------------------------------------------ run-time faults
FAULTS = {  # name -> (mission, the expression that faults)
    "division in a process": (MOTIVATED + "process Drain every 1 s { m -= 0.25; }\n"
                              "process Ratio every 1 s { m = 0.1 / m; }", "0.1 / m"),
    "exp overflow in a process": ("motivation m = 0.5 range 0 .. 100;\n"
                                  "process Grow every 1 s { m = exp(t / 1 s * 100); }", "exp(t / 1 s * 100)"),
    "a write of infinity": ("motivation m = 0.5 range 0 .. 100;\n"
                            "process Grow every 1 s { m = m / 1e-300 / 1e-300; }", "m / 1e-300 / 1e-300"),
    "division in a condition": (MOTIVATED + "process Drain every 1 s { m -= 0.25; }\non 1 / m > 100 { m = 1; }",
                                "1 / m > 100"),
    "division in an assemblage's weight": (MOTIVATED + "process Drain every 1 s { m -= 0.25; }", "1 / m"),
    "division on entering the start state": ("motivation m = 0;", "1 / m"),
}


def fault_mission(name: str) -> str:
    text, _ = FAULTS[name]
    if name == "division in an assemblage's weight":
        return mission("t > 60 s", 'import "standard.cdl";\n' + text, state="Wander(noise_gain = 1 / m)")
    if name == "division on entering the start state":
        return mission("t > 60 s", text, state="Stop() { on enter { m = 1 / m; } }")
    return mission("t > 60 s", text)


def faulty_scenario(tmp_path: Path, text: str) -> Path:
    """A scenario on the office running the mission ``text`` (m.cdl), 120 s from home."""
    (tmp_path / "m.cdl").write_text(text)
    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"name: faulty\nmap: {ROOT / 'maps' / 'office.yaml'}\nmission: m.cdl\n"
                        "seed: 1\ntick: 0.1 s\nduration: 120 s\nrobot:\n  start: home\n")
    return scenario


@pytest.mark.parametrize("name", list(FAULTS))
def test_a_run_time_fault_ends_the_simulation_with_a_fault_at_the_expression_and_exit_1(tmp_path: Path,
                                                                                        name: str) -> None:
    text = fault_mission(name)
    scenario = faulty_scenario(tmp_path, text)
    log = tmp_path / "run.jsonl"
    with time_limit(60):
        result = CliRunner().invoke(main, ["sim", "--scenario", str(scenario), "--log", str(log)])
    line, col = where(text, FAULTS[name][1])
    assert result.exit_code == 1, result.output
    assert result.output.startswith(f"{tmp_path / 'm.cdl'}:{line}:{col}: error: run-time fault in state A at t = ")
    assert "^" in result.output.splitlines()[2] and "internal error" not in result.output
    events = [json.loads(x) for x in log.read_text().splitlines()]
    fault = next(i for i, e in enumerate(events) if e["type"] == "fault")
    assert events[fault]["kind"] == "arithmetic" and events[fault]["source"] == f"m.cdl:{line}:{col}"
    assert [e["type"] for e in events[fault + 1:]] == ["sample", "end"]  # nothing more ran
    assert events[-1]["outcome"] == "fault" and events[-1]["t"] == events[fault]["t"]


def test_a_run_time_fault_in_a_batch_worker_stops_the_batch_with_its_position(tmp_path: Path) -> None:
    """The fault reaches the main process whole (it was a BrokenProcessPool: the error did not unpickle)."""
    text = fault_mission("division in a process")
    scenario = faulty_scenario(tmp_path, text)
    with time_limit(60):
        result = CliRunner().invoke(main, ["batch", "--scenario", str(scenario), "--runs", "2",
                                           "--workers", "2"])
    line, col = where(text, FAULTS["division in a process"][1])
    assert result.exit_code == 1, result.output
    assert f"{tmp_path / 'm.cdl'}:{line}:{col}: error: run-time fault" in result.output, result.output


def test_a_run_time_fault_on_the_robot_stops_it_logs_the_fault_and_exits_1(tmp_path: Path) -> None:
    """Against `nomad-sim` (both in lockstep): after the fault the robot gets `st`, and no motion command again."""
    text = mission("AtGoal(east) or 1 / m > 100", 'import "standard.cdl";\n' + MOTIVATED
                   + "process Drain every 1 s { m -= 0.25; }", state="GoTo(east)")
    (tmp_path / "m.cdl").write_text(text)
    sim = subprocess.Popen([sys.executable, "-m", "missionctl", "nomad-sim", "--pty", "--empty", "--lockstep",
                            "--trace"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        port = sim.stdout.readline().strip()
        run = subprocess.run([sys.executable, "-m", "missionctl", "run", "--robot", "nomad", "--port", port,
                              "--map", str(ROOT / "tests" / "data" / "exec" / "two_rooms.yaml"), "--lockstep",
                              "--log", str(tmp_path / "run.jsonl"), str(tmp_path / "m.cdl")],
                             stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60, cwd=ROOT)
    finally:
        sim.send_signal(signal.SIGINT)
        trace = sim.communicate(timeout=10)[1]
    line, col = where(text, "AtGoal(east) or 1 / m > 100")
    assert run.returncode == 1, run.stderr
    assert f"m.cdl:{line}:{col}: error: run-time fault in state A" in run.stderr
    assert f"fault (arithmetic): division by zero at m.cdl:{line}:{col}" in run.stderr  # the running commentary
    events = [json.loads(x) for x in (tmp_path / "run.jsonl").read_text().splitlines()]
    fault = next(i for i, e in enumerate(events) if e["type"] == "fault")
    assert [e["type"] for e in events[fault + 1:]] == ["sample", "end"] and events[-1]["outcome"] == "fault"
    commands = [x.split("command: ")[1] for x in trace.splitlines() if "command: " in x]
    motions = [i for i, c in enumerate(commands) if c.startswith("vm")]
    assert motions and commands[motions[-1] + 1] == "st"  # it was moving, then stopped, for good


def test_an_error_outside_the_missions_expressions_is_still_an_internal_error() -> None:
    """Arithmetic errors are the mission's only when one of its expressions raised them."""
    from missionctl.executive.expressions import fault_of

    try:
        _ = 1 / 0
    except ZeroDivisionError as e:
        assert fault_of(e) is None
    f = compile_expr(ast.Binary("/", ast.Number(1.0), ast.Name("x")), frozenset({"x"}))
    with pytest.raises(ZeroDivisionError) as raised:
        f(None, {"x": 0}, None)
    assert fault_of(raised.value) is not None


def test_a_weight_that_overflows_to_infinity_stops_the_robot_with_a_fault_at_its_state(tmp_path: Path) -> None:
    """Float arithmetic raises nothing for 1e308 * 10: the motor command itself is checked before it is sent."""
    text = mission("t > 60 s", 'import "standard.cdl";\nmotivation m = 0.5 range 0 .. 100;\n'
                   "process Grow every 1 s { m += 10; }",
                   state="Wander(noise_gain = 1e308 * m)")
    scenario = faulty_scenario(tmp_path, text)
    log = tmp_path / "run.jsonl"
    with time_limit(60):
        result = CliRunner().invoke(main, ["sim", "--scenario", str(scenario), "--log", str(log)])
    assert result.exit_code == 1 and "the motor command is not a number" in result.output, result.output
    events = [json.loads(x) for x in log.read_text().splitlines()]
    assert events[-1]["outcome"] == "fault"
    assert all(math.isfinite(v) for e in events if e["type"] == "sample" for v in e["pose"])


@pytest.mark.parametrize("setting", ["sphere = 1e6 m", "safety_margin = 1e308 m"])  # the reach, the margin
def test_an_avoidance_that_reaches_beyond_the_map_is_checked_and_driven_in_bounded_time(tmp_path: Path,
                                                                                         setting: str) -> None:
    """A reach or margin larger than the map spans what the map's own diagonal spans: the planner's centring
    and `check --map`'s widest route search no farther (a 1e6 m sphere once asked for 83 GB, 1e308 m overflowed)."""
    text = mission("t > 3 s", 'import "standard.cdl";', state=f"GoTo(fax_room, {setting})")
    scenario = faulty_scenario(tmp_path, text)
    with time_limit(60):
        checked_ = CliRunner().invoke(main, ["check", str(tmp_path / "m.cdl"), "--map", "office"])
        ran = CliRunner().invoke(main, ["sim", "--scenario", str(scenario), "--quiet", "--json"])
    assert checked_.exit_code == 0, checked_.output
    if "safety_margin" in setting:  # it cannot pass the fax room's door: said, with the margin that would
        assert "the largest margin that fits is 0.45 m" in checked_.output
    assert ran.exit_code == 0 and json.loads(ran.output)["outcome"] == "B", ran.output
