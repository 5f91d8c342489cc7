"""Where two runs part: the first event in which two logs differ, and their transitions side by side.

Runs are deterministic, so two runs of the same scenario and seed write the
same lines until something really changed: a what-if (``sim --without``), a
different seed, an edited mission. The first differing line is when the runs
started to differ, and the cause is usually in it (a write one run made and
the other did not). The ``start`` lines say how each run was made and are
compared only to be shown; the rest is compared line by line.
"""

from __future__ import annotations

from itertools import zip_longest
from typing import Any

_HEADER = ("start",)


def compare(a: list[dict[str, Any]], b: list[dict[str, Any]]) -> dict[str, Any]:
    """``{"differ_from", "a", "b", "transitions"}``: the first time the runs differ (None if they do not),
    the first line of each that differs, and both runs' transitions paired in order, each marked ``same``."""
    body_a = [r for r in a if r["type"] not in _HEADER]
    body_b = [r for r in b if r["type"] not in _HEADER]
    first = next((i for i, (x, y) in enumerate(zip_longest(body_a, body_b)) if x != y), None)
    ra = body_a[first] if first is not None and first < len(body_a) else None
    rb = body_b[first] if first is not None and first < len(body_b) else None
    when = min(r["t"] for r in (ra, rb) if r is not None) if first is not None else None
    pairs = []
    for x, y in zip_longest(_transitions(a), _transitions(b)):
        pairs.append({"a": x, "b": y, "same": x == y})
    return {"differ_from": when, "a": ra, "b": rb, "transitions": pairs,
            "start": [next((r for r in log if r["type"] == "start"), None) for log in (a, b)]}


def _transitions(log: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{"t": r["t"], "from": r["from"], "to": r["to"], "cause": r["cause"]}
            for r in log if r["type"] == "transition"]


def describe(r: dict[str, Any] | None) -> str:
    """One log line in words."""
    if r is None:
        return "(the run had ended)"
    kind, t = r["type"], r["t"]
    if kind == "write":
        return f"{t:g} s: {r['name']} {r['before']:g} -> {r['after']:g} by {r['by']} ({r.get('source')})"
    if kind == "transition":
        return f"{t:g} s: {r['from']} -> {r['to']} ({r['cause']})"
    if kind == "sample":
        values = ", ".join(f"{k} {v:g}" for k, v in r["motivations"].items())
        x, y = (_g(v) for v in r["pose"][:2])
        return f"{t:g} s: in {r['state']} at ({x}, {y}), {values}"
    rest = ", ".join(f"{k} {v}" for k, v in r.items() if k not in ("t", "type"))
    return f"{t:g} s: {kind} {rest}"


def _g(v: float | None) -> str:
    """A coordinate as the log has it: null where it was not finite."""
    return "null" if v is None else f"{v:g}"


def render(d: dict[str, Any], names: tuple[str, str] = ("A", "B")) -> str:
    """The comparison as text."""
    lines = []
    for name, start in zip(names, d["start"]):
        if start and start.get("without"):
            lines.append(f"{name}: without {', '.join(start['without'])}")
    if d["differ_from"] is None:
        return "\n".join([*lines, "the runs do not differ"])
    lines += [f"the runs differ from {d['differ_from']:g} s:", f"  {names[0]}: {describe(d['a'])}",
              f"  {names[1]}: {describe(d['b'])}", "", "transitions:"]
    width = max([len(names[0])] + [len(_step(p["a"])) for p in d["transitions"]])
    lines.append(f"  {names[0]:<{width}}    {names[1]}")
    for p in d["transitions"]:
        lines.append(f"  {_step(p['a']):<{width}} {'  ' if p['same'] else '| '} {_step(p['b'])}")
    return "\n".join(lines)


def _step(tr: dict[str, Any] | None) -> str:
    return "" if tr is None else f"{tr['t']:7.1f} s  {tr['from']} -> {tr['to']}"
