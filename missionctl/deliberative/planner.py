"""The deliberative path planner (the paper's section 3.1): waypoints for GoTo.

Read top to bottom: configuration space and convex regions are built once per
map (``Planner.__init__``); a query locates its two ends in the regions, runs
A* over the graph whose nodes sit on the edges shared by neighbouring regions
(their mid-points, MissionLab's choice, plus their ends and, on long edges,
points between), and pulls the result taut through that chain of regions with
the simple stupid funnel algorithm, so the path is the shortest one inside its
corridor of regions. The query is plain Python on precomputed lists; shapely
only locates the two ends.

An end that lies in the clearance zone but not in a wall (the robot hugging a
wall, a place near furniture) is snapped to the nearest free point; only an end
truly inside a wall or obstacle, or with no room for the robot near it, fails.
"""

from __future__ import annotations

import heapq
import math
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.ops import nearest_points

from missionctl.deliberative import places
from missionctl.deliberative.cspace import configuration_space
from missionctl.deliberative.floormap import FloorMap
from missionctl.deliberative.regions import Decomposition, decompose
from missionctl.diagnostics import BadInput, Diagnostic
from missionctl.platform import RADIUS as ROBOT_RADIUS
from missionctl.poses import xy_text

XY = tuple[float, float]

#: extra room beyond the radius (m): keeps 0.9 m doors open (free width 0.9 - 2 * 0.33 = 0.24 m)
CLEARANCE = 0.10
#: the most distance (m) between two crossing points of a portal in the region graph
NODE_SPACING = 1.0
#: how finely (m) a path is sampled, and its cross-sections searched, when it is moved to the avoidance's valley
#: (resolution, not calibration: halving it moves the waypoints by less than it)
CENTRE_STEP = 0.1
_GOAL = -2  # the A* state of having reached the goal
_WINDOW = 64  # the ends of a simplified step judged at once
#: how deep (m) in a plan's route a point is surely clear of the solid by the margin: far more than the
#: rounding of the free space's outline, far less than CENTRE_STEP (numerics, not calibration)
_CORE = 1e-5
#: what crossing a portal the plan is asked to avoid costs (m): more than any detour on a floor, so a plan
#: crosses as few of them as it can, and is the shortest of those (an ordering, not calibration)
AVOIDED = 1e4


class PlanningError(BadInput):
    """No plan: which end (``start``/``goal``, or None) is the problem, and where it is."""

    def __init__(self, message: str, end: str | None = None, point: XY | None = None, hint: str | None = None):
        super().__init__(Diagnostic(message, hint=hint))
        self.end = end
        self.point = point


@dataclass(frozen=True)
class Plan:
    """Waypoints from the start (first) to the goal (last), their length (m) and regions traversed.

    ``crossings`` are the portals the path crosses, in order, each with the
    length along the path at which it is crossed: the passages the exception
    manager can block when progress stops in front of one.
    """

    waypoints: list[XY]
    length: float
    regions: int
    crossings: tuple[tuple[int, float], ...] = ()

    def to_json(self) -> dict[str, Any]:
        return {"waypoints": [[round(x, 4), round(y, 4)] for x, y in self.waypoints],
                "length": round(self.length, 4), "regions": self.regions}


class Planner:
    """One map's configuration space, convex regions and region graph, built once, queried often."""

    def __init__(self, floor_map: FloorMap, robot_radius: float = ROBOT_RADIUS, clearance: float = CLEARANCE):
        self.floor_map = floor_map
        self.robot_radius = robot_radius
        self.clearance = clearance
        self.margin = robot_radius + clearance
        self.grown, self.free_space = configuration_space(floor_map, self.margin)
        self.decomposition: Decomposition = decompose(self.free_space)
        d = self.decomposition
        self._polygons = _polygons(d)
        self._tree = shapely.STRtree(self._polygons)
        self._narrow: dict[float, frozenset[int]] = {}
        self._build_graph()

    def _build_graph(self) -> None:
        """The region graph, as A* states: a portal crossed one way, at one of its crossing points.

        Crossing c = 2p enters region b of portal p, 2p + 1 enters region a. A portal's crossing
        points are its mid-point (MissionLab's node), its two ends and, on long portals, points
        at most ``NODE_SPACING`` apart: shortest paths bend at portal ends, and a long portal
        crossed far from any node made A* go the wrong way round an obstacle on random maps
        (14 % too long with mid-points alone). Every edge joins two points of one convex region,
        so it is a straight line in free space.
        """
        d = self.decomposition
        vx = d.vertices
        self.nodes: list[XY] = []  # MissionLab's graph nodes: the portals' mid-points, in portal order
        self._xy: list[XY] = []  # the point of each state
        self._crossing: list[int] = []  # the crossing of each state
        self._states: list[range] = []  # the states of each crossing
        self._entered: list[int] = []  # the region each crossing enters
        for a, b, u, v in d.portals:
            (x0, y0), (x1, y1) = vx[u], vx[v]
            self.nodes.append(((x0 + x1) / 2, (y0 + y1) / 2))
            n = max(2, 2 * math.ceil(math.hypot(x1 - x0, y1 - y0) / (2 * NODE_SPACING)))  # even: keeps the mid
            points = [(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n) for k in range(n + 1)]
            for region in (b, a):
                self._states.append(range(len(self._xy), len(self._xy) + len(points)))
                self._crossing += [len(self._entered)] * len(points)
                self._xy += points
                self._entered.append(region)
        # The edges out of each state, made when A* first expands it and kept for later queries.
        self._next: list[list[tuple[int, float, float, float]] | None] = [None] * len(self._xy)

    def _edges(self, s: int) -> list[tuple[int, float, float, float]]:
        """The edges out of state ``s`` (target, length, target's x, y): to the other portals of its region."""
        d = self.decomposition
        c = self._crossing[s]
        r = self._entered[c]
        x, y = self._xy[s]
        xy = self._xy
        edges = [(t, math.hypot(xy[t][0] - x, xy[t][1] - y), xy[t][0], xy[t][1])
                 for q in d.region_portals[r] if q != c // 2
                 for t in self._states[2 * q + (0 if d.portals[q][0] == r else 1)]]
        self._next[s] = edges
        return edges

    # -- queries -------------------------------------------------------------------------------

    def free(self, point: XY) -> bool:
        """Whether the robot's centre may be at ``point`` (in free configuration space)."""
        return self._locate(point) is not None

    def settle(self, point: XY, what: str = "start") -> XY:
        """Where the plans from ``point`` start: the point, or the nearest free point if it is in the margin.

        PlanningError, naming ``what``, if it is outside the map, inside a wall or
        an obstacle, or where the robot has no room (so no plan could start there).
        """
        return self._settle(point, what)[1]

    def door(self, room: str) -> XY:
        """The mid-point of a room's door opening."""
        return places.door(self.floor_map, room)

    def outside(self, room: str, offset: float = 1.0) -> XY:
        """A free point ``offset`` metres beyond a room's door, on the far side from the room."""
        point = places.outside(self.floor_map, room, offset)
        return self._settle(point, f"the point outside the door of room '{room}'")[1]

    def passage(self, portal: int) -> tuple[XY, XY]:
        """The two ends of a portal: a chord of free space between regions (a door's mouth, a corridor's width)."""
        _, _, u, v = self.decomposition.portals[portal]
        return self.decomposition.vertices[u], self.decomposition.vertices[v]

    def plan(self, start: XY, goal: XY, blocked: frozenset[int] = frozenset(), *, min_width: float = 0.0,
             keep: float = 0.0, reach: float = 0.0, avoid: frozenset[int] = frozenset()) -> Plan:
        """The shortest path within the best chain of regions; PlanningError saying which end fails.

        ``blocked`` portals are closed, as if walled off: the exception manager's
        repair of a plan whose passage is obstructed. A state whose avoidance
        needs room asks for ``min_width``: portals narrower than that (free width
        for the robot's centre) are avoided while some route has none, and the
        path keeps ``keep`` farther than the planner's margin from the corners it
        bends round, where the portals are wide enough (each portal is narrowed
        by ``keep`` at both ends, at most to its middle): so the plan runs where
        the reactive layer is at ease, down the middle of doors. The ``avoid``
        portals are crossed only as few times as any route allows (each costs
        ``AVOIDED``): those the state's avoidance would be held back at. With the
        avoidance's ``reach`` (its safety margin plus its sphere, from the
        robot's centre), the path is then moved into the avoidance's valley
        (``_centred``).
        """
        start, goal = (float(start[0]), float(start[1])), (float(goal[0]), float(goal[1]))
        s_region, s_free = self._settle(start, "start")
        g_region, g_free = self._settle(goal, "goal")
        d = self.decomposition
        if d.component[s_region] != d.component[g_region]:
            reason, hint = what_closes(self.floor_map, s_free, g_free, self.robot_radius, self.clearance)
            raise PlanningError(
                f"goal {xy_text(goal)} is unreachable from start {xy_text(start)}: "
                f"{reason}", end="goal", point=goal, hint=hint)
        chain: list[int] | None = []
        if s_region != g_region:
            chain = None
            if min_width > 0:
                chain = self._search(s_free, s_region, g_free, g_region, blocked | self._narrower(min_width), avoid)
            if chain is None:
                chain = self._search(s_free, s_region, g_free, g_region, blocked, avoid)
        if chain is None:
            raise PlanningError(
                f"no route from {xy_text(start)} to {xy_text(goal)} avoids the "
                f"blocked passage{'s' if len(blocked) > 1 else ''}", end="goal", point=goal)
        portals = [(s_free, s_free)]
        for s in chain:
            _, _, u, v = d.portals[s // 2]
            pu, pv = d.vertices[u], d.vertices[v]
            portals.append(_narrowed((pv, pu) if s % 2 == 0 else (pu, pv), keep))
        portals.append((g_free, g_free))
        path = _funnel(portals)
        if reach > 0:
            path = self._centred(path, reach, [s_region, g_region, *(self._entered[c] for c in chain)])
        waypoints = ([start] if start != s_free else []) + path + ([goal] if goal != g_free else [])
        length = sum(math.dist(a, b) for a, b in zip(waypoints, waypoints[1:]))
        whole = [(d.vertices[d.portals[c // 2][2]], d.vertices[d.portals[c // 2][3]]) for c in chain]
        return Plan(waypoints, length, len(chain) + 1, _crossings(waypoints, [c // 2 for c in chain], whole))

    def _centred(self, path: list[XY], reach: float, regions: list[int]) -> list[XY]:
        """The path moved, across itself, onto the ridge of the clearance (the middle of the free cross-section)
        wherever the avoidance's ``reach`` spans that cross-section: where the avoidance is at rest.

        AvoidStaticObstacles pushes the robot away from everything within its
        reach, so where both sides of a passage are within reach the robot
        settles where the pushes balance, the middle: the field's valley. A
        taut path that runs off the middle there cannot be followed: the walls
        push the robot back to the middle, and along it into whatever stands
        there (a 1.5 m reach in a 2.2 m corridor holds the robot on the
        corridor's centre line, straight into a pillar, while the plan's leg
        runs 0.6 m off it to the gap beside the pillar). On the ridge the
        repulsions of the two sides cancel across the path, so MoveToGoal only
        has to beat what they push back along it. Each point of the path
        (sampled every CENTRE_STEP) whose chord along the normal is narrower
        than twice the reach climbs along the normal to the nearest top of its
        clearance, inside the regions the plan goes through (so it does not
        leave the route, say into a room whose door it passes); elsewhere only
        one side is felt at a time, no valley holds the robot, and the taut
        path stays (the standard GoTo's 0.8 m reach in a 2 m corridor). A point that climbed to
        another ridge comes back between its neighbours, and a step that would
        leave free space goes back to the taut path.
        """
        solid = self.floor_map.solid
        samples = _densify(path, CENTRE_STEP)
        if len(samples) < 3 or solid.is_empty:
            return path
        reach = min(reach, diagonal(self.floor_map))  # no chord is longer: a larger reach spans the same ones
        route = shapely.union_all(self._polygons[sorted(set(regions))])
        within, core = route.buffer(1e-6), route.buffer(-_CORE)
        shapely.prepare(within)
        shapely.prepare(core)
        pts = np.asarray(samples)
        t = np.vstack([pts[1:], pts[-1:]]) - np.vstack([pts[:1], pts[:-1]])
        t /= np.maximum(np.hypot(t[:, 0], t[:, 1]), 1e-12)[:, None]
        normal = np.column_stack([-t[:, 1], t[:, 0]])[1:-1]
        # far enough along the normal to see the end of any chord the reach spans (a chord that runs farther on
        # one side is too wide on that side alone), and no farther than twice the reach
        k, most = 0, int(math.ceil(2 * reach / CENTRE_STEP))
        while k < most and k * CENTRE_STEP + 2 * self.margin < 2 * reach:
            k += 1
        offset = np.zeros(len(normal))
        spans = np.zeros(len(normal), dtype=bool)  # the avoidance reaches both sides of the point's chord
        clearance = self.floor_map.clearance
        rows = np.arange(len(normal))  # the points still climbing
        # coarse, then fine: up the clearance along each normal to its nearest top, where the chord is spanned
        for step, span in ((CENTRE_STEP, k), (CENTRE_STEP / 5, 5)):
            steps = np.arange(-span, span + 1) * step
            tries = offset[rows, None] + steps[None, :]
            cand = pts[1:-1][rows, None, :] + tries[:, :, None] * normal[rows, None, :]
            # The chord and the climb walk out from the point along the normal and stop where it leaves the
            # route: only the run of the route through the point matters. Deep in the route (the core) a point
            # is clear of the solid by the margin, as all free space is; only the points near the route's edge
            # are measured to see where the chord ends, and the spanned chords, to climb: the distance queries,
            # about a microsecond each, were the cost of a plan.
            run = _through_middle(shapely.contains_xy(within, cand[..., 0], cand[..., 1]))
            deep = np.zeros_like(run)
            deep[run] = shapely.contains_xy(core, cand[run][:, 0], cand[run][:, 1])
            clear = np.full(tries.shape, -np.inf)
            edge = run & ~deep
            clear[edge] = clearance(cand[edge])
            inside = _through_middle(deep | (edge & (clear >= self.margin - 1e-9)))
            if step == CENTRE_STEP:  # the chord of the passage the plan goes through, from lo to hi
                lo = span + 1 - np.argmin(inside[:, span::-1], axis=1)  # next to the first cell out of it
                hi = span - 1 + np.argmin(inside[:, span:], axis=1)
                width = (hi - lo) * step + 2 * self.margin
                spans = inside[:, span] & (inside[:, 0] == 0) & (inside[:, -1] == 0) & (width < 2 * reach)
            climb = run & spans[rows, None] & deep
            clear[climb] = clearance(cand[climb])
            for r in np.flatnonzero(spans[rows]).tolist():
                j = span
                for way in (1, -1):  # climb from the current offset to the nearest top of the clearance
                    while 0 <= j + way <= 2 * span and inside[r, j + way] and clear[r, j + way] > clear[r, j] + 1e-9:
                        j += way
                offset[rows[r]] = tries[r, j]
            rows = np.flatnonzero(spans)  # only a spanned chord climbs on
        out = [samples[0], *map(tuple, (pts[1:-1] + offset[:, None] * normal).tolist()), samples[-1]]
        for i in range(1, len(out) - 1):  # a point that climbed to another ridge (the far side of a fork) comes back
            mid = ((out[i - 1][0] + out[i + 1][0]) / 2, (out[i - 1][1] + out[i + 1][1]) / 2)
            if math.dist(out[i], mid) > 2 * CENTRE_STEP:
                out[i] = mid
        free = self.free_space
        moved_steps = [(a, b) for a, b, sa, sb in zip(out, out[1:], samples, samples[1:]) if (a, b) != (sa, sb)]
        steps_in = dict(zip(moved_steps, shapely.covers(free, shapely.linestrings(moved_steps)))) if moved_steps else {}
        changed = True
        while changed:  # keep every step in free space: a step that leaves it goes back to the taut path's
            changed = False
            for i in range(1, len(out)):
                step_i = (out[i - 1], out[i])
                if step_i == (samples[i - 1], samples[i]):
                    continue
                if step_i not in steps_in:  # a step a revert made
                    steps_in[step_i] = bool(free.covers(shapely.LineString(step_i)))
                if not steps_in[step_i]:
                    out[i - 1:i + 1] = samples[i - 1:i + 1]
                    changed = True
        moved = [False, *(bool(v) for v in spans), False]
        return _simplified(out, CENTRE_STEP / 2, free, reach, moved)

    def _narrower(self, width: float) -> frozenset[int]:
        """The portals narrower than ``width``, worked out once per width asked for."""
        if width not in self._narrow:
            self._narrow[width] = frozenset(q for q in range(len(self.decomposition.portals))
                                            if math.dist(*self.passage(q)) < width)
        return self._narrow[width]

    # -- the parts of a query ----------------------------------------------------------------------

    def _locate(self, point: XY) -> int | None:
        hits = self._tree.query(Point(point), predicate="intersects")
        return int(hits[0]) if len(hits) else None

    def _settle(self, point: XY, what: str) -> tuple[int, XY]:
        """The region of ``point`` and the point itself, or the nearest free point if it is in the margin."""
        region = self._locate(point)
        if region is not None:
            return region, point
        pt = Point(point)
        fm = self.floor_map
        end = what if what in ("start", "goal") else None
        at = f"{xy_text(point)}"
        if fm.solid.intersects(pt):
            inside = "a wall" if any(w.intersects(pt) for w in fm.walls) else "an obstacle"
            raise PlanningError(f"{what} {at} is inside {inside}", end=end, point=point)
        x0, y0, x1, y1 = fm.bounds()
        if not (x0 <= point[0] <= x1 and y0 <= point[1] <= y1):
            raise PlanningError(f"{what} {at} is outside map '{fm.name}' "
                                f"(x {x0:.2f} .. {x1:.2f}, y {y0:.2f} .. {y1:.2f})", end=end, point=point)
        if not len(self._polygons):
            raise PlanningError(f"map '{fm.name}' has no room for the robot anywhere", end=end, point=point)
        region = int(self._tree.query_nearest(pt)[0])
        snapped, _ = nearest_points(self._polygons[region], pt)
        # Within this distance the straight step to free space cannot cross a wall (it is shorter than
        # any free point's distance to the solid), so snapping is safe.
        reach = self.margin - 1e-9
        gap = pt.distance(snapped)
        if gap > reach:
            raise PlanningError(f"{what} {at} has no room for the robot: it is {gap:.2f} m from the nearest point "
                                f"a robot of radius {self.robot_radius:g} m (+{self.clearance:g} m) can stand",
                                end=end, point=point)
        return region, (snapped.x, snapped.y)

    def _search(self, start: XY, s_region: int, goal: XY, g_region: int,
                blocked: frozenset[int] = frozenset(), avoid: frozenset[int] = frozenset()) -> list[int] | None:
        """A* over the region graph with the Euclidean heuristic; the crossings of the best chain, in order.

        None when the blocked portals leave no way (without them the component check says there is one).
        """
        d = self.decomposition
        xy, entered, nxt, crossing = self._xy, self._entered, self._next, self._crossing
        gx, gy = goal
        hypot, push, pop = math.hypot, heapq.heappush, heapq.heappop
        inf = math.inf
        best = [inf] * len(xy)
        parent = [-2] * len(xy)  # -2: not expanded yet; -1: reached straight from the start
        heap: list[tuple[float, float, int, int]] = []
        for q in d.region_portals[s_region]:
            if q in blocked:
                continue
            for s in self._states[2 * q + (0 if d.portals[q][0] == s_region else 1)]:
                x, y = xy[s]
                g = hypot(x - start[0], y - start[1]) + (AVOIDED if q in avoid else 0.0)
                best[s] = g
                push(heap, (g + hypot(x - gx, y - gy), g, s, -1))
        while heap:
            _, g, s, came = pop(heap)
            if s == _GOAL:
                chain = []
                while came != -1:
                    chain.append(crossing[came])
                    came = parent[came]
                return chain[::-1]
            if parent[s] != -2 or g > best[s]:
                continue
            parent[s] = came
            if entered[crossing[s]] == g_region:
                x, y = xy[s]
                h = hypot(x - gx, y - gy)
                push(heap, (g + h, g + h, _GOAL, s))
            for t, w, tx, ty in nxt[s] or self._edges(s):
                gt = g + w + (AVOIDED if avoid and crossing[t] // 2 in avoid else 0.0)
                if gt < best[t] and not (blocked and crossing[t] // 2 in blocked):
                    best[t] = gt
                    push(heap, (gt + hypot(tx - gx, ty - gy), gt, t, s))
        if blocked:
            return None
        raise AssertionError("regions of one component are connected")  # the component check comes first


def _through_middle(cells: np.ndarray) -> np.ndarray:
    """Per row, the run of True cells through the middle one (none where the middle one is False)."""
    m = cells.shape[1] // 2
    return np.hstack([np.logical_and.accumulate(cells[:, m::-1], axis=1)[:, :0:-1],
                      np.logical_and.accumulate(cells[:, m:], axis=1)])


def _densify(path: list[XY], step: float) -> list[XY]:
    """The path's points with points between them at most ``step`` apart."""
    out = [path[0]]
    for (x0, y0), (x1, y1) in zip(path, path[1:]):
        n = max(1, math.ceil(math.hypot(x1 - x0, y1 - y0) / step))
        out += [(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n) for k in range(1, n + 1)]
    return out


def _simplified(points: list[XY], tolerance: float, free: shapely.Geometry, longest: float,
                moved: list[bool]) -> list[XY]:
    """Fewer points: each straight step as long as it stays within ``tolerance`` of the points it skips, in
    ``free`` space, and at most ``longest`` where it skips ``moved`` points (greedy: from each kept point, the
    farthest such one). Centred, a waypoint at most a reach ahead keeps MoveToGoal pulling along the valley.

    The steps from a kept point to the next ``_WINDOW`` ends are judged in one array, and those the
    arithmetic allows are checked against free space in one shapely call: the first that fails ends the step.
    """
    pts = np.asarray(points)
    moved_upto = np.concatenate([[0], np.cumsum(moved)])  # [e + 1] - [i]: how many of points i .. e were moved
    out, i, n = [points[0]], 0, len(points)
    while i < n - 1:
        j = i + 1  # the farthest end reached so far: every step from i to i + 2 .. j + 1 keeps the rules
        a = pts[i]
        while j + 1 < n:
            ends = np.arange(j + 1, min(n, j + 1 + _WINDOW))
            ab = pts[ends] - a
            length = np.hypot(ab[:, 0], ab[:, 1])
            between = pts[i + 1:ends[-1]]  # the points some of these steps skip; each skips those before its end
            off = np.abs(ab[:, :1] * (between[:, 1] - a[1]) - ab[:, 1:] * (between[:, 0] - a[0]))
            off /= np.maximum(length, 1e-12)[:, None]
            skipped = np.arange(i + 1, ends[-1]) < ends[:, None]
            skips_moved = moved_upto[ends + 1] > moved_upto[i]
            bad = ((off > tolerance) & skipped).any(axis=1) | ((length > longest) & skips_moved)
            ok = ends[:np.argmax(bad) if bad.any() else len(ends)]
            if len(ok):
                inside = shapely.covers(free, shapely.linestrings(np.stack([np.broadcast_to(a, (len(ok), 2)),
                                                                            pts[ok]], axis=1)))
                ok = ok[:np.argmin(inside) if not inside.all() else len(ok)]
            j = int(ok[-1]) if len(ok) else j
            if len(ok) < len(ends):
                break
        out.append(points[j])
        i = j
    return out


def _narrowed(portal: tuple[XY, XY], keep: float) -> tuple[XY, XY]:
    """A portal shortened by ``keep`` at both ends, at most to its middle."""
    (x0, y0), (x1, y1) = portal
    length = math.hypot(x1 - x0, y1 - y0)
    if keep <= 0 or length < 1e-9:
        return portal
    f = min(keep, length / 2) / length
    return (x0 + (x1 - x0) * f, y0 + (y1 - y0) * f), (x1 - (x1 - x0) * f, y1 - (y1 - y0) * f)


def what_closes(floor_map: FloorMap, start: XY, goal: XY, radius: float, clearance: float) -> tuple[str, str | None]:
    """Why no free way joins ``start`` and ``goal``: an obstacle, a door too narrow, or walls (message, hint).

    Asked only when a plan fails, so it may build planners of its own: one
    without the obstacles (do they close the way?), and one with the robot's
    bare radius (which narrow passage does the way go through?).
    """
    from shapely import LineString

    need = 2 * (radius + clearance)
    robot = f"a robot of radius {radius:g} m with {clearance:g} m clearance needs {need:.2f} m"
    walls_only = FloorMap(floor_map.name, floor_map.path, floor_map.walls, [], floor_map.rooms, floor_map.places)
    way = _try_plan(walls_only, start, goal, radius, clearance)
    if way is not None:
        line = LineString(way[0].waypoints)
        culprits = [o for o in floor_map.obstacles if o.buffer(radius + clearance, join_style="mitre").intersects(line)]
        if culprits:
            names = [f"the obstacle at ({o.centroid.x:.2f}, {o.centroid.y:.2f}){_in_front(floor_map, o)}"
                     for o in culprits[:3]]
            return (f"{' and '.join(names)} close{'s' if len(culprits) == 1 else ''} the way "
                    f"({robot} to pass)", "move the obstacle, or plan to another place")
    tight = _try_plan(floor_map, start, goal, radius, 0.0)
    if tight is None:
        return (f"walls close the way: no opening a robot of radius {radius:g} m fits through joins them",
                "is a room without a door, or a door not in its wall?")
    width, (mx, my), door = pinch(floor_map, *tight, radius)
    if door is not None:
        return (f"the door of room '{door}' is {math.dist(*floor_map.rooms[door].door):.2f} m wide"
                + (f" and leaves {width:.2f} m" if width < math.dist(*floor_map.rooms[door].door) - 0.01 else "")
                + f": {robot}", "widen the door, or plan around the room")
    return (f"the way narrows to {width:.2f} m near ({mx:.2f}, {my:.2f}): {robot}",
            "widen the opening, or move what stands in it")


def pinch(floor_map: FloorMap, plan: Plan, planner: Planner, radius: float) -> tuple[float, XY, str | None]:
    """The narrowest opening a plan goes through: (width, middle, the room whose door it is, if one).

    The narrowest chord of free space the plan crosses is the pinch; its width
    for the robot's centre plus the planner's growth on both sides is the
    opening's. A plan in one region has no pinch: its width is reported as inf.
    """
    from shapely import LineString

    if not plan.crossings:
        return math.inf, plan.waypoints[0], None
    q = min((q for q, _ in plan.crossings), key=lambda q: math.dist(*planner.passage(q)))
    a, b = planner.passage(q)
    width, middle = math.dist(a, b) + 2 * planner.margin, ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
    for name, room in floor_map.rooms.items():
        if LineString(room.door).distance(shapely.Point(middle)) < radius + 0.3:
            return width, middle, name
    return width, middle, None


def diagonal(floor_map: FloorMap) -> float:
    """The length of the map's diagonal: no passage, chord or growth that matters is longer."""
    x0, y0, x1, y1 = floor_map.bounds()
    return math.hypot(x1 - x0, y1 - y0)


def widest_route(floor_map: FloorMap, start: XY, goal: XY, lo: float,
                 hi: float) -> tuple[float, tuple[Plan, Planner]]:
    """The largest growth in [lo, hi] (to 5 mm) with which ``goal`` can still be planned to, that plan and planner.

    ``lo`` must be plannable. Each try builds a planner: for the rare checks that need it (``check --map``).
    A growth of half the map's diagonal closes every passage, so ``hi`` is searched no higher.
    """
    hi = min(hi, max(lo, diagonal(floor_map) / 2))
    best = _try_plan(floor_map, start, goal, lo, 0.0)
    assert best is not None, f"widest_route needs a plannable lo ({lo} m)"
    while hi - lo > 0.005:
        mid = (lo + hi) / 2
        found = _try_plan(floor_map, start, goal, mid, 0.0)
        lo, hi, best = (mid, hi, found) if found is not None else (lo, mid, best)
    return lo, best


def _try_plan(floor_map: FloorMap, start: XY, goal: XY, radius: float,
              clearance: float) -> tuple[Plan, Planner] | None:
    """A plan on a variant of the map and its planner, or None; never asks ``what_closes``."""
    planner = Planner(floor_map, radius, clearance)
    try:
        (a, _), (b, _) = planner._settle(start, "start"), planner._settle(goal, "goal")
    except PlanningError:
        return None
    if planner.decomposition.component[a] != planner.decomposition.component[b]:
        return None
    return planner.plan(start, goal), planner


def _in_front(floor_map: FloorMap, obstacle: Any) -> str:
    """`` in front of the door of room 'X'`` when the obstacle stands within a metre of a door."""
    from shapely import LineString

    near = [(obstacle.distance(LineString(r.door)), name) for name, r in floor_map.rooms.items()]
    near = [x for x in near if x[0] < 1.0]
    return f" in front of the door of room '{min(near)[1]}'" if near else ""


def _polygons(d: Decomposition) -> np.ndarray:
    """The regions as shapely polygons, built in one vectorised call."""
    if not d.regions:
        return np.empty(0, dtype=object)
    order = np.concatenate([np.asarray(r) for r in d.regions])
    ring = np.repeat(np.arange(len(d.regions)), [len(r) for r in d.regions])
    polygons: np.ndarray = shapely.polygons(shapely.linearrings(np.asarray(d.vertices)[order], indices=ring))
    return polygons


def _crossings(path: list[XY], portals: list[int], ends: list[tuple[XY, XY]]) -> tuple[tuple[int, float], ...]:
    """Where along ``path`` (its length from the start) each portal of the chain is crossed, in chain order."""
    out, k, done = [], 0, 0.0  # k: the path segment being walked, done: the length before it
    for portal, (a, b) in zip(portals, ends):
        while k < len(path) - 1:
            p, q = path[k], path[k + 1]
            at = _segment_meet(p, q, a, b)
            if at is not None:
                out.append((portal, done + at * math.dist(p, q)))
                break
            done += math.dist(p, q)
            k += 1
        else:  # rounding left it just off the path's last point: it is crossed at the end
            out.append((portal, done))
    return tuple(out)


def _segment_meet(p: XY, q: XY, a: XY, b: XY, eps: float = 1e-7) -> float | None:
    """The parameter along p -> q where it meets segment a-b (touching counts), or None."""
    d1, d2 = _cross(a, b, p), _cross(a, b, q)
    if (d1 > eps and d2 > eps) or (d1 < -eps and d2 < -eps):
        return None
    e1, e2 = _cross(p, q, a), _cross(p, q, b)
    if (e1 > eps and e2 > eps) or (e1 < -eps and e2 < -eps):
        return None
    return min(1.0, max(0.0, d1 / (d1 - d2))) if abs(d1 - d2) > 1e-15 else 0.0


def _cross(o: XY, a: XY, b: XY) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _funnel(portals: list[tuple[XY, XY]]) -> list[XY]:
    """Simple stupid funnel algorithm (Mononen): the taut path through (left, right) portals."""
    apex = left = right = portals[0][0]
    apex_i = left_i = right_i = 0
    path = [apex]
    i = 1
    while i < len(portals):
        pl, pr = portals[i]
        if _cross(apex, right, pr) >= 0:  # the right side moves in (or stays)
            if apex == right or _cross(apex, left, pr) < 0:
                right, right_i = pr, i
            else:  # it crossed the left side: the left point is a corner of the path
                path.append(left)
                apex, apex_i = left, left_i
                right, right_i = apex, apex_i
                i = apex_i + 1
                continue
        if _cross(apex, left, pl) <= 0:  # the left side moves in (or stays)
            if apex == left or _cross(apex, right, pl) > 0:
                left, left_i = pl, i
            else:
                path.append(right)
                apex, apex_i = right, right_i
                left, left_i = apex, apex_i
                i = apex_i + 1
                continue
        i += 1
    goal = portals[-1][0]
    if path[-1] != goal or len(path) == 1:  # a plan always has its start and its goal
        path.append(goal)
    return path


def plan_between(floor_map: FloorMap, start: str, goal: str, **kw: float) -> Plan:
    """Plan between two places given as names or ``"x,y"``; errors name the place as the user wrote it."""
    a, b = floor_map.point(start), floor_map.point(goal)
    try:
        return planner_for(floor_map, **kw).plan(a, b)
    except PlanningError as e:
        written = {"start": start, "goal": goal}.get(e.end or "")
        if written is None or written not in floor_map.places:
            raise
        d = e.diagnostics[0]
        raise PlanningError(d.message.replace(f"{e.end} (", f"{e.end} '{written}' (", 1), e.end, e.point,
                            d.hint) from None


_Settings = tuple[tuple[str, float], ...]  # planner_for's keywords, sorted
_PLANNERS: weakref.WeakKeyDictionary[FloorMap, dict[_Settings, Planner]] = weakref.WeakKeyDictionary()


def planner_for(floor_map: FloorMap, **kw: float) -> Planner:
    """The planner of ``floor_map`` with these settings, built on first use: one decomposition per map."""
    per_map = _PLANNERS.setdefault(floor_map, {})
    key = tuple(sorted(kw.items()))
    if key not in per_map:
        per_map[key] = Planner(floor_map, **kw)
    return per_map[key]
