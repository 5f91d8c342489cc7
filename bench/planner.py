"""Planner speed and path quality on generated offices, against a visibility-graph reference in the same run.

For offices of 20, 80 and 160 rooms, with and without pillars: the time from a
loaded map to a first path (decomposition + query), the median query time on
the built decomposition, and path length against the true shortest path from
extremitypathfinder (a visibility-graph planner), whose preparation and query
times are measured on the same free space and the same queries.

    python bench/planner.py [--sizes 20 80 160] [--queries 200] [--ref-queries 30]
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

import numpy as np
import shapely
from shapely.geometry import LineString, Point

from missionctl.deliberative.generate import office
from missionctl.deliberative.planner import Planner


def free_points(planner: Planner, region: shapely.Geometry, n: int, rng: np.random.Generator) -> list[tuple]:
    x0, y0, x1, y1 = region.bounds
    shapely.prepare(region)
    out: list[tuple[float, float]] = []
    while len(out) < n:
        p = (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
        if region.contains(Point(p)) and planner.free(p):
            out.append(p)
    return out


def reference(region: shapely.Geometry):  # type: ignore[no-untyped-def]
    from extremitypathfinder import PolygonEnvironment

    poly = shapely.orient_polygons(region)
    env = PolygonEnvironment()
    env.store(list(poly.exterior.coords)[:-1], [list(h.coords)[:-1] for h in poly.interiors])
    env.prepare()
    return env


def bench(rooms: int, pillars: bool, queries: int, ref_queries: int) -> dict[str, float]:
    rng = np.random.default_rng(rooms * 2 + pillars)
    floor_map = office(rooms, pillars=pillars, seed=rooms)
    home, fax = floor_map.point("home"), floor_map.point("fax_room")
    builds = []
    for _ in range(5):
        t0 = time.perf_counter()
        planner = Planner(floor_map)
        planner.plan(home, fax)
        builds.append(time.perf_counter() - t0)
    main = max(shapely.get_parts(planner.free_space), key=lambda g: g.area)
    pts = free_points(planner, main, 2 * queries, rng)
    pairs = list(zip(pts[::2], pts[1::2]))
    times, lengths = [], []
    for a, b in pairs:  # cold: the graph's edges are made as A* first needs them
        t0 = time.perf_counter()
        lengths.append(planner.plan(a, b).length)
        times.append(time.perf_counter() - t0)
    warm = []
    for a, b in pairs:  # warm: what an executive planning again and again on one map sees
        t0 = time.perf_counter()
        planner.plan(a, b)
        warm.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env = reference(main)
    ref_prep = time.perf_counter() - t0
    # extremitypathfinder sometimes returns a "shorter" path through a wall junction (seen at flat
    # wall ends meeting a wall); such paths are checked against free space and left out.
    near_free = main.buffer(1e-6)
    shapely.prepare(near_free)
    ref_times, ratios, invalid = [], [], 0
    for (a, b), ours in list(zip(pairs, lengths))[:ref_queries]:
        t0 = time.perf_counter()
        path, best = env.find_shortest_path(a, b)
        ref_times.append(time.perf_counter() - t0)
        if best and len(path) > 1 and not near_free.covers(LineString(path)):
            invalid += 1
        elif best:
            ratios.append(ours / best)
    return {
        "regions": len(planner.decomposition.regions),
        "build_med_ms": 1e3 * statistics.median(builds), "build_min_ms": 1e3 * min(builds),
        "query_med_ms": 1e3 * statistics.median(times), "warm_med_ms": 1e3 * statistics.median(warm),
        "ref_prep_s": ref_prep, "ref_query_med_ms": 1e3 * statistics.median(ref_times),
        "ratio_med": statistics.median(ratios), "ratio_max": max(ratios), "ref_invalid": invalid,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[20, 80, 160])
    ap.add_argument("--queries", type=int, default=200)
    ap.add_argument("--ref-queries", type=int, default=30)
    args = ap.parse_args()
    print("map -> path: decomposition + first query (median / min of 5); query: median of "
          f"{args.queries}, first pass (cold) and again (warm); speed-up: reference / warm; "
          f"reference = extremitypathfinder on the same free space, {args.ref_queries} queries")
    head = (f"{'rooms':>5} {'pillars':>7} {'regions':>7} {'map->path ms':>13} {'query ms cold/warm':>18} "
            f"{'ref prep s':>10} {'ref query ms':>12} {'speed-up':>8} {'length/opt med':>14} {'max':>6} {'ref bad':>7}")
    print(head)
    for rooms in args.sizes:
        for pillars in (False, True):
            r = bench(rooms, pillars, args.queries, args.ref_queries)
            print(f"{rooms:>5} {str(pillars):>7} {r['regions']:>7} "
                  f"{r['build_med_ms']:>6.1f} /{r['build_min_ms']:>5.1f} "
                  f"{r['query_med_ms']:>9.3f} /{r['warm_med_ms']:>6.3f} "
                  f"{r['ref_prep_s']:>10.2f} {r['ref_query_med_ms']:>12.1f} "
                  f"{r['ref_query_med_ms'] / r['warm_med_ms']:>7.0f}x {r['ratio_med']:>14.4f} "
                  f"{r['ratio_max']:>6.4f} {r['ref_invalid']:>7}",
                  flush=True)
    print("targets: 20 rooms map->path < 20 ms; query < 1 ms at 20 rooms, < 3 ms at 160; >= 20x faster per query "
          "than the reference; length within 2 % of optimal")


if __name__ == "__main__":
    main()
