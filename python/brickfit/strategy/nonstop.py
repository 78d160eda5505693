"""The improved strategy of the thesis's future work (sec. 6.1, Fig. 18): the camera keeps the
brick centred, the grasp pose is computed at run time from the estimate, the base never stops
for it."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from brickfit.strategy.grasp import GraspPolicy
from brickfit.strategy.interface import Sensors


class NonstopPolicy(GraspPolicy):
    strategy = "nonstop"

    def _guards(self):
        guards = super()._guards()
        guards.update({
            "in_reach": lambda p: (p.distance() < p.cfg.standoff + p.cfg.in_reach_margin and p.on_axis()
                                   and p.estimator.converged(p.now, loose=True)),
            # Near the plate the wrist camera is closer than the sensor's range: the reach goes
            # on from the last estimate, and only a brick lost for long is searched for again.
            "lost_reaching": lambda p: p.estimator.lost(p.now) and p.in_stage_for() > p.cfg.lost_reaching,
        })
        return guards

    def _actions(self):
        actions = super()._actions()
        actions["in_reach"] = lambda p: p._start_reach()
        return actions

    def look_target(self, s: Sensors) -> npt.NDArray[np.float64]:
        """The brick's centre once estimated, else the ground where it should be."""
        T = self.estimator.T_odom_brick
        if T is None or not self.estimator.running:
            return np.append(self.goal_xy, self.cfg.look_height)
        return T[:3, 3]

    def grasp_target(self, s: Sensors) -> tuple[npt.NDArray[np.float64], float]:
        return self.estimator.grasp_point(self.brick.height)
