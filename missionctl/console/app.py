"""The console's web application (Starlette): the page, its JSON interface and its guard.

Routes (docs/console.md has the fields):

- ``GET /`` the page, ``GET /console.js`` and ``/console.css`` its script and style,
  from the package, by fixed names (no request names a file);
- ``GET /api/mission`` what does not change: map, FSA diagram, motivations, controls;
- ``GET /api/state`` where the run is now;
- ``GET /api/stream`` server-sent events: every log record (``event: log``, its index
  as the id, so a reconnecting page resumes), and in simulation the world's live
  view (``event: live``);
- ``POST /api/event`` an operator event (request, press, sound, set), 202 or 400;
- ``POST /api/clock`` pause, resume, step or speed of a simulation.

The guard refuses, before any route runs: a ``Host`` that is not the served
address (DNS rebinding), a missing or wrong token where one is needed, and a
cross-site or non-JSON POST.
"""

from __future__ import annotations

import asyncio
import ipaddress
import json
import secrets
from dataclasses import dataclass
from importlib import resources
from typing import Any

from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import JSONResponse, Response, StreamingResponse
from starlette.routing import Route
from starlette.types import ASGIApp, Receive, Scope, Send

from missionctl.console.controls import ConsoleInput, Controls
from missionctl.console.hub import Hub

#: the largest event a page may post (bytes)
MAX_BODY = 4096
#: a comment line on an idle stream this often (s), so proxies and browsers keep it open
KEEP_ALIVE = 15.0
_PAGES = {"/": ("index.html", "text/html; charset=utf-8"),
          "/console.js": ("console.js", "text/javascript; charset=utf-8"),
          "/console.css": ("console.css", "text/css; charset=utf-8")}
_HEADERS = {
    # the page may load and talk to nothing but this server
    "Content-Security-Policy": "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; "
                               "img-src 'self' data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'",
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Cache-Control": "no-store",
}


@dataclass
class Served:
    """Where the console listens, and the token a request must carry there (None on loopback)."""

    host: str
    port: int
    token: str | None

    @classmethod
    def at(cls, host: str, port: int) -> Served:
        return cls(host, port, None if _loopback(host) else secrets.token_urlsafe(18))

    @property
    def url(self) -> str:
        host = "127.0.0.1" if self.host in ("", "0.0.0.0", "::") else self.host
        host = f"[{host}]" if ":" in host else host
        return f"http://{host}:{self.port}/" + (f"?token={self.token}" if self.token else "")

    def allows_host(self, header: str) -> bool:
        """Whether a request's ``Host`` names this server (a DNS name pointing here is a rebinding attack)."""
        name, port = _split_host(header)
        if port != self.port or not name:
            return False
        if self.host in ("", "0.0.0.0", "::"):  # every address of the machine: any address, never a name
            return name == "localhost" or _is_ip(name)
        if _loopback(self.host):
            return name == "localhost" or (_is_ip(name) and ipaddress.ip_address(name).is_loopback)
        return name == self.host.strip("[]")


def _loopback(host: str) -> bool:
    if host == "localhost":
        return True
    return _is_ip(host) and ipaddress.ip_address(host.strip("[]")).is_loopback


def _is_ip(name: str) -> bool:
    try:
        ipaddress.ip_address(name.strip("[]"))
        return True
    except ValueError:
        return False


def _split_host(header: str) -> tuple[str, int | None]:
    header = header.strip().lower()
    if header.startswith("["):
        name, _, rest = header[1:].partition("]")
        port = rest[1:] if rest.startswith(":") else ""
    else:
        name, _, port = header.rpartition(":") if ":" in header else (header, "", "")
    return name, int(port) if port.isdigit() else (80 if not port else None)


class Guard:
    """ASGI middleware: Host, token and POST checks on every request, before any route."""

    def __init__(self, app: ASGIApp, served: Served) -> None:
        self.app = app
        self.served = served

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            refusal = self.refuse(Request(scope))
            if refusal is not None:
                status, reason = refusal
                await JSONResponse({"error": reason}, status, headers=_HEADERS)(scope, receive, send)
                return
        await self.app(scope, receive, send)

    def refuse(self, request: Request) -> tuple[int, str] | None:
        host = request.headers.get("host", "")
        if not self.served.allows_host(host):
            return 403, f"Host '{host}' is not the address this console serves"
        token = self.served.token
        if token is not None:
            given = request.query_params.get("token") or request.headers.get("authorization", "")
            given = given.removeprefix("Bearer ").strip()
            if not secrets.compare_digest(given.encode(), token.encode()):
                return 401, "this console needs its token (printed when it started): ?token=... or " \
                            "'Authorization: Bearer ...'"
        if request.method == "POST":
            origin = request.headers.get("origin")
            if origin is not None and origin != f"http://{host}":
                return 403, f"a page from {origin} may not post to this console"
            if request.headers.get("content-type", "").split(";")[0].strip() != "application/json":
                return 415, "post JSON, with 'Content-Type: application/json'"
        return None


def create_app(hub: Hub, controls: Controls, operator: ConsoleInput, mission: dict[str, Any], served: Served,
               pace: Any = None) -> ASGIApp:
    """The console of one run: ``pace`` (robots.sim.pace.Pace) in simulation, None on a real robot."""
    pages = {path: (resources.files("missionctl.console").joinpath("static", name).read_bytes(), media)
             for path, (name, media) in _PAGES.items()}

    async def page(request: Request) -> Response:
        body, media = pages[request.url.path]
        return Response(body, media_type=media, headers=_HEADERS)

    async def get_mission(request: Request) -> Response:
        return JSONResponse(mission, headers=_HEADERS)

    async def get_state(request: Request) -> Response:
        state = hub.snapshot()
        state["clock"] = None if pace is None else {"paused": pace.paused, "speed": pace.speed}
        return JSONResponse(state, headers=_HEADERS)

    async def stream(request: Request) -> Response:
        after = request.headers.get("last-event-id", "")
        q: asyncio.Queue = asyncio.Queue()
        backlog, over = hub.subscribe(q, int(after) if after.isdigit() else -1)

        async def events() -> Any:
            try:
                yield "retry: 1000\n\n"
                for item in backlog:
                    yield _sse(item)
                if over:
                    return
                while True:
                    try:
                        item = await asyncio.wait_for(q.get(), KEEP_ALIVE)
                    except TimeoutError:
                        yield ": still here\n\n"
                        continue
                    if item is None:
                        return
                    yield _sse(item)
            finally:
                hub.unsubscribe(q)

        return StreamingResponse(events(), media_type="text/event-stream",
                                 headers={**_HEADERS, "X-Accel-Buffering": "no"})

    async def post_event(request: Request) -> Response:
        data = await _json(request)
        if isinstance(data, Response):
            return data
        try:
            event = controls.event(data)
        except ValueError as e:
            return JSONResponse({"error": str(e)}, 400, headers=_HEADERS)
        if not hub.running:
            return JSONResponse({"error": "the run is over"}, 409, headers=_HEADERS)
        operator.put(event)
        return JSONResponse({"accepted": event.record()}, 202, headers=_HEADERS)

    async def post_clock(request: Request) -> Response:
        if pace is None:
            return JSONResponse({"error": "a real robot keeps its own time: only a simulation has a clock"}, 400,
                                headers=_HEADERS)
        data = await _json(request)
        if isinstance(data, Response):
            return data
        try:
            _clock(pace, data)
        except ValueError as e:
            return JSONResponse({"error": str(e)}, 400, headers=_HEADERS)
        return JSONResponse({"paused": pace.paused, "speed": pace.speed}, headers=_HEADERS)

    routes = [Route(path, page) for path in pages]
    routes += [Route("/api/mission", get_mission), Route("/api/state", get_state), Route("/api/stream", stream),
               Route("/api/event", post_event, methods=["POST"]), Route("/api/clock", post_clock, methods=["POST"])]
    return Guard(Starlette(routes=routes), served)


def _clock(pace: Any, data: Any) -> None:
    if not isinstance(data, dict) or data.get("action") not in ("pause", "resume", "step", "speed"):
        raise ValueError("expected {\"action\": \"pause\" | \"resume\" | \"step\" | \"speed\", ...}")
    action = data["action"]
    if action == "pause":
        pace.pause()
    elif action == "resume":
        pace.resume()
    elif action == "step":
        seconds = data.get("seconds", 0.1)
        if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or not 0 < seconds <= 3600:
            raise ValueError("a step's 'seconds' is a number above 0 and at most 3600")
        pace.step(float(seconds))
    else:
        speed = data.get("speed")
        if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not 0.01 <= speed <= 10000:
            raise ValueError("'speed' is a number from 0.01 to 10000 (mission seconds per wall-clock second)")
        pace.set_speed(float(speed))


async def _json(request: Request) -> Any:
    """The posted JSON, or the 400 that says why it is none."""
    body = b""
    async for chunk in request.stream():
        body += chunk
        if len(body) > MAX_BODY:
            return JSONResponse({"error": f"an event is at most {MAX_BODY} bytes"}, 400, headers=_HEADERS)
    try:
        return json.loads(body)
    except (ValueError, UnicodeDecodeError) as e:
        return JSONResponse({"error": f"not JSON: {e}"}, 400, headers=_HEADERS)


def _sse(item: Any) -> str:
    name, ident, data = item
    head = f"event: {name}\n" + (f"id: {ident}\n" if ident is not None else "")
    return head + f"data: {json.dumps(data, separators=(',', ':'))}\n\n"
