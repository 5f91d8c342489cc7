"""The FSA as a diagram: states in layers left to right, laid out here so the page only draws SVG.

The same machine the compiler's dot and Mermaid writers show (states with their
assemblage, terminal states doubled, ``previous`` as a history node H,
exceptions in red), laid out without Graphviz or a script from the internet: a
state's layer is its distance from the start state; within a layer, states are
ordered by the mean position of their neighbours (a few barycentre sweeps, as
Sugiyama's method does); edges are cubic curves, forward ones between facing
sides, backward ones and self-loops around the boxes. Exceptions whose strategy
is not a state (``recover localize``, ``replan``) are listed on their states.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import networkx as nx

from missionctl.compiler.fsa import FSA
from missionctl.compiler.writers import strategy_steps
from missionctl.language.printer import format_expr

#: sizes in the page's pixels; a character of the diagram's 11 px font is about 6.6 px wide
CHAR = 6.6
BOX_H = 36.0
PAD = 10.0
LAYER_GAP = 70.0
ROW_GAP = 22.0
MARGIN = 24.0
#: the history node standing for ``previous``
HISTORY = "previous"


@dataclass
class Node:
    name: str
    label: str
    x: float = 0.0  # top left
    y: float = 0.0
    w: float = 0.0
    h: float = BOX_H
    terminal: bool = False
    start: bool = False
    notes: list[str] = field(default_factory=list)  # exceptions handled in place

    def json(self) -> dict[str, Any]:
        return {"name": self.name, "label": self.label, "x": round(self.x, 1), "y": round(self.y, 1),
                "w": round(self.w, 1), "h": round(self.h, 1), "terminal": self.terminal, "start": self.start,
                "history": self.name == HISTORY, "notes": self.notes}


def layout(fsa: FSA) -> dict[str, Any]:
    """Nodes (boxes), edges (SVG paths with label positions) and the drawing's size, as JSON."""
    nodes = {s.name: Node(s.name, s.behavior.text, terminal=s.terminal, start=s.start) for s in fsa.states}
    edges: list[dict[str, Any]] = []
    for t in fsa.transitions:
        if t.target == HISTORY and HISTORY not in nodes:
            nodes[HISTORY] = Node(HISTORY, "H", w=BOX_H)
        edges.append({"from": t.source, "to": t.target, "label": t.cause, "kind": "transition"})
    for x, step, strategy in strategy_steps(fsa):
        label = f"{x.name}{step}: {format_expr(x.condition)}"
        for src in fsa.guarded(x):
            if strategy.kind == "state" and strategy.target is not None:
                edges.append({"from": src, "to": strategy.target, "label": label, "kind": "exception"})
            else:
                nodes[src].notes.append(f"{label} / {strategy}")
    for n in nodes.values():
        if n.name != HISTORY:
            n.w = max(len(n.name), len(n.label)) * CHAR + 2 * PAD
    layers = _layers(fsa.start.name, nodes, edges)
    _place(layers, nodes)
    rank = {name: i for i, layer in enumerate(layers) for name in layer}
    for e in edges:
        e["path"], e["label_at"] = _route(nodes[e["from"]], nodes[e["to"]], rank[e["from"]], rank[e["to"]])
    width = max(n.x + n.w for n in nodes.values()) + MARGIN
    height = max([n.y + n.h for n in nodes.values()] + [e["label_at"][1] for e in edges]) + MARGIN
    return {"width": round(width, 1), "height": round(height, 1),
            "nodes": [n.json() for n in nodes.values()], "edges": edges,
            "start": fsa.start.name}


def _layers(start: str, nodes: dict[str, Node], edges: list[dict[str, Any]]) -> list[list[str]]:
    """States by distance from the start, each layer ordered to shorten the edges between layers."""
    g = nx.DiGraph()
    g.add_nodes_from(nodes)
    g.add_edges_from((e["from"], e["to"]) for e in edges if e["from"] != e["to"])
    depth = nx.single_source_shortest_path_length(g, start)
    last = max(depth.values())
    for name in nodes:  # states the start cannot reach go last, in file order
        depth.setdefault(name, last + 1)
    layers: list[list[str]] = [[] for _ in range(max(depth.values()) + 1)]
    for name in nodes:
        layers[depth[name]].append(name)
    neighbours = nx.Graph(g)
    for _ in range(4):
        for i in list(range(1, len(layers))) + list(range(len(layers) - 2, -1, -1)):
            pos = {n: j for layer in layers for j, n in enumerate(layer)}
            adjacent = set(layers[i - 1] if i > 0 else []) | set(layers[i + 1] if i + 1 < len(layers) else [])

            centre: dict[str, float] = {}
            for n in layers[i]:
                near = [pos[m] for m in neighbours[n] if m in adjacent]
                centre[n] = sum(near) / len(near) if near else pos[n]
            layers[i].sort(key=centre.__getitem__)
    return [layer for layer in layers if layer]


def _place(layers: list[list[str]], nodes: dict[str, Node]) -> None:
    heights = [len(layer) * BOX_H + (len(layer) - 1) * ROW_GAP for layer in layers]
    tallest = max(heights)
    x = MARGIN
    for layer, h in zip(layers, heights):
        y = MARGIN + (tallest - h) / 2
        widest = max(nodes[n].w for n in layer)
        for name in layer:
            n = nodes[name]
            n.x, n.y = x + (widest - n.w) / 2, y
            y += BOX_H + ROW_GAP
        x += widest + LAYER_GAP


def _route(a: Node, b: Node, ra: int, rb: int) -> tuple[str, list[float]]:
    """An SVG path from box ``a`` to box ``b`` and where its label goes."""
    if a is b:  # a loop over the top of the box
        x0, x1, y = a.x + a.w * 0.35, a.x + a.w * 0.65, a.y
        return (f"M{x0:.1f},{y:.1f} C{x0 - 12:.1f},{y - 30:.1f} {x1 + 12:.1f},{y - 30:.1f} {x1:.1f},{y:.1f}",
                [round((x0 + x1) / 2, 1), round(y - 26, 1)])
    if rb > ra:  # forward: right side to left side
        x0, y0, x1, y1 = a.x + a.w, a.y + a.h / 2, b.x, b.y + b.h / 2
        dx = (x1 - x0) / 2
        return (f"M{x0:.1f},{y0:.1f} C{x0 + dx:.1f},{y0:.1f} {x1 - dx:.1f},{y1:.1f} {x1:.1f},{y1:.1f}",
                [round((x0 + x1) / 2, 1), round((y0 + y1) / 2 - 4, 1)])
    # backward or within a layer: bottom to bottom, dipping below both boxes
    x0, y0, x1, y1 = a.x + a.w / 2, a.y + a.h, b.x + b.w / 2, b.y + b.h
    dip = max(y0, y1) + 26 + 10 * abs(ra - rb)
    return (f"M{x0:.1f},{y0:.1f} C{x0:.1f},{dip:.1f} {x1:.1f},{dip:.1f} {x1:.1f},{y1:.1f}",
            [round((x0 + x1) / 2, 1), round(dip - 4, 1)])
