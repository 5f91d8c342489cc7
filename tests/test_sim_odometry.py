"""Dead reckoning degrades with distance travelled as the noise model says (statistics over many seeds)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from missionctl.deliberative.maps import map_from_dict
from missionctl.robots.sim.noise import Normals
from missionctl.robots.sim.odometry import Odometry, OdometryModel
from missionctl.robots.sim.world import World

MODEL = OdometryModel(distance_sigma=0.02, heading_sigma=math.radians(1.0), drift=0.0)
SEEDS = 400


def errors_after(metres: float, model: OdometryModel = MODEL, step: float = 0.05) -> np.ndarray:
    """(along-track, cross-track, heading) error of the belief after a straight run, one row per seed."""
    out = []
    for seed in range(SEEDS):
        odo = Odometry(model, (0.0, 0.0, 0.0), Normals(np.random.default_rng(seed), block=2 * int(metres / step)))
        for _ in range(int(round(metres / step))):
            odo.update(step, 0.0)
        out.append((odo.x - metres, odo.y, odo.theta))
    return np.array(out)


def test_errors_grow_with_distance_as_the_model_says():
    for metres in (5.0, 20.0):
        e = errors_after(metres)
        sd = e.std(axis=0)
        assert sd[0] == pytest.approx(MODEL.distance_sigma * math.sqrt(metres), rel=0.15)
        assert sd[2] == pytest.approx(MODEL.heading_sigma * math.sqrt(metres), rel=0.15)
        assert sd[1] == pytest.approx(MODEL.heading_sigma * math.sqrt(metres ** 3 / 3), rel=0.15)
        assert abs(e[:, 1].mean()) < 3 * sd[1] / math.sqrt(SEEDS)  # no bias without drift


def test_systematic_drift_bends_the_belief():
    drift = OdometryModel(distance_sigma=0.0, heading_sigma=0.0, drift=math.radians(0.5))
    e = errors_after(10.0, drift)
    assert e[:, 2] == pytest.approx(math.radians(0.5) * 10.0)
    assert e[:, 1] == pytest.approx(math.radians(0.5) * 10.0 ** 2 / 2, rel=0.02)


def test_odometry_error_becomes_real_error_in_the_world():
    floor = map_from_dict({"places": {"o": [0, 0]}})
    far = []
    for seed in range(20):
        world = World(floor, (0.0, 0.0, 0.0), seed=seed, odometry=MODEL)
        gaps = []
        for step in range(600):  # 30 m at 0.5 m/s
            world.step(0.1, 0.5, 0.0)
            if step in (99, 599):
                (x, y, _), (bx, by, _) = world.true_pose, world.odometry_pose
                gaps.append(math.hypot(x - bx, y - by))
        far.append(gaps)
    near_mean, far_mean = np.mean(far, axis=0)
    assert far_mean > 3 * near_mean  # 6x the distance, much more than 3x the error
