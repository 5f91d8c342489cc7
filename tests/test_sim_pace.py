"""Pace: simulated time held to K x the wall clock, paused, stepped and sped up from another thread."""

from __future__ import annotations

import threading

import pytest
from hypothesis import given
from hypothesis import strategies as st

from missionctl.robots.sim.pace import Pace


class FakeClock:
    """A wall clock that moves only when the pace waits on it."""

    def __init__(self) -> None:
        self.now = 100.0
        self.waited = 0.0

    def __call__(self) -> float:
        return self.now

    def wait(self, cond: threading.Condition, timeout: float | None) -> None:
        assert timeout is not None, "a pace that is not paused never waits without a timeout"
        self.now += timeout
        self.waited += timeout


@given(st.floats(0.1, 100.0), st.integers(1, 400))
def test_mission_time_runs_at_k_times_the_wall_clock(speed, ticks):
    clock = FakeClock()
    pace = Pace(speed, clock=clock, wait=clock.wait)
    for i in range(ticks + 1):
        pace(round(i * 0.1, 9))
    assert clock.now - 100.0 == pytest.approx(ticks * 0.1 / speed, abs=1e-6)


def test_a_new_speed_counts_from_now_without_catching_up():
    clock = FakeClock()
    pace = Pace(1.0, clock=clock, wait=clock.wait)
    for i in range(11):
        pace(i * 0.1)
    assert clock.now == pytest.approx(101.0)
    pace.set_speed(10.0)
    clock.now += 5.0  # the wall clock ran on while the speed changed: no burst of ticks to make up for it
    for i in range(11, 22):
        pace(i * 0.1)
    assert clock.now == pytest.approx(106.0 + 1.0 / 10)
    with pytest.raises(ValueError):
        pace.set_speed(0.0)


def test_pause_holds_the_simulation_step_runs_one_tick_and_resume_goes_on():
    """A simulation thread as fast as it goes; the test thread pauses, steps and resumes it."""
    held = threading.Event()
    pace = Pace(1e9, on_hold=held.set)
    done = threading.Event()
    ticks: list[float] = []

    def simulate() -> None:
        t = 0.0
        while not done.is_set():
            t = round(t + 0.1, 9)
            ticks.append(t)
            pace(t)

    worker = threading.Thread(target=simulate, daemon=True)
    worker.start()
    try:
        pace.pause()
        assert held.wait(5), "the simulation did not hold"
        assert pace.paused
        at = len(ticks)
        assert not worker.join(0.05) and len(ticks) == at  # held: no tick passes
        held.clear()
        pace.step(0.1)
        assert held.wait(5)
        assert len(ticks) == at + 1 and pace.paused  # exactly one tick, then held again
        held.clear()
        pace.step(1.0)
        assert held.wait(5)
        assert len(ticks) == at + 11
        pace.resume()
        assert not pace.paused
        while len(ticks) < at + 100:
            worker.join(0.01)
    finally:
        done.set()
        pace.release()
        worker.join(5)
    assert not worker.is_alive()


def test_release_lets_a_held_simulation_finish():
    pace = Pace(1.0, paused=True)
    worker = threading.Thread(target=pace, args=(0.1,), daemon=True)
    worker.start()
    worker.join(0.05)
    assert worker.is_alive()
    pace.release()
    worker.join(5)
    assert not worker.is_alive()
