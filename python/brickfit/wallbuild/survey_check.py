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


def sight_from_approach(seed: int, width: int = 640, height: int = 480, end: bool = False,
                        into: float = 0.5) -> dict[str, Any]:
    """One seeded sight (WallPolicy's look from the approach point, 1.6 m out from the slot:
    the wrist camera 0.83 m out from the near edge and 0.92 m up, the cycle's defaults) at the
    slot's stretch of the near edge, the prior off as a trip's odometry leaves it, about the
    slot (up to 0.4 m along, 0.2 m across and 8 degrees), the robot where the prior has the
    approach point: whether it fitted and the prior's and the estimate's errors at the slot
    (``along_m``, ``across_m``, ``yaw_rad``; the position along is kept: ``prior_along_m``).
    ``end``: the look ``into`` the segment from its nearer end instead (where the prior has
    it) and the fit's position along from the end (``end_seen``)."""
    rng = np.random.default_rng([seed, 19])
    intr = scaled_intrinsics(width, height)
    with BrickScene() as scene:
        T_world_wall = planar_transform(-2.2, -2.0, 0.0, np.pi / 2 + rng.uniform(-0.05, 0.05))
        add_wall_base(scene, T_world_wall)
        camera = RgbdCamera(intr, seed=seed)
        x_slot = float(rng.uniform(0.3, 3.7))
        at_slot = planar_transform(x_slot, 0.0, 0.0, 0.0)
        error = planar_transform(rng.uniform(-0.4, 0.4), rng.uniform(-0.2, 0.2), 0.0, rng.uniform(-0.14, 0.14))
        prior = T_world_wall @ at_slot @ error @ np.linalg.inv(at_slot)
        est = WallEstimator(intr, prior)
        est.start_survey()
        x_end = (0.0 if x_slot < 2.0 else 4.0) if end else None
        target = (prior @ [x_slot if x_end is None else abs(x_end - into), 0.0, 0.0, 1.0])[:3]
        eye = (prior @ [x_slot, -0.83, 0.92, 1.0])[:3]
        if x_end is not None:  # the eye out from the shoulder towards the target
            shoulder = (prior @ [x_slot, -1.18, 0.57, 1.0])[:3]
            d = (target - shoulder)[:2] / np.linalg.norm((target - shoulder)[:2])
            eye = shoulder + np.array([0.35 * d[0], 0.35 * d[1], 0.35])
        T_world_camera = look_at(eye, target - [0.0, 0.0, 0.25])
        pixels = []
        for _ in range(2):
            f = camera.render(scene, T_world_camera)
            pixels.append(est.observe(CameraFrame(f.rgb, f.depth, T_world_camera, 0.0)))
        ok = est.fit(end=x_end, edge="near")
        T_world_slot = T_world_wall @ at_slot
        E0 = np.linalg.inv(T_world_slot) @ prior @ at_slot
        E = np.linalg.inv(T_world_slot) @ est.T_odom_wall @ at_slot
        return {"seed": seed, "fitted": bool(ok), "slot_x_m": x_slot, "pixels": pixels, "fit": dict(est.last_fit),
                "end_seen": est.last_fit.get("end_seen") is not None,
                "prior_along_m": float(E0[0, 3]), "prior_across_m": float(E0[1, 3]), "prior_yaw_rad": float(planar_yaw(E0)),
                "along_m": float(E[0, 3]), "across_m": float(E[1, 3]), "yaw_rad": float(planar_yaw(E))}
