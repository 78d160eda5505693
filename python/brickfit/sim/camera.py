"""A rendered RGB-D camera: pybullet colour and depth, aligned, with Kinect-like noise."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Literal, Optional

import cv2
import numpy as np
import numpy.typing as npt
import pybullet

from brickfit import _core
from brickfit.geometry import as_transform, require_number, transform_points
from brickfit.sim import egl
from brickfit.sim.noise import KinectNoise
from brickfit.sim.scene import BrickScene, quiet_native_output, require_renderer

Renderer = Literal["auto", "egl", "tiny"]

# OpenCV's optical frame (x right, y down, z forward) to OpenGL's camera frame.
_T_GL_CV = np.diag([1.0, -1.0, -1.0, 1.0])


# What a camera adds to the rendered images: (rgb, depth, the bricks' pixels, rng) -> (rgb, depth),
# e.g. brickfit.sim.faults.painted_foam().
Appearance = Callable[[npt.NDArray[np.uint8], npt.NDArray[np.float32], npt.NDArray[np.bool_], np.random.Generator],
                      tuple[npt.NDArray[np.uint8], npt.NDArray[np.float32]]]


def brick_mask(camera: _core.CameraIntrinsics, brick: _core.Brick, T_camera_brick: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """The brick's silhouette in the image (the convex hull of its projected corners; empty
    when a corner is behind the camera)."""
    half = np.array([brick.length, brick.width, brick.height]) / 2
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    p = transform_points(T_camera_brick, corners)
    mask = np.zeros((camera.height, camera.width), np.uint8)
    if (p[:, 2] <= 0.05).any():
        return mask.astype(bool)
    uv = np.stack([camera.fx * p[:, 0] / p[:, 2] + camera.cx, camera.fy * p[:, 1] / p[:, 2] + camera.cy], axis=1)
    hull = cv2.convexHull(np.round(uv).astype(np.int32))
    cv2.fillConvexPoly(mask, hull, 1)
    return mask.astype(bool)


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
    # (H, W) int32 body id per pixel (-1: none), when rendered with segmentation=True
    segmentation: Optional[npt.NDArray[np.int32]] = None


class RgbdCamera:
    """Renders aligned RGB and depth of a :class:`BrickScene` from a camera pose.

    ``renderer``: ``"egl"`` (pybullet's EGL plugin; on the CPU through Mesa's llvmpipe; the
    scene must have loaded it, see :class:`BrickScene`), ``"tiny"`` (pybullet's software
    renderer), or ``"auto"``: EGL when the scene has it, else tiny.
    ``noise``: a :class:`KinectNoise`, or None for exact depth. Seeded.
    ``appearance``: what the camera adds to the rendered colours beyond the renderer's flat
    pure colours, e.g. ``brickfit.sim.faults.painted_foam()`` (less saturated bricks, sensor
    noise; docs/faults.md); None (default): the rendering as it is. It draws from its own
    random stream, so the depth noise is the same with or without it.
    ``skip_mipmaps``: with EGL, spare the renderer regenerating its default texture's mipmaps
    for every image (:mod:`brickfit.sim.egl`: the same images, about a quarter less rendering
    work); False: the renderer's own work, as it does it by itself.
    """

    def __init__(
        self,
        intrinsics: _core.CameraIntrinsics,
        noise: Optional[KinectNoise] = KinectNoise(),
        seed: int = 0,
        renderer: Renderer = "auto",
        near: float = 0.05,
        far: float = 20.0,
        appearance: Optional[Appearance] = None,
        skip_mipmaps: bool = True,
    ) -> None:
        if not isinstance(intrinsics, _core.CameraIntrinsics):
            raise TypeError(f"intrinsics: expected a brickfit.CameraIntrinsics, got {type(intrinsics).__name__}")
        if noise is not None and not isinstance(noise, KinectNoise):
            raise TypeError(f"noise: expected a KinectNoise or None, got {type(noise).__name__}")
        require_renderer(renderer)
        if not 0 < near < far < np.inf:
            raise ValueError(f"near, far: expected 0 < near < far, got {near}, {far}")
        self.intrinsics = intrinsics
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        if appearance is not None and not callable(appearance):
            raise TypeError(f"appearance: expected a function of (rgb, depth, mask, rng) or None, got "
                            f"{type(appearance).__name__}")
        self.appearance = appearance
        self.appearance_rng = np.random.default_rng([seed, 1])
        self.renderer = renderer
        self.skip_mipmaps = bool(skip_mipmaps)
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

    def render(self, scene: BrickScene, T_world_camera: npt.ArrayLike, stamp: float = 0.0,
               segmentation: bool = False) -> Frame:
        """One frame from ``T_world_camera``; ``segmentation``: also each pixel's body id
        (``Frame.segmentation``, ground truth of what is visible; the images are the same)."""
        if not isinstance(scene, BrickScene):
            raise TypeError(f"scene: expected a BrickScene, got {type(scene).__name__}")
        T_world_camera = as_transform(T_world_camera, "T_world_camera")
        require_number(stamp, "stamp", what="time in seconds")
        k = self.intrinsics
        view = _T_GL_CV @ np.linalg.inv(T_world_camera)
        renderer = self._renderer_flag(scene)
        hardware = renderer == pybullet.ER_BULLET_HARDWARE_OPENGL
        if hardware and scene.egl_default_textures:
            egl.set_max_level(scene.egl_default_textures, 0 if self.skip_mipmaps else egl.DEFAULT_MAX_LEVEL)
        with quiet_native_output(scene.quiet and hardware):
            _, _, rgba, zbuf, seg = pybullet.getCameraImage(
                k.width, k.height, viewMatrix=list(view.T.flatten()), projectionMatrix=self._projection,
                renderer=renderer, shadow=0, flags=0 if segmentation else pybullet.ER_NO_SEGMENTATION_MASK,
                physicsClientId=scene.client)
        if hardware and scene.egl_default_textures is None:
            # the plugin makes its default texture in its first image: looked for once, kept
            scene.egl_default_textures = egl.default_textures()
        rgba = np.ascontiguousarray(np.reshape(rgba, (k.height, k.width, 4)), dtype=np.uint8)
        rgb = cv2.cvtColor(rgba, cv2.COLOR_RGBA2RGB)  # the first three channels, copied
        zbuf = np.reshape(zbuf, (k.height, k.width))
        # depth = far near / (far - (far - near) zbuf), in float64, in place
        depth = np.multiply(self.far - self.near, zbuf.astype(np.float64))
        np.subtract(self.far, depth, out=depth)
        np.divide(self.far * self.near, depth, out=depth)
        depth[zbuf >= 1.0] = 0.0  # nothing hit
        if self.noise is not None:
            depth = self.noise.apply(depth.astype(np.float32), k.fx, k.fy, k.cx, k.cy, self.rng)
        T_camera_world = np.linalg.inv(T_world_camera)
        truth = {body: T_camera_world @ scene.T_world_brick(body) for body in scene.bricks}
        depth = depth.astype(np.float32)
        if self.appearance is not None:
            mask = np.zeros((k.height, k.width), bool)
            for body, T in truth.items():
                mask |= brick_mask(k, scene.bricks[body], T)
            rgb, depth = self.appearance(rgb, depth, mask, self.appearance_rng)
        ids = None
        if segmentation:
            ids = np.reshape(np.asarray(seg, dtype=np.int64), (k.height, k.width))
            ids = np.where(ids >= 0, ids & ((1 << 24) - 1), -1).astype(np.int32)  # the body, not its link
        return Frame(np.ascontiguousarray(rgb), np.ascontiguousarray(depth, dtype=np.float32), T_world_camera, truth,
                     stamp, ids)
