"""The timeline's travel model, measured: how long a planned state takes against its planned path.

``check --timeline --map`` times a planned state from its planned path
(``compiler.timeline.TravelModel``): ``length / BASE_SPEED`` (the speed the
executive drives MoveToGoal at) plus a cost per degree the path turns, and an
interval around it. This script is where those numbers come from. It drives
GoTo missions between random places of generated offices (not the shipped
office, whose fax runs the model is then judged on), with the scenarios'
odometry noise, fits the turning cost by least squares, and prints how the
measured times sit against the model: the ratio measured / nominal, whose
extremes set the interval. Then it prints the same for the fax mission's
planned states in the shipped office, over several seeds, as the
out-of-sample check.
"""

from __future__ import annotations

import math
import random
import tempfile
from pathlib import Path

import numpy as np
import yaml

from missionctl.compiler.timeline import TravelModel
from missionctl.deliberative.generate import office_data
from missionctl.executive.executive import BASE_SPEED
from missionctl.executive.runner import prepare, simulate
from missionctl.resources import data_dir

MAPS = 8
RUNS_PER_MAP = 12
ODOMETRY = {"distance_sigma": 0.01, "heading_sigma_deg": 0.5, "drift_deg_per_m": 0.0}


def path_of(events, state: str | None = None) -> tuple[float, float, float]:
    """(length m, turning deg, heading after) of the first plan (of ``state``), from the robot's heading then."""
    plan = next(e for e in events if e.type == "plan" and (state is None or e.data["state"] == state))
    pose = [e for e in events if e.type == "sample" and e.t <= plan.t][-1].data["pose"]
    points = [plan.data["start"], *plan.data["waypoints"]]
    return TravelModel.geometry(points, pose[2])


def generated_runs(folder: Path) -> list[tuple[float, float, float]]:
    """(length, turning, measured time) of GoTo runs between random places of generated offices."""
    rng = random.Random(2026)
    rows = []
    for m in range(MAPS):
        data = office_data(rng.choice([6, 10, 14, 20, 30]), seed=100 + m)
        (folder / f"map{m}.yaml").write_text(yaml.safe_dump(data))
        places = list(data["places"])
        for k in range(RUNS_PER_MAP):
            a, b = rng.sample(places, 2)
            (folder / "go.cdl").write_text(f'import "standard.cdl";\nmission Go {{ start state Go: GoTo({b}); '
                                           f"terminal state There; Go -> There when AtGoal({b}); }}\n")
            (folder / "run.yaml").write_text(yaml.safe_dump({
                "name": "travel", "map": f"map{m}.yaml", "mission": "go.cdl", "seed": k, "tick": "0.1 s",
                "duration": "600 s", "clock": "09:00", "robot": {"start": a, "odometry": ODOMETRY},
                "localization": "none"}))
            events: list = []
            summary = simulate(prepare(str(folder / "run.yaml")), None, [events.append])
            if summary["outcome"] == "timeout":
                continue
            length, turning, _ = path_of(events)
            rows.append((length, turning, summary["sim_time"]))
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
    with tempfile.TemporaryDirectory() as tmp:
        rows = np.array(generated_runs(Path(tmp)))
    length, turning, measured = rows.T
    extra = measured - length / BASE_SPEED
    cost = float(np.linalg.lstsq(turning[:, None], extra, rcond=None)[0][0])
    model = TravelModel()
    nominal = length / BASE_SPEED + cost * turning
    ratio = measured / nominal
    print(f"{len(rows)} GoTo runs on {MAPS} generated offices: measured = length / {BASE_SPEED} m/s + "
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
