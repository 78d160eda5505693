"""A wall build in a rerun view (``brickfit wall --rerun-save FILE.rrd``, brickfit.viewer).

Every control step: the robot's base and arm, the wrist camera's pose, the Petri net's stage
(when it changes) and which of the pattern's bricks is being laid. At ``image_hz`` (5 Hz by default: a build is
minutes long, every frame's images would make the file gigabytes): the wrist camera's image and
depth when the strategy read a frame, and every brick of the arena at its true pose. Once, at
the start: the wall's base and its slots (the pattern's places, as thin boxes). The entities
(docs/wall.md): ``world/robot/base``, ``world/robot/arm``, ``world/camera`` (``/rgb``,
``/depth``), ``world/bricks/<body>_<colour>``, ``world/wall/slot_<k>``, ``net/stage``,
``plots/brick`` (the pattern's brick being laid, 1-based).
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

import brickfit
from brickfit.sim.camera import Frame
from brickfit.trials.film import ARM_CHAIN, BASE_SIZE
from brickfit.wallbuild.arena import Arena, slot_in_world

SLOT_RGB = (200, 200, 200)
BASE_RGB = (150, 60, 170)  # the purple plate


class BuildView:
    """Logs one build into ``view`` (a brickfit.viewer.RerunView)."""

    def __init__(self, view: Any, arena: Arena, intrinsics: brickfit.CameraIntrinsics, image_hz: float = 5.0) -> None:
        if not image_hz > 0.0:
            raise ValueError(f"image_hz: expected a positive rate in Hz, got {image_hz!r}")
        self.view, self.arena, self.intr, self.image_period = view, arena, intrinsics, 1.0 / image_hz
        self.bricks = {c: brickfit.Brick.mbzirc(c) for c in set(arena.colours.values())}
        self._next_image = 0.0
        self.images = 0  # images logged
        view.set_time(0.0, 0)
        for k, slot in enumerate(arena.slots):
            b = brickfit.Brick.mbzirc(slot.colour)
            view.box(f"world/wall/slot_{k}", slot_in_world(arena, slot), (b.length, b.width, 0.004), SLOT_RGB)

    def add(self, k: int, now: float, frame: Optional[Frame], robot: Any, stage: str, policy: Any) -> None:
        """One control step ``k`` at ``now`` s; ``frame``: what the strategy read (None: none)."""
        v = self.view
        v.set_time(now, k)
        v.box("world/robot/base", robot.T_world_base(), BASE_SIZE, (215, 190, 40))
        v.links([robot.T_world_link(n)[:3, 3] for n in ARM_CHAIN])
        v.stage(stage)
        v.scalar("brick", float(policy.job + 1))  # the pattern's brick being laid (1-based)
        if now + 1e-9 < self._next_image:
            return
        self._next_image = now + self.image_period
        if frame is not None:
            v.camera(self.intr, frame.T_world_camera, frame.rgb, frame.depth)
            self.images += 1
        scene = self.arena.scene
        for body, colour in self.arena.colours.items():
            v.brick(f"{body}_{colour}", self.bricks[colour], scene.T_world_brick(body), colour)
