"""The base's perception checked against the truth on rendered views (tests/test_wall_build.py,
bench/wall_perception.py): the base laid at a seeded yaw, a camera 0.9 m up and 0.55 m out from
the near edge (where the placing stand-off puts the wrist camera) looking at the corner end and
then at a seeded slot, two frames each; the prior off by up to 10 cm and 3 degrees."""

from __future__ import annotations

from typing import Any

import numpy as np

from brickfit.geometry import planar_transform, planar_yaw
from brickfit.sim.camera import RgbdCamera, look_at
from brickfit.sim.scene import BrickScene
from brickfit.sim.wall import add_wall_base
from brickfit.strategy.interface import CameraFrame
from brickfit.strategy.wall_perception import WallEstimator
from brickfit.trials.scenario import scaled_intrinsics


def survey_from_standoff(seed: int, width: int = 640, height: int = 480, edge: str = "near") -> dict[str, Any]:
    """One seeded survey: whether it fitted, saw the end, and its error in the wall frame
    (``along_m``, ``across_m``, ``yaw_rad``), with the pixels each frame gave. ``edge="far"``:
    the survey with a blue brick held (WallPolicy): the slot's stretch of the far edge only,
    from 0.2 m higher, the end not looked for (its ``along_m`` is the prior's)."""
    rng = np.random.default_rng(seed)
    intr = scaled_intrinsics(width, height)
    with BrickScene() as scene:
        T_world_wall = planar_transform(-2.2, -2.0, 0.0, np.pi / 2 + rng.uniform(-0.05, 0.05))
        add_wall_base(scene, T_world_wall)
        camera = RgbdCamera(intr, seed=seed)
        x_slot = float(rng.uniform(0.3, 1.8)) if edge == "near" else float(rng.uniform(1.0, 3.0))
        prior_along = float(rng.uniform(-0.1, 0.1))
        prior = T_world_wall @ planar_transform(prior_along, rng.uniform(-0.1, 0.1), 0.0, rng.uniform(-0.05, 0.05))
        est = WallEstimator(intr, prior)
        est.start_survey()
        pixels = []
        far = edge == "far"
        for target_x in ((x_slot,) if far else (0.0, x_slot)):
            target = (T_world_wall @ [target_x, 0.4 if far else 0.0, 0.0, 1.0])[:3]
            T_world_camera = look_at((T_world_wall @ [x_slot, -0.55, 1.1 if far else 0.9, 1.0])[:3],
                                     target - [0.0, 0.0, 0.25])
            for _ in range(2):
                f = camera.render(scene, T_world_camera)
                pixels.append(est.observe(CameraFrame(f.rgb, f.depth, T_world_camera, 0.0)))
        ok = est.fit(end=None if far else 0.0, edge=edge)
        E = np.linalg.inv(T_world_wall) @ est.T_odom_wall
        return {"seed": seed, "fitted": bool(ok), "end_seen": est.last_fit.get("end_seen") is not None,
                "prior_along_m": prior_along,
                "along_m": float(E[0, 3]), "across_m": float(E[1, 3]), "yaw_rad": float(planar_yaw(E)),
                "slot_x_m": x_slot, "pixels": pixels}
