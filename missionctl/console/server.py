"""One run's console: the hub on the event stream, the operator's input, and uvicorn serving the page.

The run keeps the main thread (Ctrl-C and the robot's stop work as without a
console); uvicorn runs its event loop in a thread of its own, on a socket bound
here first, so the address (and a port 0's real port) is known and printed
before the run starts. The server stops when the run ends, unless ``hold``:
then ``wait()`` serves the finished run until Ctrl-C.
"""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable
from typing import Any

from missionctl.console.controls import ConsoleInput, Controls
from missionctl.console.hub import Hub
from missionctl.diagnostics import BadInput

#: how long (s) the server may take to start before the run goes on without it failing silently
START_TIMEOUT = 10.0


def parse_address(text: str) -> tuple[str, int]:
    """``[HOST:]PORT`` (``8000``, ``0.0.0.0:8000``, ``[::1]:8000``) -> (host, port); ValueError if not."""
    host, sep, port = text.rpartition(":")
    if not sep:
        host, port = "127.0.0.1", text
    host = host.strip("[]") or "127.0.0.1"
    if not port.isdigit() or not 0 <= int(port) <= 65535:
        raise ValueError(f"expected [HOST:]PORT with PORT 0 to 65535, got '{text}'")
    return host, int(port)


def describe(mission: Any, floor_map: Any, controls: Controls) -> dict[str, Any]:
    """``GET /api/mission``: what the page draws once (map, FSA, motivations) and the controls it offers."""
    from missionctl.console.diagram import layout

    def ring(coords: Any) -> list[list[float]]:
        return [[round(x, 3), round(y, 3)] for x, y in coords]

    def rings(polygon: Any) -> list[list[list[float]]]:  # the outline, then its holes (the outer wall has one)
        return [ring(polygon.exterior.coords), *(ring(r.coords) for r in polygon.interiors)]

    marks = mission.thresholds()
    return {
        "mission": mission.name,
        "simulated": controls.simulated,
        "map": {"name": floor_map.name, "bounds": [round(v, 3) for v in floor_map.bounds()],
                "walls": [rings(w) for w in floor_map.walls], "obstacles": [rings(o) for o in floor_map.obstacles],
                "rooms": [{"name": r.name, "polygon": ring(r.polygon.exterior.coords),
                           "door": [list(p) for p in r.door]}
                          for r in floor_map.rooms.values()],
                "places": [{"name": p.name, "at": [p.x, p.y]} for p in floor_map.places.values()]},
        "fsa": layout(mission),
        "motivations": [{"name": m.name, "initial": m.initial, "range": [m.lo, m.hi],
                         "thresholds": sorted(marks.get(m.name, ()))} for m in mission.motivations],
        "controls": controls.describe(),
    }


class Console:
    """A context manager around a run: serving while it runs, stopped (or held) after it."""

    def __init__(self, address: str, mission: Any, floor_map: Any, *, pace: Any = None, hold: bool = False,
                 say: Callable[[str], None] = print) -> None:
        from missionctl.console.app import Served

        self.host, self.port = parse_address(address)
        self.pace = pace
        self.hold = hold
        self._say = say
        self.hub = Hub(simulated=pace is not None, mission=mission)
        self.input = ConsoleInput()
        self.controls = Controls.of(mission, floor_map, simulated=pace is not None)
        self._mission = describe(mission, floor_map, self.controls)
        self._served = Served.at(self.host, self.port)
        self._server: Any = None
        self._thread: threading.Thread | None = None
        if pace is not None:
            pace.on_hold = self.hub.flush

    @property
    def url(self) -> str:
        return self._served.url

    def on_tick(self, world: Any) -> None:
        """``SimRobot.on_tick``: show the world, then keep to the pace (which may hold the run here)."""
        self.hub.watch(world)
        self.pace(world.t)

    def __enter__(self) -> Console:
        import uvicorn

        from missionctl.console.app import create_app

        family = socket.AF_INET6 if ":" in self.host else socket.AF_INET
        try:
            sock = socket.create_server((self.host, self.port), family=family)
        except OSError as e:
            raise BadInput.at(f"--console: cannot listen on {self.host}:{self.port}: {e.strerror or e}") from None
        self._served.port = sock.getsockname()[1]
        app = create_app(self.hub, self.controls, self.input, self._mission, self._served, self.pace)
        config = uvicorn.Config(app, log_level="warning", access_log=False, lifespan="off", proxy_headers=False,
                                server_header=False, timeout_graceful_shutdown=2)
        self._server = uvicorn.Server(config)
        self._thread = threading.Thread(target=self._server.run, kwargs={"sockets": [sock]}, name="console",
                                        daemon=True)
        self._thread.start()
        deadline = time.monotonic() + START_TIMEOUT
        while not self._server.started and self._thread.is_alive() and time.monotonic() < deadline:
            time.sleep(0.01)
        if not self._server.started:
            raise RuntimeError("the console's web server did not start")
        self._say(f"console: {self.url}")
        return self

    def __exit__(self, kind: Any, *exc: Any) -> None:
        """The run is over: the streams end; the server stops, unless it is to hold a finished run."""
        self.hub.close()
        if self.pace is not None:
            self.pace.release()
        if not (self.hold and kind is None):
            self.stop()

    def wait(self) -> None:
        """With ``hold``, after the run: serve the finished run until Ctrl-C, then stop."""
        if not self.hold or self._thread is None or not self._thread.is_alive():
            return
        self._say(f"console: the run is over; still serving {self.url} (Ctrl-C to stop)")
        try:
            while self._thread.is_alive():
                self._thread.join(0.5)
        except KeyboardInterrupt:
            pass
        finally:
            self.stop()

    def stop(self) -> None:
        if self._server is not None:
            self._server.should_exit = True
        if self._thread is not None:
            self._thread.join(5.0)
