"""localization: map — the sonar ring against the floor plan keeps the belief on the truth, in the real simulator."""

from __future__ import annotations

import math

import pytest

from missionctl.app import prepare, simulate
from missionctl.deliberative.loaders import load_map
from missionctl.resources import data_dir
from missionctl.robots.localization import field_for, odometry_delta
from missionctl.robots.sim.odometry import OdometryModel
from missionctl.robots.sim.world import World


@pytest.fixture(scope="module")
def office():
    return load_map(data_dir("maps") / "office.yaml")


def drive_down_the_corridor(office, localization: str) -> World:
    """24 m east along the corridor, straight in truth, with encoders that drift half a degree per metre."""
    world = World(office, (1.0, 5.0, 0.0), seed=7, odometry=OdometryModel(drift=math.radians(0.5)),
                  localization=localization)
    for _ in range(690):
        world.step(0.1, 0.35, 0.0)
    return world


def error(world: World) -> float:
    return math.dist(world.true_pose[:2], world.odometry_pose[:2])


def test_drifting_odometry_is_metres_off_after_the_corridor_and_within_10_cm_with_the_map(office):
    assert error(drive_down_the_corridor(office, "none")) > 1.0
    tracked = drive_down_the_corridor(office, "map")
    assert error(tracked) < 0.1
    assert abs(math.remainder(tracked.odometry_pose[2] - tracked.true_pose[2], 2 * math.pi)) < math.radians(2)


def test_the_map_localizer_is_deterministic(office):
    assert drive_down_the_corridor(office, "map").odometry_pose == drive_down_the_corridor(office, "map").odometry_pose


@pytest.mark.parametrize("offset", [(0.4, 0.0), (0.3, -0.3), (-0.2, 0.4)])
def test_recover_localize_puts_a_belief_half_a_metre_off_back_within_10_cm(office, offset):
    world = World(office, (12.0, 5.0, 0.3), seed=3, localization="map")
    x, y, th = world.true_pose
    world.odometry.reset((x + offset[0], y + offset[1], th))
    world.localize()
    assert world.localizing
    for _ in range(100):
        if not world.localizing:
            break
        world.step(0.1, 0.0, 0.0)
    assert not world.localizing
    assert error(world) < 0.1


def test_operator_and_none_localization_ignore_the_map(office):
    for mode in ("none", "operator"):
        world = World(office, (1.0, 5.0, 0.0), seed=7, odometry=OdometryModel(drift=math.radians(0.5)),
                      localization=mode)
        for _ in range(200):
            world.step(0.1, 0.35, 0.0)
        assert world._map is None and error(world) > 0.05


def test_the_likelihood_field_measures_the_distance_to_the_corridor_wall(office):
    field = field_for(office)
    # the corridor's south wall face is at y = 4.075 below (2, 5), its north face at 5.925: 0.925 m either way
    assert float(field.distance(2.0, 5.0)) == pytest.approx(0.925, abs=field.cell)
    assert float(field.distance(2.0, 4.3)) == pytest.approx(0.225, abs=field.cell)
    assert float(field.distance(-50.0, 5.0)) == field.cap  # outside the map: unexplained


def test_odometry_delta_is_the_move_in_the_robots_own_frame():
    fwd, left, turn = odometry_delta((1.0, 1.0, math.pi / 2), (1.0, 2.0, math.pi / 2 + 0.1))
    assert (fwd, left, turn) == pytest.approx((1.0, 0.0, 0.1))


def test_a_fax_trial_lost_to_dead_reckoning_succeeds_with_map_localization():
    # a trial dead reckoning loses (about one in four are: docs/trials.md); seed 7 is the first of seeds 0-39
    # (scanning for it cost 6 s a suite): should the drift model change, this says so and another must be chosen
    seed = 7
    lost = simulate(prepare("fax_trials", overrides="localization=none"), seed)
    assert lost.outcome == "timeout" and lost.pose_error > 0.25
    found = simulate(prepare("fax_trials", overrides="localization=map"), seed)
    assert found.outcome in ("delivered", "returned_home")
    assert found.pose_error < 0.1
