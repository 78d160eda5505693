"""A rendered RGB-D camera: pybullet colour and depth, aligned, with Kinect-like noise."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Optional

import numpy as np
import numpy.typing as npt
import pybullet

from brickfit import _core
from brickfit.geometry import as_transform
from brickfit.sim.noise import KinectNoise
from brickfit.sim.scene import BrickScene, quiet_native_output

Renderer = Literal["auto", "egl", "tiny"]

# OpenCV's optical frame (x right, y down, z forward) to OpenGL's camera frame.
_T_GL_CV = np.diag([1.0, -1.0, -1.0, 1.0])


def look_at(eye: npt.ArrayLike, target: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """T_world_camera of an optical-frame camera at ``eye`` looking at ``target`` (world z up)."""
    eye = np.asarray(eye, dtype=np.float64)
    z = np.asarray(target, dtype=np.float64) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("target: expected a viewing direction that is not vertical")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye
    return T


@dataclass
class Frame:
    """One rendered frame with its ground truth."""

    rgb: npt.NDArray[np.uint8]        # (H, W, 3) RGB
    depth: npt.NDArray[np.float32]    # (H, W) metres, 0 = no data
    T_world_camera: npt.NDArray[np.float64]
    T_camera_brick: dict[int, npt.NDArray[np.float64]] = field(default_factory=dict)  # per body
    stamp: float = 0.0


class RgbdCamera:
    """Renders aligned RGB and depth of a :class:`BrickScene` from a camera pose.

    ``renderer``: ``"egl"`` (pybullet's EGL plugin; on the CPU through Mesa's llvmpipe; the
    scene must have loaded it, see :class:`BrickScene`), ``"tiny"`` (pybullet's software
    renderer), or ``"auto"``: EGL when the scene has it, else tiny.
    ``noise``: a :class:`KinectNoise`, or None for exact depth. Seeded.
    """

    def __init__(
        self,
        intrinsics: _core.CameraIntrinsics,
        noise: Optional[KinectNoise] = KinectNoise(),
        seed: int = 0,
        renderer: Renderer = "auto",
        near: float = 0.05,
        far: float = 20.0,
    ) -> None:
        if not isinstance(intrinsics, _core.CameraIntrinsics):
            raise TypeError(f"intrinsics: expected a brickfit.CameraIntrinsics, got {type(intrinsics).__name__}")
        if noise is not None and not isinstance(noise, KinectNoise):
            raise TypeError(f"noise: expected a KinectNoise or None, got {type(noise).__name__}")
        if renderer not in ("auto", "egl", "tiny"):
            raise ValueError(f"renderer: expected 'auto', 'egl' or 'tiny', got {renderer!r}")
        if not 0 < near < far < np.inf:
            raise ValueError(f"near, far: expected 0 < near < far, got {near}, {far}")
        self.intrinsics = intrinsics
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.renderer = renderer
        self.near, self.far = near, far
        self._projection = self._projection_matrix()

    def _projection_matrix(self) -> list[float]:
        k = self.intrinsics
        w, h, n, f = k.width, k.height, self.near, self.far
        # Pixel centres at integer OpenCV coordinates: the continuous image spans [-0.5, w-0.5].
        P = np.array([
            [2 * k.fx / w, 0.0, 1 - 2 * (k.cx + 0.5) / w, 0.0],
            [0.0, 2 * k.fy / h, 2 * (k.cy + 0.5) / h - 1, 0.0],
            [0.0, 0.0, -(f + n) / (f - n), -2 * f * n / (f - n)],
            [0.0, 0.0, -1.0, 0.0],
        ])
        return list(P.T.flatten())  # column-major

    def _renderer_flag(self, scene: BrickScene) -> int:
        if self.renderer == "tiny":
            return pybullet.ER_TINY_RENDERER
        if scene.egl:
            return pybullet.ER_BULLET_HARDWARE_OPENGL
        if self.renderer == "egl":
            raise RuntimeError("renderer 'egl': the scene has no EGL renderer (BrickScene(renderer='egl'))")
        return pybullet.ER_TINY_RENDERER

    def render(self, scene: BrickScene, T_world_camera: npt.ArrayLike, stamp: float = 0.0) -> Frame:
        if not isinstance(scene, BrickScene):
            raise TypeError(f"scene: expected a BrickScene, got {type(scene).__name__}")
        T_world_camera = as_transform(T_world_camera, "T_world_camera")
        if not isinstance(stamp, (int, float, np.floating, np.integer)) or not np.isfinite(stamp):
            raise ValueError(f"stamp: expected a finite time in seconds, got {stamp}")
        k = self.intrinsics
        view = _T_GL_CV @ np.linalg.inv(T_world_camera)
        renderer = self._renderer_flag(scene)
        with quiet_native_output(scene.quiet and renderer == pybullet.ER_BULLET_HARDWARE_OPENGL):
            _, _, rgba, zbuf, _ = pybullet.getCameraImage(
                k.width, k.height, viewMatrix=list(view.T.flatten()), projectionMatrix=self._projection,
                renderer=renderer, shadow=0, flags=pybullet.ER_NO_SEGMENTATION_MASK,
                physicsClientId=scene.client)
        rgb = np.ascontiguousarray(np.reshape(rgba, (k.height, k.width, 4))[:, :, :3], dtype=np.uint8)
        zbuf = np.reshape(zbuf, (k.height, k.width)).astype(np.float64)
        depth = self.far * self.near / (self.far - (self.far - self.near) * zbuf)
        depth[zbuf >= 1.0] = 0.0  # nothing hit
        if self.noise is not None:
            depth = self.noise.apply(depth.astype(np.float32), k.fx, k.fy, k.cx, k.cy, self.rng)
        T_camera_world = np.linalg.inv(T_world_camera)
        truth = {body: T_camera_world @ scene.T_world_brick(body) for body in scene.bricks}
        return Frame(rgb, depth.astype(np.float32), T_world_camera, truth, stamp)
