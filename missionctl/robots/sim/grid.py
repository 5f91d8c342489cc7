"""The map's solid outline as oriented segments in a uniform grid: the prefilter of every geometric query.

Each edge of ``FloorMap.segments()`` is oriented so that free space lies on
its left. For every grid cell we keep only the edges within ``reach`` of some
point of the cell *and* facing it (some point of the cell on the free side).
Back faces can be dropped exactly: the solids are closed, so a ray from free
space always enters a solid through a front face first, and the nearest solid
point to a free point lies on a front face. A query then costs the same in
a 3-room flat as in a 160-room building: what counts is how many walls are
within sonar range, not how many there are.
"""

from __future__ import annotations

import math
import weakref
from typing import TYPE_CHECKING

import numpy as np
import shapely

if TYPE_CHECKING:
    from missionctl.deliberative.maps import FloorMap

#: cell side, m: small enough that a cell's lists are barely longer than a point's
CELL = 0.5
#: how far (m) a cell's lists reach: the sonar's 6.5 m from the transducer, plus the robot's radius
REACH = 6.5 + 0.25
#: cells whose lists are kept ready (a robot revisits few cells; a long run must not hoard them all)
_CACHE_CELLS = 512
#: how far beside an edge (m) we ask the solid which side is free
_SIDE_PROBE = 1e-3

_GRIDS: "weakref.WeakKeyDictionary[FloorMap, SegmentGrid]" = weakref.WeakKeyDictionary()


class CellSegments:
    """The front-facing edges of one cell, as flat arrays (start A, unit direction e, left normal n, length)."""

    __slots__ = ("ax", "ay", "bx", "by", "ex", "ey", "nx", "ny", "length", "normal_offset", "along_offset",
                 "end_offsets", "psi", "proj", "size")

    def __init__(self, segs: np.ndarray):
        self.size = len(segs)
        ax, ay, bx, by = (np.ascontiguousarray(segs[:, i]) for i in range(4))
        length = np.hypot(bx - ax, by - ay)
        ex, ey = (bx - ax) / length, (by - ay) / length
        nx, ny = -ey, ex  # left normal: into free space
        self.ax, self.ay, self.bx, self.by = ax, ay, bx, by
        self.ex, self.ey, self.nx, self.ny, self.length = ex, ey, nx, ny, length
        # d(P) = n . (P - A) = n . P - normal_offset, t_A(P) = e . (A - P) = along_offset - e . P
        self.normal_offset = nx * ax + ny * ay
        self.along_offset = ex * ax + ey * ay
        #: direction from the robot to the foot of its perpendicular on the edge's line (that is, -n)
        self.psi = np.arctan2(-ny, -nx)
        #: e . (A - P) and e . (B - P) = end_offsets - e . P, as a (2, K) array
        self.end_offsets = np.vstack([self.along_offset, self.along_offset + length])
        #: one matrix product gives n . P, then e . P twice (for both ends), for all edges
        self.proj = np.vstack([np.concatenate([nx, ex, ex]), np.concatenate([ny, ey, ey])])


class SegmentGrid:
    """A uniform grid over a map: per cell, the front-facing edges within ``reach``."""

    def __init__(self, segments: np.ndarray, solid: shapely.Geometry | None, cell: float = CELL,
                 reach: float = REACH):
        self.cell = cell
        self.reach = reach
        segs = _oriented(np.asarray(segments, dtype=float).reshape(-1, 4), solid)
        self.all = CellSegments(segs)
        if len(segs):
            lo = np.minimum(segs[:, :2], segs[:, 2:]).min(axis=0) - reach
            hi = np.maximum(segs[:, :2], segs[:, 2:]).max(axis=0) + reach
        else:
            lo, hi = np.zeros(2), np.full(2, cell)
        self.x0, self.y0 = float(lo[0]), float(lo[1])
        self.cols = max(1, math.ceil((hi[0] - lo[0]) / cell))
        self.rows = max(1, math.ceil((hi[1] - lo[1]) / cell))
        self._segs = segs
        self._starts, self._index = self._build(segs)
        self._cache: dict[int, CellSegments] = {}

    def _build(self, segs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """CSR lists: the cells near each edge, found edge by edge, then grouped by cell."""
        half = self.cell / 2
        radius = self.reach + half * math.sqrt(2.0)
        cells, owners = [], []
        for k, (ax, ay, bx, by) in enumerate(segs):
            c0 = max(0, int((min(ax, bx) - radius - self.x0) / self.cell))
            c1 = min(self.cols - 1, int((max(ax, bx) + radius - self.x0) / self.cell))
            r0 = max(0, int((min(ay, by) - radius - self.y0) / self.cell))
            r1 = min(self.rows - 1, int((max(ay, by) + radius - self.y0) / self.cell))
            cc, rr = np.meshgrid(np.arange(c0, c1 + 1), np.arange(r0, r1 + 1))
            cx = self.x0 + (cc.ravel() + 0.5) * self.cell
            cy = self.y0 + (rr.ravel() + 0.5) * self.cell
            length = math.hypot(bx - ax, by - ay)
            ex, ey = (bx - ax) / length, (by - ay) / length
            s = np.clip((cx - ax) * ex + (cy - ay) * ey, 0.0, length)
            near = np.hypot(cx - ax - s * ex, cy - ay - s * ey) <= radius
            facing = (cx - ax) * -ey + (cy - ay) * ex + half * (abs(ex) + abs(ey)) > 0
            keep = (rr.ravel() * self.cols + cc.ravel())[near & facing]
            cells.append(keep)
            owners.append(np.full(len(keep), k))
        cell_ids = np.concatenate(cells) if cells else np.zeros(0, int)
        seg_ids = np.concatenate(owners) if owners else np.zeros(0, int)
        order = np.argsort(cell_ids, kind="stable")
        starts = np.searchsorted(cell_ids[order], np.arange(self.rows * self.cols + 1))
        return starts, seg_ids[order]

    def cell_of(self, x: float, y: float) -> int:
        """The cell id of a point, or -1 outside the grid (far from every wall)."""
        c = int((x - self.x0) // self.cell)
        r = int((y - self.y0) // self.cell)
        if 0 <= c < self.cols and 0 <= r < self.rows:
            return r * self.cols + c
        return -1

    def near(self, x: float, y: float) -> CellSegments:
        """The front-facing edges within ``reach`` of (x, y), and perhaps a few more."""
        cid = self.cell_of(x, y)
        found = self._cache.get(cid)
        if found is None:
            if cid < 0:
                found = CellSegments(np.zeros((0, 4)))
            else:
                found = CellSegments(self._segs[self._index[self._starts[cid]:self._starts[cid + 1]]])
            if len(self._cache) >= _CACHE_CELLS:
                self._cache.clear()
            self._cache[cid] = found
        return found

    def clearance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest solid point, capped at ``reach`` (beyond it the lists are blind)."""
        return min(nearest(self.near(x, y), x, y)[0], self.reach)

    def entries(self, px: float, py: float, qx: float, qy: float) -> int:
        """How many solids the straight line P -> Q enters: the walls a sound or a voice passes through."""
        segs = self.near(px, py) if math.hypot(qx - px, qy - py) < self.reach else self.all
        return crossings(segs, px, py, qx, qy)


def grid_for(floor_map: "FloorMap") -> SegmentGrid:
    """The grid of a map, built once per map and shared by every robot driving in it (batch runs)."""
    grid = _GRIDS.get(floor_map)
    if grid is None:
        grid = SegmentGrid(floor_map.segments(), floor_map.solid)
        _GRIDS[floor_map] = grid
    return grid


def nearest(segs: CellSegments, x: float, y: float) -> tuple[float, float, float]:
    """(distance, x, y) of the nearest point of the edges to (x, y); (inf, x, y) when there are none."""
    k = segs.size
    if k == 0:
        return math.inf, x, y
    g = np.array((x, y)) @ segs.proj
    along = g[k:2 * k] - segs.along_offset  # (P - A) . e
    beyond = np.maximum(np.maximum(-along, along - segs.length), 0.0)
    dist = np.hypot(g[:k] - segs.normal_offset, beyond)
    i = int(dist.argmin())
    s = min(max(along[i], 0.0), segs.length[i])
    return float(dist[i]), float(segs.ax[i] + s * segs.ex[i]), float(segs.ay[i] + s * segs.ey[i])


def crossings(segs: CellSegments, px: float, py: float, qx: float, qy: float) -> int:
    """Front faces the segment P -> Q crosses, entering them from their free side (= solids entered)."""
    if segs.size == 0:
        return 0
    dx, dy = qx - px, qy - py
    side_p = (px - segs.ax) * segs.nx + (py - segs.ay) * segs.ny
    side_q = (qx - segs.ax) * segs.nx + (qy - segs.ay) * segs.ny
    ea = (segs.ax - px) * dy - (segs.ay - py) * dx
    eb = (segs.bx - px) * dy - (segs.by - py) * dx
    return int(np.count_nonzero((side_p > 0) & (side_q <= 0) & (ea * eb <= 0)))


def _oriented(segs: np.ndarray, solid: shapely.Geometry | None) -> np.ndarray:
    """The edges turned so that free space is on their left (asked of the solid just beside each edge)."""
    segs = segs[np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]) > 1e-9]
    if solid is None or len(segs) == 0:
        return segs
    mx, my = (segs[:, 0] + segs[:, 2]) / 2, (segs[:, 1] + segs[:, 3]) / 2
    length = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
    lx, ly = -(segs[:, 3] - segs[:, 1]) / length, (segs[:, 2] - segs[:, 0]) / length
    left_solid = shapely.contains_xy(solid, mx + _SIDE_PROBE * lx, my + _SIDE_PROBE * ly)
    return np.where(left_solid[:, None], segs[:, [2, 3, 0, 1]], segs)
