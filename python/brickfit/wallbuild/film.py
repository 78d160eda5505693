"""A wall build on film (``brickfit wall --video``): every control step, the wrist camera (the
frame the strategy read, or a noise-free one when it read none) beside a third-person view of
the whole arena, piles and wall, with the stage and the brick being laid. An MJPG AVI written
as it goes (OpenCV), as brickfit.trials.film."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import cv2
import numpy as np

import brickfit
from brickfit.draw import _banner
from brickfit.sim.camera import Frame, RgbdCamera, look_at
from brickfit.sim.scene import BrickScene
from brickfit.trials.film import THIRD_PERSON_FOV


class BuildFilm:
    """Writes ``path``; ``frames`` counts what it wrote."""

    def __init__(self, path: str | Path, scene: BrickScene, wrist: brickfit.CameraIntrinsics, arena: Any,
                 fps: float, renderer: str = "auto") -> None:
        h = wrist.height
        w = int(round(h * 4 / 3)) // 2 * 2
        f = (w / 2) / np.tan(THIRD_PERSON_FOV / 2)
        self.third = RgbdCamera(brickfit.CameraIntrinsics(fx=f, fy=f, cx=(w - 1) / 2, cy=(h - 1) / 2, width=w, height=h),
                                noise=None, renderer=renderer)  # type: ignore[arg-type]
        self.plain = RgbdCamera(wrist, noise=None, renderer=renderer)  # type: ignore[arg-type]
        wall = arena.T_world_wall[:3, 3]
        mid = np.array([(wall[0] + 2.8) / 2, 0.0])  # between the wall and the piles
        self.T_world_third = look_at(np.array([mid[0], -6.5, 3.6]), [mid[0], 0.0, 0.2])
        self.scene, self.wrist = scene, wrist
        self.path = Path(path)
        self.writer = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (wrist.width + w, h))
        if not self.writer.isOpened():
            raise OSError(f"video: OpenCV could not open {self.path} for writing (MJPG AVI)")
        self.frames = 0

    def add(self, now: float, frame: Optional[Frame], robot: Any, stage: str, policy: Any) -> None:
        shown = frame if frame is not None else self.plain.render(self.scene, robot.T_world_camera(), stamp=now)
        left = _banner(np.ascontiguousarray(shown.rgb), ["wrist camera" + ("" if frame is not None else " (not read)")])
        right = self.third.render(self.scene, self.T_world_third, stamp=now).rgb
        job = policy.jobs[policy.job].label if 0 <= policy.job < len(policy.jobs) else ""
        right = _banner(np.ascontiguousarray(right), [f"t = {now:6.2f} s   brick {policy.job + 1}/{len(policy.jobs)}",
                                                      f"stage: {stage}", job])
        self.writer.write(cv2.cvtColor(np.hstack([left, right]), cv2.COLOR_RGB2BGR))
        self.frames += 1

    def close(self) -> None:
        self.writer.release()
