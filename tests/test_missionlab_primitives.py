"""The primitives MissionLab's agents needed: object perception, moved distance, SetPose, the drive settings.

Object perception is the simulator's camera over the map's objects (an overlay
OBJECT and its colour); MoveToObject, AvoidObjects and MoveToFreeSpace are
motor schemas after MissionLab's MOVE_TO (an object's closest point),
AVOID_OBJECTS and MOVE_TO_FREE_SPACE; moved_distance is MOVED_DISTANCE's
measure; SetPose is SETXYTHETA; the drive is MissionLab's DRIVE actuator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from missionctl.app import prepare, simulate
from missionctl.cli import main
from missionctl.deliberative.loaders import load_map
from missionctl.executive import drive
from missionctl.executive.executive import Context
from missionctl.executive.monitor import ProcessMonitor
from missionctl.reactive.schemas import (
    AVOID_INFINITY,
    Obstacle,
    SeenObject,
    avoid_objects,
    move_to_free_space,
    move_to_object,
)
from missionctl.report.record import as_record
from missionctl.robots.base import Percepts, Sighting
from missionctl.robots.sim.camera import CAMERA_RANGE
from missionctl.robots.sim.world import World

ROOT = Path(__file__).resolve().parent.parent
LAB = ROOT / "tests" / "data" / "missionlab" / "lab.ovl"  # a Purple OBJECT (0.6 m across) at (9, 6), in the Store


@dataclass
class S:
    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    obstacles: list = field(default_factory=list)
    objects: list = field(default_factory=list)


def point(dx: float, dy: float) -> Obstacle:
    return Obstacle(dx, dy, math.hypot(dx, dy))


# ------------------------------------------------------------------------------ the camera
def test_the_camera_sees_an_object_in_sight_by_its_nearest_point_and_not_through_walls() -> None:
    lab = load_map(LAB)
    (purple,) = lab.objects
    assert purple.cls == "Purple"
    in_store = World(lab, (6.0, 6.5, 0.0), noise=False)
    (seen,) = in_store.objects_in_sight()
    assert seen.cls == "Purple"
    assert seen.distance == pytest.approx(math.dist((6.0, 6.5), (9.0, 6.0)) - 0.3, abs=0.02)  # to its rim
    # robot frame, a little to the right (the OBJECT's circle is a 9-sided polygon: its nearest point is an edge's)
    assert seen.bearing == pytest.approx(math.atan2(-0.5, 3.0), abs=0.05)
    facing_north = World(lab, (6.0, 6.5, math.pi / 2), noise=False)
    assert facing_north.objects_in_sight()[0].bearing == pytest.approx(seen.bearing - math.pi / 2, abs=1e-9)
    assert World(lab, (2.5, 2.0, 0.0), noise=False).objects_in_sight() == ()  # the West Lab: walls between


def test_the_camera_sees_as_far_as_its_range(tmp_path: Path) -> None:
    ovl = tmp_path / "field.ovl"
    ovl.write_text(f"MISSION-AREA 30 10\nCONTROL MEASURES:\nPP a 1 5\nOBJECT {1 + CAMERA_RANGE + 0.2} 5 0.6 FIXED Red\n"
                   f"OBJECT 4 6 0.4 FIXED Blue\nOBJECT 3 5 0.4 FIXED Green\nOBJECT 5 3 0.4 FIXED Green\n")
    field_map = load_map(ovl)
    seen = World(field_map, (1.0, 5.0, 0.0), noise=False).objects_in_sight()
    assert [s.cls for s in seen] == ["Green", "Blue", "Green"]  # nearest first; Red is behind the Green at (3, 5)
    seen = World(field_map, (1.0, 5.4, 0.0), noise=False).objects_in_sight()  # past that Green's edge
    assert [s.cls for s in seen][-1] == "Red" and seen[-1].distance < CAMERA_RANGE  # its rim 4.9 m away
    assert "Red" not in [s.cls for s in World(field_map, (0.5, 5.4, 0.0), noise=False).objects_in_sight()]  # 5.4 m


# ------------------------------------------------------------------------ object percepts
def context(theta: float = 0.0, objects: tuple[Sighting, ...] = ()) -> Context:
    c = Context({}, None, ProcessMonitor())
    c.update(Percepts(t=0.0, clock=0.0, pose=(1.0, 2.0, theta), objects=objects), 0.23, ())
    return c


def test_object_percepts_count_and_measure_the_objects_of_a_class_in_sight() -> None:
    c = context(math.pi / 2, (Sighting("Red", 2.0, 0.0), Sighting("Red", 1.5, math.pi / 2), Sighting("Blue", 3.0, 0)))
    assert c.detected("Red") and c.detected("Blue") and not c.detected("Green")
    assert c.object_count("Red") == 2 and c.object_count("Green") == 0
    assert c.object_distance("Red") == 1.5 and c.object_distance("Green") == math.inf
    # placed along the believed axes: facing north, "straight ahead" is +y, "left" is -x
    red_ahead, red_left = (o for o in c.objects if o.cls == "Red")
    assert (red_ahead.dx, red_ahead.dy) == pytest.approx((0.0, 2.0), abs=1e-9)
    assert (red_left.dx, red_left.dy) == pytest.approx((-1.5, 0.0), abs=1e-9)


def test_move_to_object_heads_for_the_nearest_of_its_class_and_nothing_without_one() -> None:
    s = S(objects=[SeenObject("Red", 3.0, 4.0, 5.0), SeenObject("Red", 0.0, -2.0, 2.0), SeenObject("Blue", 1, 0, 1)])
    assert move_to_object(s, "Red") == pytest.approx((0.0, -1.0))
    assert move_to_object(s, "Green") == (0.0, 0.0)


def test_avoid_objects_is_avoid_static_obstacles_over_the_objects_of_its_class() -> None:
    s = S(objects=[SeenObject("Red", 0.8, 0.0, 0.8), SeenObject("Red", 0.0, 0.2, 0.2),
                   SeenObject("Blue", -0.5, 0, 0.5)])
    vx, vy = avoid_objects(s, "Red", 1.0, 0.5)
    assert vx == pytest.approx(-(1.0 - (0.8 - 0.5)) / 1.0)  # falling off over the sphere
    assert vy == pytest.approx(-AVOID_INFINITY)  # inside the margin
    assert avoid_objects(s, "Green", 1.0, 0.5) == (0.0, 0.0)


# ------------------------------------------------------------------------- MoveToFreeSpace
def test_move_to_free_space_goes_ahead_when_clear_and_turns_to_the_nearest_open_sector() -> None:
    assert move_to_free_space(S(theta=0.3), 2.0) == pytest.approx((math.cos(0.3), math.sin(0.3)))
    ahead = S(obstacles=[point(1.0, 0.0)])
    assert move_to_free_space(ahead, 2.0) == pytest.approx((5 / 6 * math.cos(math.radians(30)),
                                                            5 / 6 * math.sin(math.radians(30))))  # left first
    left_too = S(obstacles=[point(1.0, 0.0), point(1.0, 0.6)])
    x, y = move_to_free_space(left_too, 2.0)
    assert math.degrees(math.atan2(y, x)) == pytest.approx(-30) and math.hypot(x, y) == pytest.approx(5 / 6)
    assert move_to_free_space(S(obstacles=[point(3.0, 0.0)]), 2.0) == pytest.approx((1.0, 0.0))  # beyond horizon
    boxed = S(obstacles=[point(math.cos(math.radians(a)), math.sin(math.radians(a))) for a in range(0, 360, 30)])
    assert move_to_free_space(boxed, 2.0) == (0.0, 0.0)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)).filter(lambda p: math.hypot(*p) > 1e-3), max_size=20),
       st.floats(-math.pi, math.pi), st.floats(0.5, 3.0))
def test_move_to_free_space_never_heads_into_a_closed_sector(points, theta, horizon) -> None:
    s = S(theta=theta, obstacles=[point(*p) for p in points])
    x, y = move_to_free_space(s, horizon)
    if (x, y) == (0.0, 0.0):
        return
    assert math.hypot(x, y) <= 1.0 + 1e-9
    chosen = math.atan2(y, x)
    for px, py in points:
        if math.hypot(px, py) < horizon:
            apart = abs(math.remainder(math.atan2(py, px) - chosen, 2 * math.pi))
            assert apart >= math.radians(15) - 1e-6  # no sensed point within the chosen 30 deg sector


# ---------------------------------------------------------------------------- moved distance
def test_moved_distance_is_missionlabs_sum_of_steps_per_axis_since_the_state_began() -> None:
    c = Context({}, None, ProcessMonitor())
    path = [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)]  # a 1 m square: 4 m walked, back where it started
    for t, (x, y) in enumerate(path):
        c.update(Percepts(t=t, clock=t, pose=(x, y, 0.0)), 0.23, ())
    assert c.moved_distance == pytest.approx(math.hypot(2, 2))  # MOVED_DISTANCE: sqrt((sum|dx|)^2 + (sum|dy|)^2)
    c.state_entered()
    assert c.moved_distance == 0.0
    c.update(Percepts(t=5, clock=5, pose=(3, 4, 0.0)), 0.23, ())
    assert c.moved_distance == pytest.approx(5.0)  # a straight run: its length
    c.belief_jumped()  # SetPose: the belief jumps, the robot does not move
    c.update(Percepts(t=6, clock=6, pose=(15, 12, 0.0)), 0.23, ())
    c.update(Percepts(t=7, clock=7, pose=(15, 13, 0.0), localizing=True), 0.23, ())  # an operator's correction
    c.update(Percepts(t=8, clock=8, pose=(20, 20, 0.0)), 0.23, ())
    assert c.moved_distance == pytest.approx(5.0)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=2, max_size=30))
def test_moved_distance_lies_between_the_displacement_and_the_path_length(path) -> None:
    c = Context({}, None, ProcessMonitor())
    for t, (x, y) in enumerate(path):
        c.update(Percepts(t=t, clock=t, pose=(x, y, 0.0)), 0.23, ())
    walked = sum(math.dist(a, b) for a, b in zip(path, path[1:]))
    assert math.dist(path[0], path[-1]) - 1e-9 <= c.moved_distance <= walked + 1e-9


# ------------------------------------------------------------------------------- the drive
def test_the_drive_scales_by_the_base_speed_and_clips_to_the_top_or_cautious_speed() -> None:
    s = drive.speeds(1.0, 0.2, 0.05, robot_top=0.5)
    assert drive.velocity((0.1, 0.0), s, inside_margin=False) == pytest.approx((0.1, 0.0))  # 0.1 m/s: under the top
    assert drive.velocity((3.0, 4.0), s, inside_margin=False) == pytest.approx((0.12, 0.16))  # clipped to 0.2
    assert drive.velocity((3.0, 4.0), s, inside_margin=True) == pytest.approx((0.03, 0.04))  # cautious: 0.05
    plain = drive.speeds(1.0, 0.2, None, robot_top=0.5)
    assert drive.velocity((3.0, 4.0), plain, inside_margin=True) == pytest.approx((0.12, 0.16))  # not cautious
    assert drive.speeds(1.0, 2.0, 3.0, robot_top=0.5) == drive.Speeds(1.0, 0.5, 0.5)  # the robot's own limit


@settings(max_examples=300, deadline=None)
@given(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4), st.floats(0, 5), st.floats(0, 5),
       st.one_of(st.none(), st.floats(0, 5)), st.booleans())
def test_the_drive_never_exceeds_the_robot_and_keeps_the_vectors_direction(vx, vy, base, top, cautious, inside) -> None:
    s = drive.speeds(base, top, cautious, robot_top=0.5)
    ox, oy = drive.velocity((vx, vy), s, inside)
    assert math.hypot(ox, oy) <= 0.5 + 1e-9
    assert abs(ox * vy - oy * vx) <= 1e-6 * max(1.0, abs(vx) + abs(vy))  # parallel
    assert ox * vx + oy * vy >= -1e-9  # and the same way


SIM_ROOM = ROOT / "tests" / "data" / "sim_room.yaml"


def drive_run(tmp_path: Path, settings_text: str, behavior: str = "MoveToGoal(east)", seconds: int = 40,
              start: str = "home", extra: str = "") -> tuple[dict, list[dict]]:
    """A one-state mission in the 10 x 4 m room: its summary and samples."""
    (tmp_path / "m.cdl").write_text(f"""{extra}
motivation hurry = 0.0;
process Hurry every 10 s {{ hurry += 0.5; }}
mission Drive {{
    {settings_text}
    start state Go: {behavior};
}}
""")
    (tmp_path / "s.yaml").write_text(f"name: drive\nmap: {SIM_ROOM}\nmission: m.cdl\nseed: 2\n"
                                     f"duration: {seconds} s\nrobot: {{start: {start}}}\n")
    events: list[dict] = []
    summary = simulate(prepare(str(tmp_path / "s.yaml")), listeners=[lambda e: events.append(as_record(e))])
    return summary, [e for e in events if e["type"] == "sample"]


def top_speed(rows: list[dict], since: float = 0.0, until: float = math.inf) -> float:
    poses = [(r["t"], r["pose"]) for r in rows if since <= r["t"] <= until]
    return max(math.dist(a[:2], b[:2]) / (tb - ta) for (ta, a), (tb, b) in zip(poses, poses[1:]) if tb > ta)


def test_a_missions_drive_settings_set_how_fast_its_robot_goes(tmp_path: Path) -> None:
    _, default = drive_run(tmp_path, "")
    assert 0.4 < top_speed(default) <= 0.45 + 0.01  # a lone MoveToGoal: the default base speed
    _, slow = drive_run(tmp_path, "max_speed = 0.2 m/s;")
    assert 0.18 < top_speed(slow) <= 0.2 + 0.01
    _, fast = drive_run(tmp_path, "base_speed = 1 m/s;")  # MissionLab's demos: base_vel 1, clipped to the top
    assert top_speed(fast) > 0.48
    # re-evaluated every tick, as weights are: faster as hurry grows (0 to 10 s: 0.1 m/s, then 0.25 m/s)
    _, hurried = drive_run(tmp_path, "max_speed = 0.1 m/s + 0.3 m/s * hurry;", behavior="MoveToGoal(east_far)")
    assert top_speed(hurried, 3, 9) <= 0.1 + 0.01 and top_speed(hurried, 13, 19) > 0.2


def test_beyond_the_nomads_top_speed_is_a_warning_and_the_robot_keeps_to_it(tmp_path: Path) -> None:
    (tmp_path / "m.cdl").write_text("mission M {\n    max_speed = 1 m/s;\n    start state Go: MoveToGoal(east);\n}\n")
    r = CliRunner().invoke(main, ["check", str(tmp_path / "m.cdl")])
    assert r.exit_code == 0 and "2:17: warning: 'max_speed' 1 m/s is beyond the Nomad 200's 0.5 m/s" in r.output
    _, rows = drive_run(tmp_path, "max_speed = 1 m/s; base_speed = 2 m/s;")
    assert top_speed(rows) <= 0.5 + 0.01


def test_cautious_speed_holds_the_robot_back_only_inside_a_safety_margin(tmp_path: Path) -> None:
    # from west (2, 1), 0.9 m above the room's south wall: a 1.0 m margin starts inside, pushes it north
    behavior = "Cautious"
    extra = "assemblage Cautious { MoveToGoal(east_far) * 1.0; AvoidStaticObstacles(0.5 m, 1.0 m) * 0.01; }"
    _, plain = drive_run(tmp_path, "", behavior, 20, "west", extra)
    _, cautious = drive_run(tmp_path, "cautious_speed = 0.05 m/s;", behavior, 20, "west", extra)
    assert top_speed(plain, 0, 2) > 2 * 0.05  # turning away from the wall, but faster than cautious
    assert top_speed(cautious, 0, 2) <= 0.05 + 0.005  # inside the margin: cautious
    assert top_speed(cautious, 6, 10) > 0.3  # out of it: the top speed again (until the margin meets the door)


# ---------------------------------------------------------------------------------- SetPose
def test_set_pose_tells_the_robot_where_it_is_and_it_then_drives_by_that_belief(tmp_path: Path) -> None:
    """MissionLab's Localize (SETXYTHETA): the belief is set, the body stays; motion follows the new frame."""
    (tmp_path / "m.cdl").write_text("""import "missionlab.cdl";
mission Told {
    start state Tell: Localize(New_Location = (15 m, 12 m), New_Heading = 180 deg);
    state Go: MoveToGoal((14 m, 12 m));
    terminal state There;
    Tell -> Go when Wait(Delay = 1 s);
    Go -> There when AtGoal(Goal_Location = (14 m, 12 m), Goal_Tolerance = 0.1 m);
}
""")
    (tmp_path / "s.yaml").write_text(f"name: told\nmap: {SIM_ROOM}\nmission: m.cdl\nseed: 2\nduration: 60 s\n"
                                     "robot: {start: home}\n")
    events: list[dict] = []
    summary = simulate(prepare(str(tmp_path / "s.yaml")), listeners=[lambda e: events.append(as_record(e))])
    told = [e for e in events if e["type"] == "localized"]
    assert told == [{"t": 0.0, "type": "localized", "state": "Tell", "belief": [15.0, 12.0, round(math.pi, 4)],
                     "by": "SetPose"}]
    first = next(e for e in events if e["type"] == "sample" and e["t"] == 1.0)
    assert first["belief"][:2] == pytest.approx([15.0, 12.0], abs=1e-3) and first["pose"][:2] == [1.0, 2.0]
    assert summary.outcome == "There"
    end = [e for e in events if e["type"] == "sample"][-1]
    # 1 m along the believed -x, which (facing "180 deg" while truly facing 0) is the true +x: (1, 2) -> (2, 2)
    assert end["belief"][:2] == pytest.approx([14.0, 12.0], abs=0.1)
    assert end["pose"][:2] == pytest.approx([2.0, 2.0], abs=0.15)
