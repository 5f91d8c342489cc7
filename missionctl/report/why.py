"""Why did it do that: a decision of a run explained from its log.

The decision is the transition or exception taken at (or last before) a time.
Its log line says the condition, where it was written and the values it read;
every change of a motivation is a ``write`` line saying who made it. So the
value of each motivation the condition read is explained by its writes since
it was last set: the last ``=`` (or its initial value), then the writes after
it grouped by writer and statement and summed. The sums add up to the value
exactly, because the executive, the log and this module use the same fixed
point (``motivation.vector``).
"""

from __future__ import annotations

from typing import Any

from missionctl.diagnostics import BadInput
from missionctl.fixedpoint import decimal, fixed

_EPS = 1e-6


def explain(records: list[dict[str, Any]], at: float) -> dict[str, Any]:
    """The decision at or last before ``at`` s.

    ``{"t", "event", "state", "condition", "source", "values", "writes"}`` (docs/timeline.md).
    """
    index = _decision(records, at)
    d = records[index]
    start = next((r for r in records if r["type"] == "start"), {})
    if "values" not in d:
        raise BadInput.at(f"the log's {d['type']} at {d['t']:g} s does not say what its condition read "
                          f"(a log from before missionctl recorded it): run the mission again for a new log")
    motivations = set(start.get("motivations") or ()) | {r["name"] for r in records if r["type"] == "write"}
    writes: list[dict[str, Any]] = []
    for name in (k for k in d["values"] if k in motivations):
        writes += _writes(records[:index], name, start)
    return {"t": d["t"], "event": _event(records, index), "state": d.get("state"), "condition": d.get("condition"),
            "source": d.get("source"), "values": d["values"], "writes": writes}


def _decision(records: list[dict[str, Any]], at: float) -> int:
    found = None
    for i, r in enumerate(records):
        if r["type"] in ("trigger", "exception"):
            if r["t"] > at + _EPS:
                break
            found = i
    if found is None:
        first = next((r["t"] for r in records if r["type"] in ("trigger", "exception")), None)
        raise BadInput.at(f"no transition or exception at or before {at:g} s"
                          + (f" (the first is at {first:g} s)" if first is not None else " in this log"))
    return found


def _event(records: list[dict[str, Any]], index: int) -> str:
    d = records[index]
    if d["type"] == "exception":
        return f"exception {d['name']} -> {d.get('target')}"
    taken = next((r for r in records[index + 1:] if r["type"] == "transition"), None)
    return f"transition {taken['from']} -> {taken['to']}" if taken else f"trigger {d['name']}"


def _writes(before: list[dict[str, Any]], name: str, start: dict[str, Any]) -> list[dict[str, Any]]:
    """The writes of ``name`` in ``before`` since it was last set, grouped; the first group is that setting."""
    mine = [r for r in before if r["type"] == "write" and r["name"] == name]
    last_set = max((i for i, r in enumerate(mine) if r.get("op") == "="), default=None)
    if last_set is None:
        initial = (start.get("motivations") or {}).get(name)
        base = {"name": name, "by": "initial value", "source": start.get("source"), "op": "=", "count": 0,
                "delta": initial, "first": start.get("t", 0.0), "last": start.get("t", 0.0)}
        rest = mine
    else:
        w = mine[last_set]
        base = {"name": name, "by": w["by"], "source": w.get("source"), "op": "=", "count": 1, "delta": w["after"],
                "first": w["t"], "last": w["t"]}
        rest = mine[last_set + 1:]
    groups: dict[tuple[str, Any], dict[str, Any]] = {}
    steps: dict[tuple[str, Any], set[int]] = {}
    for w in rest:
        key = (w["by"], w.get("source"))
        g = groups.setdefault(key, {"name": name, "by": w["by"], "source": w.get("source"), "op": w.get("op"),
                                    "count": 0, "delta": 0, "first": w["t"], "last": w["t"]})
        change = fixed(w["after"]) - fixed(w["before"])
        g["count"] += 1
        g["delta"] += change
        g["last"] = w["t"]
        steps.setdefault(key, set()).add(change)
    for key, g in groups.items():
        g["delta"] = decimal(g["delta"])
        if len(steps[key]) == 1:
            g["each"] = decimal(next(iter(steps[key])))
    return [base, *groups.values()]


def render(e: dict[str, Any]) -> str:
    """The explanation as text: the decision, what it read, and each motivation's value as the sum of its writes."""
    lines = [f"{_num(e['t'])} s in {e['state']}: {e['event']}",
             f"  when {e['condition']}" + (f"   ({e['source']})" if e.get("source") else "")]
    if e["values"]:
        lines.append("  read " + ", ".join(f"{k} = {_num(v)}" for k, v in e["values"].items()))
    for name in dict.fromkeys(w["name"] for w in e["writes"]):
        lines.append(f"  {name} = {_num(e['values'][name])}, the sum of:")
        for g in (w for w in e["writes"] if w["name"] == name):
            when = f"{_num(g['first'])} s" if g["first"] == g["last"] else f"{_num(g['first'])}-{_num(g['last'])} s"
            if g["op"] == "=":
                what = f"{_num(g['delta'])} set"
            elif "each" in g:
                what = f"{g['count']} x {_num(g['each'], '+')} = {_num(g['delta'], '+')}"
            else:
                what = f"{_num(g['delta'], '+')} in {g['count']} writes (clamped)"
            lines.append(f"    {what:<24} {g['by']:<34} {g['source'] or '':<26} {when}")
    return "\n".join(lines)


def _num(v: Any, sign: str = "") -> str:
    """Numbers as their decimals (``0.84``, ``170``), booleans as the language writes them."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return format(v, f"{sign}.9g")
    return str(v)
