"""The timeline's travel model, measured: how long a planned state takes against its planned path.

``check --timeline --map`` times a planned state from its planned path
(``compiler.timeline.TravelModel``): ``length / BASE_SPEED`` (the speed the
executive drives MoveToGoal at) plus a cost per degree the path turns, and an
interval around it. This script is where those numbers come from. It drives
GoTo missions between random places of generated offices, as bench/navigation.py
does (not the shipped office, whose fax runs the model is then judged on),
fits the turning cost by least squares, and prints how the
measured times sit against the model: the ratio measured / nominal, whose
extremes set the interval. Then it prints the same for the fax mission's
planned states in the shipped office, over several seeds, as the
out-of-sample check.
"""

from __future__ import annotations

import math

import numpy as np

from missionctl.compiler.timeline import TravelModel
from missionctl.deliberative.generate import office
from missionctl.deliberative.planner import PlanningError, planner_for
from missionctl.executive.executive import BASE_SPEED
from missionctl.executive.runner import prepare, simulate
from missionctl.resources import data_dir
from navigation import MAPS, one  # the same GoTo runs on generated offices as bench/navigation.py

PAIRS = 40
ROOMS = 20
#: the offices without pillars, like the shipped one: a corridor narrowed by pillars is slower (up to 2.7 x the
#: nominal time measured there), and the model does not claim it
KINDS = [(name, kw) for name, kw in MAPS if not kw.get("pillars")]


def generated_runs() -> list[tuple[float, float, float]]:
    """(length, turning, measured time) of standard GoTo runs between random places of generated offices."""
    rows = []
    for k, (_, kw) in enumerate(KINDS):
        fm = office(ROOMS, seed=200 + k, doors=(0.8, 1.2), **kw)
        planner = planner_for(fm)
        names = sorted(fm.places)
        rng = np.random.default_rng(k)
        chosen = 0
        while chosen < PAIRS:
            a, b = (fm.places[names[i]] for i in rng.choice(len(names), 2, replace=False))
            try:
                plan = planner.plan((a.x, a.y), (b.x, b.y))
            except PlanningError:
                continue
            chosen += 1
            heading = float(rng.uniform(-math.pi, math.pi))
            arrived, _, _, ratio, _ = one(fm, (a.x, a.y, heading), (b.x, b.y), plan.length, "", seed=1000 * k + chosen)
            if arrived:
                length, turning, _ = TravelModel.geometry([tuple(w) for w in plan.waypoints], heading)
                rows.append((length, turning, ratio * plan.length / BASE_SPEED))
    return rows


def fax_runs(seeds: int = 8) -> list[tuple[str, float, float, float]]:
    """(state, length, turning, measured) of the fax mission's planned states in the shipped office."""
    out = []
    for name in ("no_helpers", "helpers"):
        prepared = prepare(str(data_dir("missions") / "scenarios" / f"{name}.yaml"))
        for seed in range(seeds):
            events: list = []
            simulate(prepared, seed, [events.append])
            plans = [e for e in events if e.type == "plan"]
            for plan in plans:
                left = next((e for e in events if e.type == "transition" and e.t >= plan.t
                             and e.data["from"] == plan.data["state"]), None)
                if left is None or "AtGoal" not in left.data["cause"]:
                    continue
                pose = [e for e in events if e.type == "sample" and e.t <= plan.t][-1].data["pose"]
                length, turning, _ = TravelModel.geometry([plan.data["start"], *plan.data["waypoints"]], pose[2])
                out.append((plan.data["state"], length, turning, left.t - plan.t))
    return out


def main() -> None:
    rows = np.array(generated_runs())
    length, turning, measured = rows.T
    extra = measured - length / BASE_SPEED
    cost = float(np.linalg.lstsq(turning[:, None], extra, rcond=None)[0][0])
    model = TravelModel()
    nominal = length / BASE_SPEED + cost * turning
    ratio = measured / nominal
    kinds = ", ".join(n for n, _ in KINDS)
    print(f"{len(rows)} GoTo runs on {len(KINDS)} generated offices of {ROOMS} rooms ({kinds}): "
          f"measured = length / {BASE_SPEED} m/s + "
          f"{cost:.4f} s/deg of turning (TravelModel has {model.turn_cost})")
    print(f"  residual sd {np.std(measured - nominal):.1f} s; measured / nominal from {ratio.min():.2f} to "
          f"{ratio.max():.2f} (5-95 %: {np.percentile(ratio, 5):.2f}-{np.percentile(ratio, 95):.2f})")
    print(f"  TravelModel's interval [length / {model.fastest} m/s, nominal x {model.slow} + {model.margin} s] "
          f"holds {np.mean([model.time(l, t)[0] <= m <= model.time(l, t)[2] for l, t, m in rows]) * 100:.0f} % "
          f"of them")
    fax = fax_runs()
    inside = [model.time(l, t)[0] <= m <= model.time(l, t)[2] for _, l, t, m in fax]
    print(f"out of sample, the fax mission's planned states in the shipped office ({len(fax)} over 8 seeds): "
          f"{np.mean(inside) * 100:.0f} % inside the interval")
    for state, l, t, m in fax[:12]:
        lo, nom, hi = model.time(l, t)
        print(f"  {state:14s} {l:5.1f} m {t:4.0f} deg: measured {m:5.1f} s, model {lo:5.1f} / {nom:5.1f} / {hi:5.1f} s")


if __name__ == "__main__":
    main()
