"""The thesis's strategy (sec. 4, Fig. 11): approach while estimating, stop until the estimate
converges, then stop estimating and reach with a pre-set arm configuration."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from brickfit.geometry import planar_yaw
from brickfit.strategy.grasp import GraspPolicy
from brickfit.strategy.interface import Sensors


class PaperPolicy(GraspPolicy):
    strategy = "paper"

    def _guards(self):
        c = self.cfg
        guards = super()._guards()
        guards.update({
            "close": lambda p: p.distance() < c.stop_distance,
            "converged": lambda p: p.in_stage_for() >= c.settle_min and p.estimator.converged(p.now),
            "lost_settling": lambda p: p.estimator.lost(p.now),
        })
        return guards

    def _actions(self):
        actions = super()._actions()
        actions["converged"] = lambda p: p._stop_estimating()
        return actions

    def _stop_estimating(self) -> None:
        self.estimator.running = False  # the thesis stops estimating before it reaches
        self._start_reach()

    def look_target(self, s: Sensors) -> npt.NDArray[np.float64]:
        """A fixed look posture: a point ahead of the base on the ground, pitched down."""
        Tb = s.T_odom_base
        target = Tb[:3, :3] @ np.array([self.cfg.look_ahead, 0.0, 0.0]) + Tb[:3, 3]
        target[2] = self.cfg.look_height
        return target

    def grasp_target(self, s: Sensors) -> tuple[npt.NDArray[np.float64], float]:
        """The pre-set arm configuration: the plate assumed straight ahead at the stand-off,
        along the base's heading (the estimate only chose where the base stops)."""
        Tb = s.T_odom_base
        ahead = Tb[:3, :3] @ np.array([self.cfg.standoff, 0.0, 0.0]) + Tb[:3, 3]
        return np.array([ahead[0], ahead[1], self.brick.height]), planar_yaw(Tb)
