"""The map's solid outline as oriented segments in a uniform grid: the prefilter of every geometric query.

Each edge of ``FloorMap.segments()`` is oriented so that free space lies on
its left. For every grid cell we keep only the edges within ``reach`` of some
point of the cell *and* facing it (some point of the cell, or of a robot's rim
around it, on the free side). Back faces can be dropped exactly: the solids
are closed, so a ray from free space always enters a solid through a front
face first, and the nearest solid point to a free point lies on a front face.
A query then costs the same in a 3-room flat as in a 160-room building: what
counts is how many walls are within sonar range, not how many there are.

For the sonar (sonar.py) each cell also lists the outline's vertices near it
that echo: concave corners whose free angle is near 90 deg (retro-reflectors),
within sonar range, and convex edges (wall ends, pillar corners), within the
range at which their weak diffracted echo is heard; and the map's cylinders.
Edges of a cylinder's polygon are marked: the sonar hears the circle, not them.
"""

from __future__ import annotations

import math
import weakref
from typing import TYPE_CHECKING

import numpy as np
import shapely

from missionctl.deliberative.floormap import CIRCLE_TOLERANCE
from missionctl.robots.sim.sonar import CORNER_ANGLES, EDGE_ANGLE, EDGE_RANGE, MAX_RANGE

if TYPE_CHECKING:
    from missionctl.deliberative.floormap import FloorMap

#: cell side, m: small enough that a cell's lists are barely longer than a point's
CELL = 0.5
#: how far (m) a cell's lists reach: the sonar's 6.5 m from the transducer, plus the robot's radius
REACH = MAX_RANGE + 0.25
#: a face is kept for a cell when it faces some point within this (m) of the cell: the transducers on the rim
RIM = 0.25
#: cells whose lists are kept ready (a robot revisits few cells; a long run must not hoard them all)
_CACHE_CELLS = 512
#: how far beside an edge (m) we ask the solid which side is free
_SIDE_PROBE = 1e-3
#: a point this near (m) to a face's line counts as on it
_EPS = 1e-9

_GRIDS: weakref.WeakKeyDictionary[FloorMap, SegmentGrid] = weakref.WeakKeyDictionary()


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


class Echoes:
    """What the sonar may hear from one cell, ready for its casts (sonar.py).

    The faces of the cell's list (reflecting, and blocking the echoes' paths), the echoing vertices and the
    cylinders, without the faces and vertices that one single face hides from every point of the cell and
    of a robot's rim around it: no echo comes from them, and a path that crosses a hidden face crossed the
    face hiding it first, so dropping them changes no reading.
    """

    __slots__ = ("size", "n", "e", "n_offset", "e_offset", "length", "inward", "half", "reflects", "points",
                 "reach", "radius", "short", "centres")

    def __init__(self, faces: CellSegments, specular: np.ndarray, vertices: np.ndarray, cylinders: np.ndarray,
                 region: np.ndarray | None = None):
        ne = faces.proj[:, :2 * faces.size]
        offsets = np.concatenate([faces.normal_offset, faces.along_offset])
        if region is not None and faces.size:
            ends = np.vstack([np.column_stack([faces.ax, faces.ay]), np.column_stack([faces.bx, faces.by])])
            hidden = _hidden(region, np.vstack([ends, vertices[:, :2]]), ne, offsets, faces.length)
            k = faces.size
            keep = ~(hidden[:k] & hidden[k:2 * k]).any(axis=1)  # both ends hidden by one same face
            vertices = vertices[~hidden[2 * k:].any(axis=1)]
        else:
            keep = np.ones(faces.size, bool)
        k, kv, kc = int(keep.sum()), len(vertices), len(cylinders)
        self.size = k
        nx, ny, ex, ey = faces.nx[keep], faces.ny[keep], faces.ex[keep], faces.ey[keep]
        #: P @ n - n_offset = n . (P - A) and P @ e - e_offset = e . (P - A), for every face at once
        self.n, self.e = np.vstack([nx, ny]), np.vstack([ex, ey])
        self.n_offset, self.e_offset = faces.normal_offset[keep], faces.along_offset[keep]
        self.length = faces.length[keep]
        self.inward = -(nx + 1j * ny)  # -n: from free space into the face, as a complex number
        #: a foot at e . (P - A) = s reflects where |s - half| <= reflects: half the face, -1 on a cylinder
        self.half = self.length / 2
        self.reflects = np.where(specular[keep], self.half, -1.0)
        #: the vertices, then the cylinders' centres, as complex numbers
        self.points = np.concatenate([vertices[:, 0] + 1j * vertices[:, 1], cylinders[:, 0] + 1j * cylinders[:, 1]])
        self.centres = self.points[kv:]
        #: per face, vertex and cylinder: how far it may be heard (corners, concave near 90 deg, as far as the
        #: sonar reaches; edges, the other vertices the grid lists, only within EDGE_RANGE), a cylinder's
        #: radius (its echo comes from its surface) and how short of it its path is tested (its polygon)
        corner = (vertices[:, 2] >= CORNER_ANGLES[0]) & (vertices[:, 2] <= CORNER_ANGLES[1])
        self.reach = np.concatenate([np.full(k, math.inf), np.where(corner, math.inf, EDGE_RANGE),
                                     np.full(kc, math.inf)])
        self.radius = np.concatenate([np.zeros(k + kv), cylinders[:, 2]])
        self.short = np.concatenate([np.zeros(k + kv), np.full(kc, CIRCLE_TOLERANCE + 1e-3)])


class SegmentGrid:
    """A uniform grid over a map: per cell, the front-facing edges within ``reach``, and what the sonar hears."""

    def __init__(self, segments: np.ndarray, solid: shapely.Geometry | None, cell: float = CELL,
                 reach: float = REACH, cylinders: np.ndarray | tuple = ()):
        self.cell = cell
        self.reach = reach
        segs = _oriented(np.asarray(segments, dtype=float).reshape(-1, 4), solid)
        cyl = np.asarray(cylinders, dtype=float).reshape(-1, 3)
        self._specular = ~_on_cylinders(segs, cyl)
        self._vertices = _vertices(segs, self._specular)
        self._cylinders = cyl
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
        v = self._vertices
        edge_reach = min(reach, EDGE_RANGE + RIM)
        self._vstarts, self._vindex = self._build_points(v[:, :2], np.where(v[:, 2] >= EDGE_ANGLE, edge_reach, reach))
        self._cstarts, self._cindex = self._build_points(cyl[:, :2], reach + cyl[:, 2])
        self._cache: dict[int, CellSegments] = {}
        self._echoes: dict[int, Echoes] = {}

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
            facing = (cx - ax) * -ey + (cy - ay) * ex + half * (abs(ex) + abs(ey)) + RIM > 0
            keep = (rr.ravel() * self.cols + cc.ravel())[near & facing]
            cells.append(keep)
            owners.append(np.full(len(keep), k))
        return self._csr(cells, owners)

    def _build_points(self, points: np.ndarray, reach: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """CSR lists of the points within their ``reach`` of some point of each cell."""
        half = self.cell / 2
        cells, owners = [], []
        for k, ((px, py), r) in enumerate(zip(points, reach)):
            radius = r + half * math.sqrt(2.0)
            c0 = max(0, int((px - radius - self.x0) / self.cell))
            c1 = min(self.cols - 1, int((px + radius - self.x0) / self.cell))
            r0 = max(0, int((py - radius - self.y0) / self.cell))
            r1 = min(self.rows - 1, int((py + radius - self.y0) / self.cell))
            cc, rr = np.meshgrid(np.arange(c0, c1 + 1), np.arange(r0, r1 + 1))
            cx = self.x0 + (cc.ravel() + 0.5) * self.cell
            cy = self.y0 + (rr.ravel() + 0.5) * self.cell
            keep = (rr.ravel() * self.cols + cc.ravel())[np.hypot(cx - px, cy - py) <= radius]
            cells.append(keep)
            owners.append(np.full(len(keep), k))
        return self._csr(cells, owners)

    def _csr(self, cells: list[np.ndarray], owners: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        cell_ids = np.concatenate(cells) if cells else np.zeros(0, int)
        ids = np.concatenate(owners) if owners else np.zeros(0, int)
        order = np.argsort(cell_ids, kind="stable")
        starts = np.searchsorted(cell_ids[order], np.arange(self.rows * self.cols + 1))
        return starts, ids[order]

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
            found = CellSegments(self._segs[self._index[self._starts[cid]:self._starts[cid + 1]]] if cid >= 0
                                 else np.zeros((0, 4)))
            if len(self._cache) >= _CACHE_CELLS:
                self._cache.clear()
            self._cache[cid] = found
        return found

    def echoes(self, x: float, y: float) -> Echoes:
        """What the sonar may hear from (x, y): the faces, vertices and cylinders of its cell (see ``Echoes``)."""
        cid = self.cell_of(x, y)
        found = self._echoes.get(cid)
        if found is None:
            if cid < 0:
                found = Echoes(CellSegments(np.zeros((0, 4))), np.zeros(0, bool), np.zeros((0, 3)), np.zeros((0, 3)))
            else:
                k = self._index[self._starts[cid]:self._starts[cid + 1]]
                v = self._vindex[self._vstarts[cid]:self._vstarts[cid + 1]]
                c = self._cindex[self._cstarts[cid]:self._cstarts[cid + 1]]
                col, row = cid % self.cols, cid // self.cols
                x0, y0 = self.x0 + col * self.cell - RIM, self.y0 + row * self.cell - RIM
                x1, y1 = x0 + self.cell + 2 * RIM, y0 + self.cell + 2 * RIM
                # a cell as large as the reach (one cell for the whole map: the brute force) hides nothing
                region = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]) if self.cell < self.reach else None
                found = Echoes(CellSegments(self._segs[k]), self._specular[k], self._vertices[v], self._cylinders[c],
                               region)
            if len(self._echoes) >= _CACHE_CELLS:
                self._echoes.clear()
            self._echoes[cid] = found
        return found

    def clearance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest solid point, capped at ``reach`` (beyond it the lists are blind)."""
        return min(nearest(self.near(x, y), x, y)[0], self.reach)

    def entries(self, px: float, py: float, qx: float, qy: float) -> int:
        """How many solids the straight line P -> Q enters: the walls a sound or a voice passes through."""
        segs = self.near(px, py) if math.hypot(qx - px, qy - py) < self.reach else self.all
        return crossings(segs, px, py, qx, qy)


def grid_for(floor_map: FloorMap) -> SegmentGrid:
    """The grid of a map, built once per map and shared by every robot driving in it (batch runs)."""
    grid = _GRIDS.get(floor_map)
    if grid is None:
        grid = SegmentGrid(floor_map.segments(), floor_map.solid, cylinders=floor_map.cylinders)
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


def _on_cylinders(segs: np.ndarray, cylinders: np.ndarray) -> np.ndarray:
    """Which edges belong to a cylinder's polygon: tangent to its circle at their middle, ends just outside."""
    on = np.zeros(len(segs), bool)
    for cx, cy, r in cylinders:
        mid = np.hypot((segs[:, 0] + segs[:, 2]) / 2 - cx, (segs[:, 1] + segs[:, 3]) / 2 - cy)
        ends = np.maximum(np.hypot(segs[:, 0] - cx, segs[:, 1] - cy), np.hypot(segs[:, 2] - cx, segs[:, 3] - cy))
        on |= (np.abs(mid - r) < 1e-6) & (ends <= r + CIRCLE_TOLERANCE + 1e-6)
    return on


def _vertices(segs: np.ndarray, specular: np.ndarray) -> np.ndarray:
    """The outline's echoing vertices as rows x, y, free angle (rad): where an edge ends and the next begins.

    The free angle at a vertex is the angle of free space between the edge leaving it and the edge arriving
    at it, counter-clockwise (free space is on their left): 90 deg in a room's corner, 270 deg at a wall's
    end. Only corners (``CORNER_ANGLES``) and edges (``EDGE_ANGLE`` and more) are kept, and not the vertices
    between two edges of one cylinder.
    """
    starts = {(round(ax, 9), round(ay, 9)): k for k, (ax, ay, _, _) in enumerate(segs)}
    rows = []
    for k, (ax, ay, bx, by) in enumerate(segs):
        j = starts.get((round(bx, 9), round(by, 9)))
        if j is None or j == k or not (specular[k] or specular[j]):
            continue
        e1x, e1y = (bx - ax) / math.hypot(bx - ax, by - ay), (by - ay) / math.hypot(bx - ax, by - ay)
        cx, cy, dx, dy = segs[j]
        e2x, e2y = (dx - cx) / math.hypot(dx - cx, dy - cy), (dy - cy) / math.hypot(dx - cx, dy - cy)
        alpha = math.atan2(-e2x * e1y + e2y * e1x, -(e2x * e1x + e2y * e1y)) % (2 * math.pi)
        if CORNER_ANGLES[0] <= alpha <= CORNER_ANGLES[1] or alpha >= EDGE_ANGLE:
            rows.append((bx, by, alpha))
    return np.array(rows, dtype=float).reshape(-1, 3)


def _hidden(region: np.ndarray, targets: np.ndarray, ne: np.ndarray, offsets: np.ndarray,
            length: np.ndarray) -> np.ndarray:
    """(targets, faces): whether the face hides the target point from every point of the convex ``region``.

    A face hides a point from a convex region when the segments from the region's corners to the point all
    enter the face's solid through it (the points it hides from a point are a convex shadow, and the region's
    points whose segment to a given point crosses it a convex cone).
    """
    k = len(length)
    c = region @ ne - offsets  # (corners, 2K)
    t = targets @ ne - offsets  # (targets, 2K)
    side_c, along_c = c[:, None, :k], c[:, None, k:]
    side_t, along_t = t[None, :, :k], t[None, :, k:]
    at = side_c * along_t - along_c * side_t
    cross = (side_c > 0.0) & (side_t < -_EPS) & (at >= 0.0) & (at <= length * (side_c - side_t))
    return cross.all(axis=0)
