"""A trial on film: every camera frame (the camera's rate, 30 Hz by default) side by side, the
robot's wrist camera with the segmented pixels and the fitted brick drawn over it, and a
third-person view of the robot driving to the brick and picking it up, with the Petri net's
stage and the time. Written as it goes (an MJPG AVI, OpenCV), so no frame is kept in memory."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import cv2
import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.draw import _banner, draw_estimate
from brickfit.sim.camera import Frame, RgbdCamera, look_at
from brickfit.sim.scene import BrickScene

THIRD_PERSON_FOV = np.radians(60.0)  # horizontal field of view of the third-person camera


def third_person_pose(T_world_base: npt.NDArray[np.float64],
                      T_world_brick: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """T_world_camera of a fixed camera beside the robot's path: 3.4 m to the side of the
    midpoint between the robot's start and the brick, 1.0 m back, 2.3 m up, looking at the
    midpoint (the robot's whole approach and the grasp in view)."""
    base, brick = T_world_base[:3, 3], T_world_brick[:3, 3]
    d = brick[:2] - base[:2]
    d = d / max(np.linalg.norm(d), 1e-6)
    side = np.array([-d[1], d[0]])
    mid = (base[:2] + brick[:2]) / 2
    eye = np.array([*(mid + 3.4 * side - 1.0 * d), 2.3])
    return look_at(eye, [mid[0], mid[1], 0.3])


class TrialFilm:
    """Writes ``path``: each frame, the wrist camera's image (its size) beside the third-person
    view (rendered at the same height, 4:3, without sensor noise)."""

    def __init__(self, path: str | Path, scene: BrickScene, wrist: brickfit.CameraIntrinsics, brick: brickfit.Brick,
                 T_world_third: npt.NDArray[np.float64], fps: float, renderer: str = "auto") -> None:
        h = wrist.height
        w = int(round(h * 4 / 3)) // 2 * 2
        f = (w / 2) / np.tan(THIRD_PERSON_FOV / 2)
        self.third = RgbdCamera(brickfit.CameraIntrinsics(fx=f, fy=f, cx=(w - 1) / 2, cy=(h - 1) / 2, width=w, height=h),
                                noise=None, renderer=renderer)  # type: ignore[arg-type]
        self.scene, self.wrist, self.brick, self.T_world_third = scene, wrist, brick, T_world_third
        self.path = Path(path)
        self.writer = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (wrist.width + w, h))
        if not self.writer.isOpened():
            raise OSError(f"video: OpenCV could not open {self.path} for writing (MJPG AVI)")
        self.frames = 0

    def add(self, now: float, frame: Frame, mask: Optional[npt.NDArray[np.bool_]],
            T_camera_brick: Optional[npt.NDArray[np.float64]], stage: str, seed: int) -> None:
        left = draw_estimate(frame.rgb, self.wrist, self.brick, mask, T_camera_brick, None, None, ["wrist camera"])
        right = self.third.render(self.scene, self.T_world_third, stamp=now).rgb
        right = _banner(np.ascontiguousarray(right), [f"t = {now:5.2f} s   seed {seed}", f"stage: {stage}"])
        self.writer.write(cv2.cvtColor(np.hstack([left, right]), cv2.COLOR_RGB2BGR))
        self.frames += 1

    def close(self) -> None:
        self.writer.release()


ARM_CHAIN = ("arm_link1", "arm_link2", "arm_link3", "arm_link4", "arm_link5", "arm_link6", "magnet", "magnet_face")
BASE_SIZE = (0.80, 0.55, 0.20)  # m, the ATRV-like base's body (models/atrv_arm.urdf)


class TrialView:
    """One trial in a rerun view (brickfit.viewer), every frame: the wrist camera at its true
    pose with its image, depth and mask, the points the tracker fitted, the estimated brick
    (where the tracker put it relative to the camera) and the true one, the robot's base and
    arm, the centre error and the distance over time, the net's stage."""

    def __init__(self, view, robot, brick: brickfit.Brick, body: int, scene: BrickScene,
                 intrinsics: brickfit.CameraIntrinsics) -> None:
        self.view, self.robot, self.brick, self.body, self.scene, self.intr = view, robot, brick, body, scene, intrinsics

    def add(self, k: int, now: float, frame: Frame, mask: Optional[npt.NDArray[np.bool_]], strategy, stage: str,
            T_odom_camera: npt.NDArray[np.float64]) -> None:
        """One step; ``mask`` None: the strategy read no frame this step (nor points)."""
        v, est = self.view, strategy.estimator
        T_wc = frame.T_world_camera
        v.set_time(now, k)
        v.camera(self.intr, T_wc, frame.rgb, frame.depth, mask)
        if mask is not None:
            v.points(est.scene_points(), T_wc)
        else:  # the strategy read no frame: no mask or points of an earlier one over this image
            v.clear("world/camera/mask")
            v.clear("world/points")
        T_true = self.scene.T_world_brick(self.body)
        T_est = None if est.T_odom_brick is None else T_wc @ np.linalg.inv(T_odom_camera) @ est.T_odom_brick
        v.brick("estimate", self.brick, T_est, "estimate", colour=(0, 220, 0))
        v.brick("brick", self.brick, T_true, "truth", path="world/truth", colour=(60, 90, 255))
        v.box("world/robot/base", self.robot.T_world_base(), BASE_SIZE, (215, 190, 40))
        v.links([self.robot.T_world_link(n)[:3, 3] for n in ARM_CHAIN])
        v.scalar("error/centre_mm", None if T_est is None else 1e3 * brickfit.centre_error(T_est, T_true))
        v.scalar("distance_m", strategy.distance())
        v.stage(stage)
