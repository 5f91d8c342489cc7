"""The console's JSON interface over a real loopback socket: its refusals, its state, and its stream being the log."""

from __future__ import annotations

import http.client
import json
import re
import time
from pathlib import Path

import pytest
from conftest import console_run


def request(port: int, method: str, path: str, body: bytes | str | None = None, host: str | None = None,
            headers: dict[str, str] | None = None) -> tuple[int, dict | str]:
    """One HTTP request with full control of the headers (Host included)."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.putrequest(method, path, skip_host=True)
    conn.putheader("Host", host if host is not None else f"127.0.0.1:{port}")
    for k, v in (headers or {}).items():
        conn.putheader(k, v)
    data = body.encode() if isinstance(body, str) else body
    if data is not None:
        conn.putheader("Content-Length", str(len(data)))
    conn.endheaders(data)
    r = conn.getresponse()
    text = r.read().decode()
    conn.close()
    try:
        return r.status, json.loads(text)
    except ValueError:
        return r.status, text


def post(port: int, path: str, payload: object, **kw) -> tuple[int, dict | str]:
    headers = {"Content-Type": "application/json", **kw.pop("headers", {})}
    body = payload if isinstance(payload, str) else json.dumps(payload)
    return request(port, "POST", path, body, headers=headers, **kw)


def log_lines(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def running(tmp_path_factory):
    """no_helpers at real speed: it is still running while these tests talk to it."""
    log = tmp_path_factory.mktemp("api") / "run.jsonl"
    with console_run("sim", "--scenario", "no_helpers", "--quiet", "--console", "127.0.0.1:0", "--speed", "1",
                     "--log", str(log)) as served:
        served.log = log
        yield served


def test_another_host_is_refused_as_dns_rebinding(running):
    port = running.port
    assert request(port, "GET", "/api/state")[0] == 200
    assert request(port, "GET", "/api/state", host=f"localhost:{port}")[0] == 200
    for host in (f"evil.example:{port}", "evil.example", f"127.0.0.1:{port + 1}", ""):
        status, body = request(port, "GET", "/", host=host)
        assert status == 403, host
        assert "is not the address this console serves" in body["error"]
    status, _ = post(port, "/api/event", {"kind": "press", "name": "fax_loaded"}, host=f"rebind.example:{port}")
    assert status == 403


def test_bad_json_and_bad_posts_get_400_with_a_reason(running):
    port = running.port
    status, body = post(running.port, "/api/event", "{not json")
    assert status == 400 and body["error"].startswith("not JSON")
    status, body = post(port, "/api/event", "[1, 2]")
    assert status == 400 and "expected a JSON object" in body["error"]
    status, body = post(port, "/api/event", {"kind": "dance"})
    assert status == 400 and "expected one of: request, press, set, sound" in body["error"]
    status, body = post(port, "/api/event", {"kind": "set", "name": "curiosity", "value": 7})
    assert status == 400 and body["error"] == "curiosity ranges 0 .. 1, got 7"
    status, body = post(port, "/api/event", {"kind": "sound", "at": [500, 2], "level": 4})
    assert status == 400 and "off the map" in body["error"]
    status, body = post(port, "/api/event", {"kind": "request", "name": "fax_delivery", "place": "ofice_12"})
    assert status == 400 and "did you mean 'office_12'?" in body["error"]
    status, body = post(port, "/api/event", "x" * 5000)
    assert status == 400 and "at most" in body["error"]
    # a page elsewhere cannot post: not JSON by content type (no CORS preflight), or from another origin
    status, body = request(port, "POST", "/api/event", '{"kind": "press", "name": "fax_loaded"}',
                           headers={"Content-Type": "text/plain"})
    assert status == 415
    status, body = post(port, "/api/event", {"kind": "press", "name": "fax_loaded"},
                        headers={"Origin": "http://evil.example"})
    assert status == 403 and "may not post" in body["error"]
    status, body = post(port, "/api/clock", {"action": "rewind"})
    assert status == 400 and "pause" in body["error"]


def test_an_unknown_button_is_400_and_never_reaches_the_mission(running):
    port = running.port
    status, body = post(port, "/api/event", {"kind": "press", "name": "fax_loded"})
    assert status == 400
    assert body["error"] == ("unknown button 'fax_loded' (did you mean 'fax_loaded'?); "
                             "the mission's buttons: fax_loaded, fax_taken")
    status, body = post(port, "/api/event", {"kind": "set", "name": "curiosity", "value": 0.25})
    assert status == 202 and body["accepted"] == {"kind": "set", "name": "curiosity", "value": 0.25}
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        told = [x for x in log_lines(running.log) if x["type"] == "operator"]
        if any(x["kind"] == "set" for x in told):
            break
        time.sleep(0.05)
    # only the scenario's own request and the one good event of this module's posts reached the mission
    assert {json.dumps({k: v for k, v in x.items() if k != "t"}) for x in told} <= {
        json.dumps({"type": "operator", "kind": "request", "name": "fax_delivery", "place": [8.75, 7.6]}),
        json.dumps({"type": "operator", "kind": "set", "name": "curiosity", "value": 0.25})}
    assert any(x["kind"] == "set" for x in told)
    # the operator's set is a write like any other, exact in the vector
    writes = [(x["name"], x["op"], x["after"], x["by"]) for x in log_lines(running.log) if x["type"] == "write"]
    assert ("curiosity", "=", 0.25, "operator") in writes


def test_the_state_has_the_documented_fields(running):
    status, state = request(running.port, "GET", "/api/state")
    assert status == 200
    deadline = time.monotonic() + 10
    while state["pose"] is None and time.monotonic() < deadline:  # served from before the run's first tick
        time.sleep(0.05)
        state = request(running.port, "GET", "/api/state")[1]
    assert {"t", "state", "pose", "belief", "motivations", "said", "outcome"} <= set(state)
    assert set(state["motivations"]) == {"curiosity", "frustration", "homesickness", "anger"}
    assert len(state["pose"]) == 3 and len(state["belief"]) == 3 and state["outcome"] is None
    assert state["clock"] == {"paused": False, "speed": 1.0}
    status, mission = request(running.port, "GET", "/api/mission")
    assert mission["controls"]["requests"] == ["fax_delivery"]
    assert mission["controls"]["buttons"] == ["fax_loaded", "fax_taken"]
    assert {m["name"]: m["thresholds"] for m in mission["motivations"]} == {
        "curiosity": [0.4], "frustration": [0.75], "homesickness": [0.76], "anger": [0.75]}


def test_any_other_address_needs_the_token_printed_at_start(tmp_path):
    with console_run("sim", "--scenario", "no_helpers", "--quiet", "--console", "0.0.0.0:0", "--speed", "1") as s:
        token = re.search(r"token=([\w-]+)", s.url).group(1)
        port = s.port
        for path in ("/", "/console.js", "/api/state", "/api/stream"):
            status, body = request(port, "GET", path)
            assert status == 401 and "needs its token" in body["error"], path
            assert request(port, "GET", path + "?token=wrong" + token[:4])[0] == 401
        assert request(port, "GET", f"/?token={token}")[0] == 200
        assert request(port, "GET", "/api/state", headers={"Authorization": f"Bearer {token}"})[0] == 200
        status, _ = post(port, "/api/event", {"kind": "press", "name": "fax_loaded"})
        assert status == 401
        status, _ = post(port, "/api/event", {"kind": "press", "name": "fax_loaded"},
                         headers={"Authorization": f"Bearer {token}"})
        assert status == 202
        # bound to every address: any address of the machine is its name, a DNS name never is
        assert request(port, "GET", f"/?token={token}", host=f"10.1.2.3:{port}")[0] == 200
        assert request(port, "GET", f"/?token={token}", host=f"robot.example:{port}")[0] == 403


def test_the_stream_is_the_log_and_the_server_holds_after_the_run(tmp_path):
    log = tmp_path / "run.jsonl"
    with console_run("sim", "--scenario", "no_helpers", "--quiet", "--console", "0", "--speed", "400", "--hold",
                     "--log", str(log)) as s:
        for line in s.proc.stderr:
            if "the run is over" in line:
                break
        conn = http.client.HTTPConnection("127.0.0.1", s.port, timeout=10)
        conn.request("GET", "/api/stream")
        r = conn.getresponse()
        assert r.status == 200 and r.getheader("Content-Type").startswith("text/event-stream")
        text = r.read().decode()  # the run is over: the stream ends after the whole log
        records, ids = [], []
        for block in text.split("\n\n"):
            fields = dict(line.split(": ", 1) for line in block.splitlines() if ": " in line and line[0] != ":")
            if fields.get("event") == "log":
                records.append(json.loads(fields["data"]))
                ids.append(int(fields["id"]))
        assert records == log_lines(log)
        assert ids == list(range(len(records)))
        state = request(s.port, "GET", "/api/state")[1]
        assert state["outcome"] == "returned_home" and state["running"] is False
        assert state["said"][0] == {"t": 5.0, "text": "I will fetch the fax."}
        status, body = post(s.port, "/api/event", {"kind": "press", "name": "fax_loaded"})
        assert status == 409 and body["error"] == "the run is over"
        # a page reconnecting with Last-Event-ID gets only what it missed
        conn = http.client.HTTPConnection("127.0.0.1", s.port, timeout=10)
        conn.request("GET", "/api/stream", headers={"Last-Event-ID": str(len(records) - 2)})
        rest = conn.getresponse().read().decode()
        assert rest.count("event: log") == 1 and '"type":"end"' in rest
