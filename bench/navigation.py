"""Navigation on maps nobody tuned for: GoTo between random places of generated offices.

Maps: generated offices (missionctl.deliberative.generate) with doors drawn
from 0.8 to 1.2 m, with and without pillars (2.2 m and 3 m corridors with
columns), with and without clutter (bins along the corridors, boxes in the
offices). Pairs: random (start place, goal place) of each map, seeded. For
each pair and each parameter set, one run of

    mission P2P { start state Go: GoTo(GOAL, ...); terminal state There; Go -> There when AtGoal(GOAL); }

in the simulator (exact odometry, sonar noise of the pair's seed), until it arrives
or 3 x its optimal time + 60 s pass. Figures per set:

- arrivals: the share of pairs where the robot reached the goal; "passable"
  pairs are those whose route the set's avoidance can pass: the planner routes
  them with the set's centre-measured safety margin as its growth, and every
  door on that route is wide enough that its two jambs push the robot back
  less than MoveToGoal pulls it on (reactive.schemas.jamb_push: MissionLab's
  defaults need doors of about 1.35 m, the standard GoTo 0.7 m);
- contacts per 100 m travelled (a bumper closing, however long);
- time ratio: time taken / (optimal path length / base speed 0.45 m/s),
  median over arrivals (1.0 is impossible: the robot accelerates and turns);
- heading change per metre: total |turn| of the true heading / distance, deg/m,
  median over arrivals (a taut path's own corners give ~ 10-30 deg/m here).

Baseline in the same run: the planner's path followed with no reactive layer
(MoveToGoal alone, no avoidance, no noise): what the body and the plan alone
cost, so the time ratio above it is what reacting costs.

With ``--patrol HOURS``: a night patrol end to end of a 2.2 m corridor with
pillars every 7 m (a generated 58 x 10 m office of 30 rooms), two ways: the
standard GoTo, and the issue's own assemblage (MoveToGoal 1.0 +
AvoidStaticObstacles(1.2 m, 0.3 m) 1.0 + Noise(5) 0.3), each with the
exception chain `no_progress(40 s, 0.3 m) -> recover localize, replan` and
`bumped -> replan`: legs patrolled, exceptions and contacts.

    python bench/navigation.py [--pairs 13] [--rooms 20] [--patrol 8 [--patrol-seed 5] [--corridor 2.2]] [--no-pairs]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from dataclasses import dataclass

import numpy as np

from missionctl.compiler import compile_source
from missionctl.deliberative.exception_manager import ExceptionManager, Passage
from missionctl.deliberative.generate import office
from missionctl.deliberative.planner import Planner, PlanningError, planner_for
from missionctl.events import EventStream
from missionctl.executive.executive import BASE_SPEED, Executive
from missionctl.reactive.schemas import jamb_push
from missionctl.report.summary import Summary
from missionctl.robots.sim.odometry import OdometryModel
from missionctl.robots.sim.robot import SimRobot
from missionctl.robots.sim.world import World

ROBOT_RADIUS = 0.23
#: navigation alone: the robot knows where it is (dead reckoning's drift is the trials' subject, docs/trials.md)
EXACT = OdometryModel(0.0, 0.0, 0.0)

#: (label, GoTo keyword arguments)
SETS = [
    ("plan follower (baseline)", "avoid_gain = 0, noise_gain = 0"),
    ("standard GoTo", ""),
    ("Stoytchev's demo values", "avoid_gain = 0.45, sphere = 0.68 m, safety_margin = 0.28 m"),
    ("MissionLab's defaults", "avoid_gain = 1.0, sphere = 1.5 m, safety_margin = 0.5 m"),
]

#: (label, generator arguments): doors 0.8-1.2 m, and one floor of wide doors like the MaRC building's 1.47 m
MAPS = [
    ("plain", dict(doors=(0.8, 1.2))),
    ("pillars 2.2 m", dict(doors=(0.8, 1.2), pillars=True, corridor=2.2)),
    ("clutter", dict(doors=(0.8, 1.2), clutter=1)),
    ("pillars 3 m + clutter", dict(doors=(0.8, 1.2), pillars=True, corridor=3.0, clutter=1)),
    ("wide doors 1.3-1.6 m", dict(doors=(1.3, 1.6))),
]


@dataclass
class Run:
    where: str
    arrived: bool
    passable: bool
    contacts: int
    travelled: float
    ratio: float
    turn_per_m: float


class Tracked(SimRobot):
    """A SimRobot that adds up the true distance and turning of its body, every tick."""

    def __init__(self, world: World, tick: float = 0.1) -> None:
        super().__init__(world, tick)
        self.travelled = self.turned = 0.0

    def advance(self) -> float:
        x0, y0, th0 = self.world.true_pose
        t = super().advance()
        x1, y1, th1 = self.world.true_pose
        self.travelled += math.hypot(x1 - x0, y1 - y0)
        self.turned += abs(math.remainder(th1 - th0, 2 * math.pi))
        return t


def mission(goal: tuple[float, float], kwargs: str) -> str:
    g = f"({goal[0]:.3f}, {goal[1]:.3f})"
    args = f"{g}, {kwargs}" if kwargs else g
    return f"""import "standard.cdl";
mission P2P {{
    start state Go: GoTo({args});
    terminal state There: Stop() {{ on enter {{ outcome arrived; }} }}
    Go -> There when AtGoal({g});
}}"""


def avoidance(kwargs: str) -> tuple[float, float, float, float] | None:
    """(move gain, avoid gain, sphere, safety margin) of a set's GoTo, read from the compiled behavior."""
    from missionctl.compiler.folding import const_value

    fsa = compile_source(mission((0.0, 0.0), kwargs))
    schemas = {s.name: s for s in fsa.state("Go").behavior.schemas}
    avoid = schemas["AvoidStaticObstacles"]
    sphere, margin = (const_value(e) for _, e in avoid.args)
    gain, move = const_value(avoid.weight), const_value(schemas["MoveToGoal"].weight)
    return None if not gain else (move, gain, sphere, margin)


def passable(fm, avoid: tuple[float, float, float, float] | None, a, b) -> bool:
    """Whether the set's avoidance can pass the route: room for its margin, and no door whose jambs hold it back."""
    if avoid is None:
        return True
    move, gain, sphere, margin = avoid
    planner = Planner(fm, ROBOT_RADIUS, max(margin, ROBOT_RADIUS + 0.1) - ROBOT_RADIUS)
    try:
        plan = planner.plan(a, b)
    except PlanningError:
        return False
    manager = ExceptionManager(planner)
    doors = {manager.door_of(Passage(q, *planner.passage(q))) for q, _ in plan.crossings} - {None}
    return all(jamb_push(math.dist(*fm.rooms[d].door), sphere, margin, gain) < move for d in doors)


def one(fm, start, goal, optimal: float, kwargs: str, seed: int,
        odometry: OdometryModel = EXACT) -> tuple[bool, int, float, float, float]:
    """One run of the P2P mission: (arrived, contacts, metres, time ratio, deg/m)."""
    fsa = compile_source(mission(goal, kwargs))
    robot = Tracked(World(fm, start, seed=seed, odometry=odometry))
    summary = Summary("bench", seed)
    places = {n: (p.x, p.y) for n, p in fm.places.items()}
    limit = 3 * optimal / BASE_SPEED + 60
    Executive(fsa, robot, EventStream([summary]), planner=planner_for(fm), places=places, seed=seed).run(limit)
    d = summary.result.as_json()
    return (d["outcome"] == "arrived", d["contacts"], robot.travelled, d["sim_time"] / (optimal / BASE_SPEED),
            math.degrees(robot.turned) / max(robot.travelled, 1e-9))


PATROL = """import "standard.cdl";
assemblage Sweep(planned goal) {
    MoveToGoal(goal) * 1.0;
    AvoidStaticObstacles(1.2 m, 0.3 m) * 1.0;
    Noise(5) * 0.3;
}
mission NightPatrol {
    start state East: BEHAVIOR(corridor_e);
    state West: BEHAVIOR(corridor_w);
    East -> West when AtGoal(corridor_e);
    West -> East when AtGoal(corridor_w);
    exception Lost when no_progress(40 s, 0.3 m) -> recover localize, replan;
    exception Blocked when bumped -> replan;
}"""


def patrol(hours: float, seed: int = 5, corridor: float = 2.2) -> None:
    fm = office(30, pillars=True, corridor=corridor, seed=seed)
    west = fm.places["corridor_w"]
    length = math.dist((west.x, west.y), (fm.places["corridor_e"].x, fm.places["corridor_e"].y))
    print(f"night patrol: {hours:g} h along a {length:.0f} m corridor {corridor:g} m wide with pillars every 7 m "
          f"(office seed {seed})")
    for label, behavior in (("standard GoTo", "GoTo"), ("the issue's assemblage", "Sweep")):
        summary = Summary("patrol", 1)
        robot = Tracked(World(fm, (west.x, west.y, 0.0), seed=1, odometry=EXACT))
        fsa = compile_source(PATROL.replace("BEHAVIOR", behavior))
        t0 = time.process_time()
        places = {n: (p.x, p.y) for n, p in fm.places.items()}
        Executive(fsa, robot, EventStream([summary]), planner=planner_for(fm), places=places, seed=1).run(hours * 3600)
        d = summary.result.as_json()
        print(f"  {label:24s} {len(d['transitions']):4d} legs ({len(d['transitions']) / hours:.1f} an hour), "
              f"{len(d['exceptions'])} exceptions, {d['contacts']} contacts, {robot.travelled / 1000:.1f} km "
              f"({time.process_time() - t0:.0f} s CPU)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pairs", type=int, default=13, help="start/goal pairs per map")
    ap.add_argument("--rooms", type=int, default=20)
    ap.add_argument("--failures", action="store_true", help="list the runs that did not arrive")
    ap.add_argument("--patrol", type=float, metavar="HOURS", help="also run the night patrol this long")
    ap.add_argument("--patrol-seed", type=int, default=5, help="the patrol office's seed (its doors)")
    ap.add_argument("--corridor", type=float, default=2.2, help="the patrol corridor's width (m)")
    ap.add_argument("--no-pairs", action="store_true", help="only the patrol")
    args = ap.parse_args()
    if args.patrol:
        patrol(args.patrol, args.patrol_seed, args.corridor)
    if args.no_pairs:
        return
    results: dict[str, list[Run]] = {label: [] for label, _ in SETS}
    avoids = {label: avoidance(kwargs) for label, kwargs in SETS}
    t0 = time.perf_counter()
    pairs = 0
    for k, (name, kw) in enumerate(MAPS):
        fm = office(args.rooms, seed=100 + k, **kw)
        planner = planner_for(fm)
        names = sorted(fm.places)
        rng = np.random.default_rng(k)
        chosen = 0
        while chosen < args.pairs:
            a, b = rng.choice(len(names), 2, replace=False)
            pa, pb = fm.places[names[a]], fm.places[names[b]]
            try:
                optimal = planner.plan((pa.x, pa.y), (pb.x, pb.y)).length
            except PlanningError:
                continue
            chosen += 1
            pairs += 1
            heading = float(rng.uniform(-math.pi, math.pi))
            for label, kwargs in SETS:
                ok = passable(fm, avoids[label], (pa.x, pa.y), (pb.x, pb.y))
                arrived, contacts, travelled, ratio, turn = one(fm, (pa.x, pa.y, heading), (pb.x, pb.y),
                                                                optimal, kwargs, seed=1000 * k + chosen)
                where = f"{name}: {names[a]} -> {names[b]} (seed {1000 * k + chosen})"
                results[label].append(Run(where, arrived, ok, contacts, travelled, ratio, turn))
    wall = time.perf_counter() - t0
    print(f"navigation: {pairs} start/goal pairs on {len(MAPS)} generated offices of {args.rooms} rooms "
          f"({', '.join(name for name, _ in MAPS)}), {wall:.0f} s")
    print(f"{'set':28s} {'arrived':>9s} {'passable':>14s} {'contacts/100 m':>15s} {'time ratio':>11s} "
          f"{'deg/m':>7s}")
    for label, runs in results.items():
        ok = [r for r in runs if r.arrived]
        pas = [r for r in runs if r.passable]
        metres = sum(r.travelled for r in runs)
        contacts = 100 * sum(r.contacts for r in runs) / max(metres, 1e-9)
        ratio = statistics.median(r.ratio for r in ok) if ok else math.nan
        turn = statistics.median(r.turn_per_m for r in ok) if ok else math.nan
        print(f"{label:28s} {len(ok):3d}/{len(runs):<3d}   {sum(r.arrived for r in pas):3d}/{len(pas):<3d} of "
              f"those {contacts:11.2f} {ratio:11.2f} {turn:7.1f}")
    if args.failures:
        for label, runs in results.items():
            for r in runs:
                if (r.passable and not r.arrived) or r.contacts:
                    print(f"  {label}: {r.where}: {'arrived' if r.arrived else 'did not arrive'}, "
                          f"{r.contacts} contacts")


if __name__ == "__main__":
    main()
