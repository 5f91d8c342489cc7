"""Dead reckoning: the believed pose, integrated from encoder readings that are slightly wrong.

The noise model (docs/simulator.md has the derivation and the sources): for a
move of true length ds and true turn dth, the encoders report

    ds'  = ds  + N(0, distance_sigma^2 * |ds|)
    dth' = dth + N(0, heading_sigma^2 * |ds|) + drift * ds

so both errors are random walks in the distance travelled: after L metres in
a straight line the along-track error has standard deviation
distance_sigma * sqrt(L), the heading error heading_sigma * sqrt(L) (plus a
systematic drift * L), and the cross-track error heading_sigma *
sqrt(L^3 / 3) (plus drift * L^2 / 2). Dead reckoning therefore degrades with
distance, faster than linearly across the track, as it did on the paper's
Nomad 200. Turning on the spot adds no error: the model is per metre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from missionctl.robots.sim.noise import Normals


@dataclass(frozen=True)
class OdometryModel:
    """Encoder error per metre travelled (the scenario's ``robot.odometry``)."""

    distance_sigma: float = 0.01  # m per sqrt(m): 1 cm after 1 m, 10 cm after 100 m
    heading_sigma: float = math.radians(0.5)  # rad per sqrt(m) (``heading_sigma_deg`` in files)
    drift: float = 0.0  # rad per m, counter-clockwise positive (``drift_deg_per_m`` in files)


class Odometry:
    """The believed pose: starts where the robot is told it starts, then integrates noisy encoders."""

    def __init__(self, model: OdometryModel, pose: tuple[float, float, float], normals: Normals | None):
        self.model = model
        self._normals = normals
        self.x, self.y, self.theta = pose

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.theta)

    def reset(self, pose: tuple[float, float, float]) -> None:
        """Replace the belief (a localization)."""
        self.x, self.y, self.theta = pose

    def update(self, ds: float, dth: float) -> None:
        """Integrate one move of true length ``ds`` and true turn ``dth`` as the encoders report it."""
        m = self.model
        if ds != 0.0:
            scale = math.sqrt(abs(ds))
            if self._normals is not None:
                ds += m.distance_sigma * scale * self._normals.scalar()
                dth += m.heading_sigma * scale * self._normals.scalar()
            dth += m.drift * ds
        heading = self.theta + 0.5 * dth
        self.x += ds * math.cos(heading)
        self.y += ds * math.sin(heading)
        self.theta = math.remainder(self.theta + dth, 2.0 * math.pi)
