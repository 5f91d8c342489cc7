"""Ticks per second of a whole mission run: the no_helpers scenario with only the summary sink.

One tick is everything the architecture does in a control cycle: the world's
sense + move, the motivational processes and reactions, the FSA's exceptions
and transitions, the motor schemas of the current assemblage. The real-time
factor is simulated seconds per wall-clock second (the scenario ticks at 10 Hz).

Baseline, measured in the same run: the world alone replaying the mission's
own drive commands (sense + move along the same trajectory, no executive), so
the figure shows what the executive costs on top of the simulator. Target: >= 10,000
ticks/s (1,000x real time at 10 Hz) on one core. MissionLab's simulator ran
about 10x real time.
"""

from __future__ import annotations

import time

from missionctl.app import prepare, simulate
from missionctl.robots.sim.scenario import build_robot

REPEATS = 5


def mission_rate(prepared) -> tuple[float, float, int]:
    """(ticks/s, real-time factor, ticks) of the best of REPEATS runs, process time."""
    best = None
    for _ in range(REPEATS):
        start = time.process_time()
        summary = simulate(prepared)
        cpu = time.process_time() - start
        if best is None or cpu < best[0]:
            best = (cpu, summary)
    cpu, summary = best
    return summary.ticks / cpu, summary.sim_time / cpu, summary.ticks


def world_rate(prepared) -> float:
    """Sense + drive + advance of the scenario's world replaying the mission's own drive commands."""
    from missionctl.app import places_of
    from missionctl.events import EventStream
    from missionctl.executive.executive import Executive

    robot = build_robot(prepared.scenario, floor_map=prepared.floor_map)
    commands: list[tuple[float, float, float | None]] = []
    drive = robot.drive

    def record(vx: float, vy: float, full_speed: float | None = None) -> None:  # what the mission asked
        commands.append((vx, vy, full_speed))
        drive(vx, vy, full_speed)

    robot.drive = record
    Executive(prepared.mission, robot, EventStream(), planner=prepared.planner,
              places=places_of(prepared.floor_map), seed=prepared.scenario.seed).run(prepared.scenario.duration)
    best = 0.0
    for _ in range(REPEATS):
        robot = build_robot(prepared.scenario, floor_map=prepared.floor_map)
        start = time.process_time()
        for vx, vy, full in commands:
            robot.sense()
            robot.drive(vx, vy, full)
            robot.advance()
        best = max(best, len(commands) / (time.process_time() - start))
    return best


def main() -> None:
    prepared = prepare("no_helpers")
    simulate(prepared)  # warm caches (planner decomposition, sonar grid)
    rate, factor, ticks = mission_rate(prepared)
    base = world_rate(prepared)
    print(f"no_helpers: {ticks} ticks, {rate:,.0f} ticks/s, {factor:,.0f}x real time (target >= 10,000 ticks/s)")
    print(f"baseline, world alone (sense + move, no executive): {base:,.0f} ticks/s;"
          f" the executive costs {1e6 / rate - 1e6 / base:.1f} us a tick")


if __name__ == "__main__":
    main()
