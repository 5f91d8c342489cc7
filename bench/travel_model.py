"""The timeline's travel model, measured: how long a planned state takes against its planned path.

``check --timeline --map`` times a planned state from its planned path
(``compiler.timeline.TravelModel``): nominally ``length / BASE_SPEED`` (the
speed the executive drives MoveToGoal at) plus a cost per degree turned on the
spot before setting off and one per degree turned at the path's corners,
within an interval around it. This script is where those numbers come
from. It drives the standard GoTo between random places of generated offices,
the map kinds of bench/navigation.py (not the shipped office, whose fax runs
the model is then judged on), with the odometry noise a scenario has unless it
says otherwise (the fax scenarios' own: 1 cm and 0.5 deg per sqrt(m)):

1. calibration: offices of seeds 200+k; the two turning costs are fitted on
   the kinds without pillars (the median line: least absolute deviations),
   and the interval is the 2.5-97.5 % range of measured / nominal there;
2. held out: other offices of the same kinds (seeds 300+k), where the
   interval's coverage is counted, kind by kind;
3. out of sample: the fax mission's planned states in the shipped office over
   several seeds of no_helpers and helpers (odometry noise, people).

The baseline, measured on the same runs: the model as it was fitted before
navigation was reworked (0.08 s/deg however the robot turns, [length / 0.5 m/s,
nominal x 1.45 + 10 s]).

    python bench/travel_model.py [--pairs 60] [--seeds 8] [--exact]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from navigation import EXACT, MAPS, one  # the same GoTo runs on generated offices as bench/navigation.py

from missionctl.app import prepare, simulate
from missionctl.compiler.timeline import Leg, TravelModel
from missionctl.deliberative.generate import office
from missionctl.deliberative.planner import PlanningError, planner_for
from missionctl.executive.executive import BASE_SPEED
from missionctl.robots.sim.odometry import OdometryModel

ROOMS = 20


class Before(TravelModel):
    """The model before navigation was reworked (issue 10): what the refit is judged against."""

    def time(self, leg: Leg) -> tuple[float, float, float]:
        nominal = leg.length / self.speed + 0.08 * (leg.spin + leg.corners)
        return (leg.length / self.fastest, nominal, nominal * 1.45 + 10.0)


BEFORE = Before()
Row = tuple[str, Leg, float]  # (map kind or state, leg, measured time s)


def calibrated(kind: str) -> bool:
    """The kinds the model is fitted on and claims: offices without pillars (a corridor narrowed by pillars is
    slower, and by how much depends on where the pillars stand)."""
    return "pillars" not in kind


def runs(seed0: int, pairs: int, odometry: OdometryModel) -> list[Row]:
    """(map kind, leg, measured time) of standard GoTo runs between random places of generated offices (the runs
    that arrived; the others are counted and printed)."""
    rows = []
    for k, (kind, kw) in enumerate(MAPS):
        fm = office(ROOMS, seed=seed0 + k, **kw)
        planner = planner_for(fm)
        names = sorted(fm.places)
        rng = np.random.default_rng([seed0, k])
        chosen = failed = 0
        while chosen < pairs:
            a, b = (fm.places[names[i]] for i in rng.choice(len(names), 2, replace=False))
            try:
                plan = planner.plan((a.x, a.y), (b.x, b.y))
            except PlanningError:
                continue
            chosen += 1
            heading = float(rng.uniform(-math.pi, math.pi))
            arrived, _, _, ratio, _ = one(fm, (a.x, a.y, heading), (b.x, b.y), plan.length, "",
                                          seed=seed0 * 10 + 1000 * k + chosen, odometry=odometry)
            if not arrived:
                failed += 1
                continue
            leg = TravelModel.geometry([tuple(w) for w in plan.waypoints], heading)
            rows.append((kind, leg, ratio * plan.length / BASE_SPEED))
        if failed:
            print(f"  ({kind}, seed {seed0 + k}: {failed} of {pairs} runs did not arrive, left out)")
    return rows


def fax_runs(seeds: int) -> list[Row]:
    """(state, leg, measured) of the fax mission's planned states in the shipped office."""
    out = []
    for name in ("no_helpers", "helpers"):
        prepared = prepare(name)
        for seed in range(seeds):
            events: list = []
            simulate(prepared, seed, [events.append])
            for plan in (e for e in events if e.type == "plan"):
                left = next((e for e in events if e.type == "transition" and e.t >= plan.t
                             and e.from_ == plan.state), None)
                if left is None or "AtGoal" not in left.cause:
                    continue
                pose = [e for e in events if e.type == "sample" and e.t <= plan.t][-1].pose
                leg = TravelModel.geometry([plan.start, *plan.waypoints], pose[2])
                out.append(("fax: " + plan.state, leg, left.t - plan.t))
    return out


def calibrate(rows: list[Row]) -> tuple[float, float, float, float]:
    """(spin cost, corner cost, low, high): the costs s/deg of the median line through measured - length /
    BASE_SPEED against the degrees turned on the spot and at corners (least absolute deviations, by iteratively
    reweighted least squares: the few runs a drifting belief sends astray do not pull it), and the 2.5 and 97.5 %
    of measured / nominal with them."""
    x = np.array([(leg.spin, leg.corners) for _, leg, _ in rows])
    y = np.array([m - leg.length / BASE_SPEED for _, leg, m in rows])
    beta = np.linalg.lstsq(x, y, rcond=None)[0]
    for _ in range(100):
        w = 1 / np.sqrt(np.maximum(np.abs(y - x @ beta), 1e-3))
        beta = np.linalg.lstsq(x * w[:, None], y * w, rcond=None)[0]
    spin, corner = (float(b) for b in beta)
    model = TravelModel(spin_cost=spin, corner_cost=corner)
    low, high = np.percentile([m / model.time(leg)[1] for _, leg, m in rows], [2.5, 97.5])
    return spin, corner, float(low), float(high)


def table(label: str, rows: list[Row], model: TravelModel) -> None:
    """Per map kind: measured / nominal (median, 5-95 %, extremes) and both models' coverage and median width."""
    print(f"{label}: measured / nominal of the model; share inside the interval and its median width, "
          f"the model against the baseline (before)")
    print(f"  {'kind':24s} {'runs':>4s} {'median':>7s} {'5-95 %':>12s} {'min-max':>12s} {'inside':>7s} "
          f"{'width':>7s} {'before':>7s} {'width':>7s}")
    kinds = dict.fromkeys(k for k, *_ in rows)
    for kind in [*kinds, "without pillars", "all"]:
        mine = [r for r in rows if r[0] == kind or kind == "all" or (kind == "without pillars" and calibrated(r[0]))]
        if not mine or (kind == "without pillars" and len(mine) == len(rows)):
            continue
        ratio = np.array([m / model.time(leg)[1] for _, leg, m in mine])
        cover = {}
        for name, mod in (("now", model), ("before", BEFORE)):
            times = [(mod.time(leg), m) for _, leg, m in mine]
            cover[name] = (np.mean([lo <= m <= hi for (lo, _, hi), m in times]) * 100,
                           np.median([hi - lo for (lo, _, hi), _ in times]))
        p5, p95 = np.percentile(ratio, [5, 95])
        print(f"  {kind:24s} {len(mine):4d} {np.median(ratio):7.2f} {p5:5.2f}-{p95:<6.2f} "
              f"{ratio.min():5.2f}-{ratio.max():<6.2f} {cover['now'][0]:6.0f}% {cover['now'][1]:6.1f}s "
              f"{cover['before'][0]:6.0f}% {cover['before'][1]:6.1f}s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pairs", type=int, default=60, help="start/goal pairs per map kind, each of the two sets")
    ap.add_argument("--seeds", type=int, default=8, help="seeds of each fax scenario")
    ap.add_argument("--exact", action="store_true", help="exact odometry: navigation alone, no drifting belief")
    args = ap.parse_args()
    odometry = EXACT if args.exact else OdometryModel()
    t0 = time.perf_counter()
    fit = runs(200, args.pairs, odometry)
    cal = [r for r in fit if calibrated(r[0])]
    spin, corner, low, high = calibrate(cal)
    model = TravelModel()
    print(f"{len(cal)} GoTo runs on the generated offices without pillars ({ROOMS} rooms, seeds 200+k): the median "
          f"line is length / {BASE_SPEED} m/s + {spin:.4f} s/deg turned on the spot + {corner:.4f} s/deg at corners; "
          f"measured / nominal 2.5-97.5 %: {low:.3f}-{high:.3f}")
    print(f"TravelModel has {model.spin_cost} and {model.corner_cost} s/deg, [max(length / {model.fastest} m/s, "
          f"nominal x {model.low}), nominal x {model.high}]; before: 0.08 s/deg, "
          f"[length / {BEFORE.fastest} m/s, nominal x 1.45 + 10 s]")
    table("calibration offices (seeds 200+k)", fit, model)
    table("held-out offices (seeds 300+k)", runs(300, args.pairs, odometry), model)
    fax = fax_runs(args.seeds)
    table(f"out of sample, the fax mission's planned states in the shipped office (no_helpers and helpers, seeds "
          f"0-{args.seeds - 1})", fax, model)
    print(f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
