"""The strategy's view of the brick: the tracker run on the robot's frames, the estimate in the
odometry frame, and whether it has converged."""

from __future__ import annotations

from collections import deque
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.geometry import planar_yaw
from brickfit.strategy.config import StrategyConfig
from brickfit.strategy.interface import CameraFrame


class BrickEstimator:
    """Tracks the brick (``kf`` mode) and keeps its last valid pose ``T_odom_brick``."""

    def __init__(self, camera: brickfit.CameraIntrinsics, brick: brickfit.Brick, config: StrategyConfig) -> None:
        self.cfg = config
        self.tracker = self.make_tracker(camera, brick)
        self.T_odom_brick: Optional[npt.NDArray[np.float64]] = None
        self.last_valid_t = -np.inf
        self.recent: deque[tuple[float, float, float]] = deque(maxlen=config.converged_window)
        self.running = True
        self.tracker_s: list[float] = []
        self.valid: list[bool] = []
        self.reinitialisations = 0

    def make_tracker(self, camera: brickfit.CameraIntrinsics, brick: brickfit.Brick) -> Any:
        """The tracker the estimator runs: the thesis's, in ``kf`` mode."""
        return brickfit.Tracker(camera, brick, mode="kf")

    def update(self, frame: Optional[CameraFrame], time: float) -> None:
        if frame is None or not self.running:
            return
        est = self.tracker.update(frame.rgb, frame.depth, frame.T_odom_camera, frame.stamp)
        self.tracker_s.append(est.times["total"])
        self.reinitialisations += int(est.reinitialized)
        self.valid.append(est.valid)
        if est.valid:
            self.T_odom_brick = frame.T_odom_camera @ est.pose
            self.last_valid_t = time
            self.recent.append((*self.T_odom_brick[:2, 3], self.yaw()))

    def restart(self) -> None:
        """Forgets the track (the brick may have moved): the next frame re-initialises. The
        last pose stays as the place to look."""
        self.tracker.reset()
        self.recent.clear()
        self.last_valid_t = -np.inf
        self.running = True

    def mask(self) -> Optional[npt.NDArray[np.bool_]]:
        """The last frame's segmentation mask (for the film and the view)."""
        return self.tracker.mask()

    def scene_points(self) -> npt.NDArray[np.float64]:
        """The points the last fit used (camera frame; for the view)."""
        return self.tracker.scene_points()

    def yaw(self) -> float:
        """The brick's yaw in the odometry frame: its long axis projected on the ground."""
        return planar_yaw(self.T_odom_brick)

    def seen_within(self, time: float, within: float) -> bool:
        return self.T_odom_brick is not None and time - self.last_valid_t <= within

    def lost(self, time: float) -> bool:
        return self.running and time - self.last_valid_t > self.cfg.lost_timeout

    def converged(self, time: float, loose: bool = False) -> bool:
        """The last ``converged_window`` estimates agree (std of centre and of yaw mod pi), the
        newest of them no older than ``fresh_estimate``."""
        if len(self.recent) < self.cfg.converged_window or not self.seen_within(time, self.cfg.fresh_estimate):
            return False
        a = np.array(self.recent)
        yaw = np.unwrap(2 * a[:, 2]) / 2  # the brick's yaw modulo pi
        k = self.cfg.loose_factor if loose else 1.0
        return bool(np.max(np.std(a[:, :2], axis=0)) < k * self.cfg.converged_position
                    and np.std(yaw) < k * self.cfg.converged_yaw)

    def grasp_point(self, height: float) -> tuple[npt.NDArray[np.float64], float]:
        """The plate's centre and the brick's yaw. "Up" is the world's (odometry z), not the
        fit's z axis: the section is square, so a fit rolled by 90 degrees would otherwise put
        the plate on a side face. The plate is on the face that points up as the brick lies."""
        T = self.T_odom_brick
        return T[:3, 3] + np.array([0.0, 0.0, height / 2]), self.yaw()
