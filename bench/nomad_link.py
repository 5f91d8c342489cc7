"""Nomad link: host CPU per control cycle, and the cycle rate on a line paced to its baud rate vs the wire limit.

A control cycle is what the executive does each tick: ``sense()`` then
``drive()``, one vm exchange. The wire limit is computed from the frame sizes
and the baud rate alone (ndirect-protocol.md, 8N1: 10 bits a byte):

    vm(t, s, r)          1 start + 2 length + 1 opcode + 6 payload + 1 checksum + 1 end = 12 bytes
    the state reply      the same 6 around the driver's mask's 40 bytes of state:
                         8 infrared (16 nibbles) + 16 sonar + 3 bumpers + 6 (x, y, steer)
                         + 1 motor status + 4 time + 2 voltages                      = 46 bytes
    limit                baud / (10 * (12 + 46)) cycles per second

The line is a relay between the driver's pseudo-terminal and the software
robot's socket that lets each direction's bytes through at the baud rate, as a
UART does (a chunk arrives when its last byte would); the robot answers at
once. So the rate is measured on a line paced on its own, not against the
robot's pacing formula; the relay also counts the bytes, to check the frame
sizes above. The baseline, in the same run: the same cycles on an unpaced pty.
Targets: < 1 ms host CPU per cycle, >= 95 % of the wire limit.
"""

from __future__ import annotations

import os
import select
import socket
import threading
import time
import tty

from missionctl.robots.nomad.driver import connect
from missionctl.robots.nomad.server import KinematicBody, NomadServer, PtyChannel

SECONDS = 3.0
VM_FRAME, STATE_FRAME = 1 + 2 + 1 + 6 + 1 + 1, 6 + (8 + 16 + 3 + 6 + 1 + 4 + 2)
BITS_PER_BYTE = 10  # 8N1: start bit, 8 data bits, stop bit


def wire_limit(baud: int) -> float:
    """Cycles per second the line allows: one vm and one state reply per cycle."""
    return baud / (BITS_PER_BYTE * (VM_FRAME + STATE_FRAME))


class PacedLine:
    """A serial line between a pty (the host's end, ``path``) and a socket (the robot's), paced at ``baud``."""

    def __init__(self, baud: int):
        self.baud = baud
        self._host, slave = os.openpty()
        tty.setraw(slave)
        self._slave = slave
        self.path = os.ttyname(slave)
        self.robot_end, self._robot = socket.socketpair()
        self.sent = {"host": 0, "robot": 0}  # bytes each side put on the line
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._relay, daemon=True)
        self._thread.start()

    def _relay(self) -> None:
        # per direction: (due, bytes) in order, and when the line is next free
        queues: dict[str, list[tuple[float, bytes]]] = {"host": [], "robot": []}
        free = {"host": 0.0, "robot": 0.0}
        while not self._stop.is_set():
            now = time.perf_counter()
            dues = [q[0][0] for q in queues.values() if q]
            timeout = max(0.0, min(dues) - now) if dues else 0.05
            ready, _, _ = select.select([self._host, self._robot], [], [], timeout)
            now = time.perf_counter()
            for fd in ready:
                side = "host" if fd == self._host else "robot"
                try:
                    data = os.read(self._host, 4096) if side == "host" else self._robot.recv(4096)
                except OSError:
                    return
                if not data:
                    return
                self.sent[side] += len(data)
                free[side] = max(free[side], now) + len(data) * BITS_PER_BYTE / self.baud
                queues[side].append((free[side], data))
            for side, q in queues.items():
                while q and q[0][0] <= time.perf_counter():
                    data = q.pop(0)[1]
                    if side == "host":
                        self._robot.sendall(data)
                    else:
                        os.write(self._host, data)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2)
        for fd in (self._host, self._slave):
            os.close(fd)
        self._robot.close()
        self.robot_end.close()


def cycles(port: str, baud: int, line: PacedLine | None = None) -> tuple[float, float, float]:
    """(cycles per second, host CPU ms per cycle, bytes a cycle on ``line``) for ``SECONDS`` of sense() + drive()."""
    counted = (lambda: sum(line.sent.values())) if line is not None else (lambda: 0)
    with connect(port, baud, (0.0, 0.0, 0.0)) as robot:
        robot.sense()
        n, t0, c0, b0 = 0, time.perf_counter(), time.thread_time(), counted()
        while time.perf_counter() - t0 < SECONDS:
            robot.drive(0.2, 0.05)
            robot.sense()
            n += 1
        wall, cpu, sent = time.perf_counter() - t0, time.thread_time() - c0, counted() - b0
    return n / wall, 1000 * cpu / n, sent / n


def served(channel: object) -> tuple[threading.Event, threading.Thread]:
    stop = threading.Event()
    thread = threading.Thread(target=NomadServer(KinematicBody()).serve, args=(channel, stop), daemon=True)
    thread.start()
    return stop, thread


def unpaced() -> tuple[float, float, float]:
    channel = PtyChannel()
    stop, thread = served(channel)
    try:
        return cycles(channel.path, 38400)
    finally:
        stop.set()
        thread.join(2)
        channel.close()


def paced(baud: int) -> tuple[float, float, float]:
    """(cycles per second, host CPU ms per cycle, bytes on the line per cycle)."""
    line = PacedLine(baud)
    stop, thread = served(line.robot_end)
    try:
        return cycles(line.path, baud, line)
    finally:
        stop.set()
        thread.join(2)
        line.close()


def main() -> None:
    rate, cpu, _ = unpaced()
    print(f"baseline, unpaced pty: {rate:.0f} cycles/s, host CPU {cpu:.3f} ms/cycle (target < 1 ms)")
    for baud in (9600, 38400):
        rate, cpu, per_cycle = paced(baud)
        limit = wire_limit(baud)
        print(f"line paced at {baud} baud: {rate:.2f} cycles/s of a wire limit of {limit:.2f} "
              f"({100 * rate / limit:.1f} %, target >= 95 %), host CPU {cpu:.3f} ms/cycle; "
              f"{per_cycle:.1f} bytes a cycle on the line (frames: {VM_FRAME + STATE_FRAME})")


if __name__ == "__main__":
    main()
