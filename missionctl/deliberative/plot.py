"""A plan drawn as the paper's Fig. 3: walls, grown obstacles, convex regions, the region graph, the path;
and a map alone (``missionctl map --plot``): walls, rooms and doors, objects, places, all with their names.

Only the CLI and reports import this (matplotlib is heavy).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import shapely  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import PathPatch  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402

from missionctl.deliberative.floormap import FloorMap  # noqa: E402
from missionctl.deliberative.planner import Plan, Planner  # noqa: E402


def draw_plan(ax: Axes, planner: Planner, plan: Plan | None = None, labels: bool = True) -> None:
    """Draw the planner's map, C-space, regions and graph (and a plan) into ``ax``."""
    fm, d = planner.floor_map, planner.decomposition
    _fill(ax, planner.grown, color="#f4c7a1", zorder=1)
    _fill(ax, fm.solid, color="#333333", zorder=3)
    for r in range(len(d.regions)):
        xs, ys = zip(*(d.polygon(r) + d.polygon(r)[:1]))
        ax.plot(xs, ys, color="#9db8d9", lw=0.4, zorder=2)
    for ports in d.region_portals:
        mids = [planner.nodes[p] for p in ports]
        for i, (x0, y0) in enumerate(mids):
            for x1, y1 in mids[i + 1:]:
                ax.plot([x0, x1], [y0, y1], color="#7fbf7f", lw=0.3, zorder=2)
    if planner.nodes:
        mx, my = zip(*planner.nodes)
        ax.scatter(mx, my, s=2, color="#2e8b57", zorder=4)
    if labels:
        for p in fm.places.values():
            ax.annotate(p.name, (p.x, p.y), fontsize=4, color="#555555", ha="center", va="bottom", zorder=5)
    if plan is not None:
        xs, ys = zip(*plan.waypoints)
        ax.plot(xs, ys, color="#d62728", lw=1.6, zorder=6)
        ax.scatter(xs[1:-1], ys[1:-1], s=8, color="#d62728", zorder=7)
        ax.annotate("Start", plan.waypoints[0], fontsize=7, weight="bold", zorder=8)
        ax.annotate("End", plan.waypoints[-1], fontsize=7, weight="bold", zorder=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_map(ax: Axes, fm: FloorMap) -> None:
    """The map with its names: walls, objects (by class), rooms and their doors, places and aliases, bounds."""
    x0, y0, x1, y1 = fm.bounds()
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="#aaaaaa", lw=0.6, ls="--", zorder=1)
    rooms = {n: r for n, r in fm.rooms.items() if n not in fm.aliases}
    also: dict[str, list[str]] = {}
    for a in fm.aliases.values():
        for target in (a.place, a.room):
            if target is not None and a.name not in also.setdefault(target, []):
                also[target].append(a.name)
    for name, room in rooms.items():
        _fill(ax, room.polygon, color="#eef3fa", zorder=0)
        c = room.polygon.representative_point()
        label = name + "".join(f"\n= {a}" for a in also.get(name, []))
        ax.annotate(label, (c.x, c.y), fontsize=6, color="#3b5b8a", ha="center", va="center", zorder=5)
        (dx0, dy0), (dx1, dy1) = room.door
        ax.plot([dx0, dx1], [dy0, dy1], color="#2ca02c", lw=2.5, solid_capstyle="butt", zorder=4)
    _fill(ax, fm.solid, color="#333333", zorder=3)
    for obj in fm.objects:
        cx, cy = obj.centre
        ax.annotate(obj.cls, (cx, cy), fontsize=5, color="#8a3b3b", ha="center", va="bottom", zorder=5)
    for p in (p for n, p in fm.places.items() if n not in fm.aliases):
        ax.scatter([p.x], [p.y], s=10, color="#d62728", zorder=6)
        label = p.name + "".join(f" = {a}" for a in also.get(p.name, []))
        ax.annotate(label, (p.x, p.y), fontsize=6, xytext=(3, 3), textcoords="offset points", zorder=7)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def save_map_plot(path: str | Path, fm: FloorMap) -> None:
    """Write the map's drawing to ``path`` (PNG, or any format matplotlib knows by the suffix)."""
    fig, ax = _figure(fm)
    try:
        draw_map(ax, fm)
        ax.set_title(fm.name + (f": {fm.site}" if fm.site else ""), fontsize=9)
        fig.tight_layout()
        fig.savefig(path, dpi=200)
    finally:
        plt.close(fig)


def _figure(fm: FloorMap) -> tuple[Figure, Axes]:
    x0, y0, x1, y1 = fm.bounds()
    width = 10.0
    return plt.subplots(figsize=(width, max(2.5, width * (y1 - y0) / max(x1 - x0, 1e-9)) + 0.8))


def save_plan_plot(path: str | Path, planner: Planner, plan: Plan | None = None) -> None:
    """Write the drawing to ``path`` (PNG, or any format matplotlib knows by the suffix)."""
    fig, ax = _figure(planner.floor_map)
    try:
        draw_plan(ax, planner, plan)
        title = f"{planner.floor_map.name}: {len(planner.decomposition.regions)} convex regions"
        if plan is not None:
            title += f", path {plan.length:.2f} m through {plan.regions} regions"
        ax.set_title(title, fontsize=9)
        fig.tight_layout()
        fig.savefig(path, dpi=200)
    finally:
        plt.close(fig)


def _fill(ax: Axes, geom: shapely.Geometry, **style: object) -> None:
    """Fill polygons with their holes left open (exterior CCW, holes CW: the non-zero rule)."""
    for poly in shapely.get_parts(shapely.orient_polygons(geom)):
        if poly.geom_type != "Polygon" or poly.is_empty:
            continue
        rings = [MplPath(list(poly.exterior.coords), closed=True)]
        rings += [MplPath(list(h.coords), closed=True) for h in poly.interiors]
        ax.add_patch(PathPatch(MplPath.make_compound_path(*rings), lw=0, **style))
