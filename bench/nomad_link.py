"""Nomad link: host CPU per control cycle, and the cycle rate on a throttled line vs the wire limit.

A control cycle is what the executive does each tick: ``sense()`` then
``drive()``, one vm exchange. The software robot runs in a thread on a real
pseudo-terminal pair and paces its replies to the baud rate (each exchange
takes (request + reply) * 10 / baud s); the wire limit is that figure's
inverse. Targets: < 1 ms host CPU per cycle, >= 95 % of the wire limit.
"""

from __future__ import annotations

import threading
import time

from missionctl.robots.nomad.codec import frame_size
from missionctl.robots.nomad.driver import connect
from missionctl.robots.nomad.server import FaultPlan, KinematicBody, NomadServer, PtyChannel

SECONDS = 3.0


def measure(baud: int | None) -> tuple[float, float, float]:
    """(cycles per second, host CPU ms per cycle, wire-limit cycles per second)."""
    channel = PtyChannel()
    server = NomadServer(KinematicBody(), faults=FaultPlan(baud=baud))
    stop = threading.Event()
    thread = threading.Thread(target=server.serve, args=(channel, stop), daemon=True)
    thread.start()
    try:
        with connect(channel.path, baud or 38400, (0.0, 0.0, 0.0)) as robot:
            exchange = frame_size(6) + frame_size(robot.mask.state_length())
            limit = baud / (10 * exchange) if baud else float("inf")
            n, t0, c0 = 0, time.perf_counter(), time.thread_time()
            while time.perf_counter() - t0 < SECONDS:
                robot.sense()
                robot.drive(0.2, 0.05)
                n += 1
            wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    finally:
        stop.set()
        thread.join(2)
        channel.close()
    return n / wall, 1000 * cpu / n, limit


def main() -> None:
    rate, cpu, _ = measure(None)
    print(f"nomad link, unthrottled pty: {rate:.0f} cycles/s, host CPU {cpu:.3f} ms/cycle (target < 1 ms)")
    for baud in (9600, 38400):
        rate, cpu, limit = measure(baud)
        print(f"nomad link at {baud} baud: {rate:.2f} cycles/s of a wire limit of {limit:.2f} "
              f"({100 * rate / limit:.1f} %, target >= 95 %), host CPU {cpu:.3f} ms/cycle")


if __name__ == "__main__":
    main()
