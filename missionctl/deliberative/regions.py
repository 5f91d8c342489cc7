"""Convex partition of free space (the planner's step 2, after MissionLab's meadow maps).

Free space is triangulated (constrained Delaunay, shapely >= 2.1: no new
vertices, every polygon edge kept), then triangles are merged Hertel-Mehlhorn
style: a diagonal is removed when the two polygons it separates stay convex at
both its ends. Longest diagonals go first, which leaves fewer, fatter regions.
The result is at most four times the optimal number of convex pieces.

Regions are lists of vertex indices, counter-clockwise; a portal is an edge
two regions share, stored as ``(a, b, u, v)`` with ``u -> v`` an edge of
region ``a`` (so ``v -> u`` is one of ``b``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

_EPS = 1e-12


@dataclass(frozen=True)
class Decomposition:
    """Free space as convex regions and the portals between them."""

    vertices: list[tuple[float, float]]
    regions: list[list[int]]  # CCW vertex indices
    portals: list[tuple[int, int, int, int]]  # (region a, region b, u, v), u -> v an edge of a
    region_portals: list[list[int]]  # the portals of each region
    component: list[int]  # connected component of each region

    def polygon(self, r: int) -> list[tuple[float, float]]:
        return [self.vertices[i] for i in self.regions[r]]


def decompose(free: shapely.Geometry) -> Decomposition:
    """Convex regions covering ``free`` exactly, with their adjacency."""
    vertices, triangles = _triangulate(free)
    regions = _merge(vertices, triangles)
    return _adjacency(vertices, regions)


def _triangulate(free: shapely.Geometry) -> tuple[list[tuple[float, float]], list[list[int]]]:
    if free.is_empty:
        return [], []
    tris = shapely.get_parts(shapely.constrained_delaunay_triangles(free))
    coords = shapely.get_coordinates(shapely.get_exterior_ring(tris)).reshape(len(tris), 4, 2)[:, :3, :]
    unique, inverse = np.unique(coords.reshape(-1, 2), axis=0, return_inverse=True)
    idx = inverse.reshape(-1, 3)
    a, b, c = coords[:, 0], coords[:, 1], coords[:, 2]
    cw = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) < 0
    idx[cw] = idx[cw][:, ::-1]
    return [tuple(p) for p in unique.tolist()], idx.tolist()


def _cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _merge(vertices: list[tuple[float, float]], triangles: list[list[int]]) -> list[list[int]]:
    """Hertel-Mehlhorn: drop each diagonal (longest first) whose removal keeps both ends convex."""
    regions: list[list[int] | None] = [list(t) for t in triangles]
    owner: dict[tuple[int, int], int] = {}
    for r, poly in enumerate(triangles):
        for k in range(3):
            owner[(poly[k], poly[(k + 1) % 3])] = r
    diagonals = [(u, v) for (u, v) in owner if u < v and (v, u) in owner]

    def length2(e: tuple[int, int]) -> float:
        (x0, y0), (x1, y1) = vertices[e[0]], vertices[e[1]]
        return (x1 - x0) ** 2 + (y1 - y0) ** 2

    diagonals.sort(key=length2, reverse=True)
    for u, v in diagonals:
        a, b = owner[(u, v)], owner[(v, u)]
        P, Q = regions[a], regions[b]
        assert P is not None and Q is not None  # owner names live regions only: a merge hands b's edges to a
        i, j = P.index(u), Q.index(v)
        p_chain = P[i + 1:] + P[:i + 1]  # v ... u
        q_chain = Q[j + 1:] + Q[:j + 1]  # u ... v
        if _cross(vertices[p_chain[-2]], vertices[u], vertices[q_chain[1]]) < -_EPS:
            continue
        if _cross(vertices[q_chain[-2]], vertices[v], vertices[p_chain[1]]) < -_EPS:
            continue
        merged = p_chain + q_chain[1:-1]
        regions[a], regions[b] = merged, None
        del owner[(u, v)], owner[(v, u)]
        for k in range(len(merged)):
            owner[(merged[k], merged[(k + 1) % len(merged)])] = a
    return [r for r in regions if r is not None]


def _adjacency(vertices: list[tuple[float, float]], regions: list[list[int]]) -> Decomposition:
    owner = {}
    for r, poly in enumerate(regions):
        for k in range(len(poly)):
            owner[(poly[k], poly[(k + 1) % len(poly)])] = r
    portals = [(a, owner[(v, u)], u, v) for (u, v), a in owner.items() if (v, u) in owner and a < owner[(v, u)]]
    region_portals: list[list[int]] = [[] for _ in regions]
    for p, (a, b, _, _) in enumerate(portals):
        region_portals[a].append(p)
        region_portals[b].append(p)
    component = [-1] * len(regions)
    for seed in range(len(regions)):
        if component[seed] >= 0:
            continue
        component[seed], stack = seed, [seed]
        while stack:
            r = stack.pop()
            for p in region_portals[r]:
                a, b, _, _ = portals[p]
                other = b if a == r else a
                if component[other] < 0:
                    component[other] = seed
                    stack.append(other)
    return Decomposition(vertices, regions, portals, region_portals, component)
