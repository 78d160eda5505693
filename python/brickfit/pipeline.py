"""The pipeline's steps one at a time, for tests and for users who want a step alone."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from brickfit import _core


@dataclass(frozen=True)
class Segmentation:
    """The brick found in one frame (thesis sec. 3.1)."""

    found: bool
    mask: npt.NDArray[np.bool_]       # (H, W), the largest component of the brick's colour
    bbox: tuple[int, int, int, int]   # x, y, width, height in pixels
    pixel_count: int
    points: npt.NDArray[np.float32]   # (N, 3) camera frame, metres; empty without depth
    outline: npt.NDArray[np.float32]  # (K, 2) the component's outline pixels (u, v), for refine_pose


# The tracker's own defaults (read from the C++ core): the steps alone behave as in the tracker.
_TRACKER = _core.TrackerConfig()


def segment(
    rgb: npt.NDArray[np.uint8],
    brick: _core.Brick,
    depth: Optional[npt.NDArray[np.float32]] = None,
    camera: Optional[_core.CameraIntrinsics] = None,
    roi: Optional[tuple[int, int, int, int]] = None,
    min_pixels: int = _TRACKER.min_pixels,
    max_points: int = _TRACKER.max_points,
    erosion: int = _TRACKER.mask_erosion,
) -> Segmentation:
    """HSV threshold of the brick's colour, largest connected component, and (with ``depth``
    and ``camera``) its pixels back-projected to 3D. ``roi`` = (x, y, width, height) limits
    the search; ``max_points`` > 0 sub-samples the points on a pixel grid (0: all of them); the
    defaults are the tracker's (``TrackerConfig``); ``erosion`` pixels
    are taken off the component's border before back-projection (at the silhouette the
    depth often belongs to the ground behind). The mask is the component before erosion."""
    seg = _core.Segmenter()
    result = seg.segment(rgb, brick.hsv, roi, min_pixels, erosion)
    height, width = np.shape(rgb)[:2]  # the binding has checked rgb's kind and shape
    mask = seg.mask(height, width)
    points = np.zeros((0, 3), dtype=np.float32)
    if depth is not None:
        if camera is None:
            raise ValueError("camera: expected CameraIntrinsics when depth is given, got None")
        points = seg.back_project(depth, camera, max_points)
    return Segmentation(result.found, mask, tuple(result.bbox), result.pixel_count, points, seg.outline())


def generate_model(
    brick: _core.Brick,
    T_camera_brick: npt.ArrayLike,
    config: Optional[_core.ModelConfig] = None,
) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
    """The brick model for a predicted pose (eq. 1-2): (M, 3) points in the brick frame and
    ``{"view_angle": beta + gamma, "faces": [...], "intervals": [...]}``."""
    return _core.generate_model(brick, T_camera_brick,
                                config if config is not None else _core.ModelConfig())


def icp(
    scene_camera: npt.ArrayLike,
    model_brick: npt.ArrayLike,
    T_camera_brick_guess: npt.ArrayLike,
    config: Optional[_core.IcpConfig] = None,
) -> _core.IcpResult:
    """PCL point-to-point ICP of the segmented points to the model, from a guess."""
    return _core.icp(scene_camera, model_brick, T_camera_brick_guess,
                     config if config is not None else _core.IcpConfig())


def icp_to_brick(
    scene_camera: npt.ArrayLike,
    brick: _core.Brick,
    T_camera_brick_guess: npt.ArrayLike,
    model_config: Optional[_core.ModelConfig] = None,
    config: Optional[_core.IcpConfig] = None,
) -> _core.IcpResult:
    """The tracker's registration step as it runs in :class:`Tracker`: the brick model
    generated at the guess (eq. 1-2) with its face grids, so that the closest model points
    are found in constant time, and PCL's ICP from the guess. (:func:`icp` takes any model
    points and searches them with a kd-tree.)"""
    return _core.icp_to_brick(scene_camera, brick, T_camera_brick_guess,
                              model_config if model_config is not None else _core.ModelConfig(),
                              config if config is not None else _core.IcpConfig())


def refine_pose(
    scene_camera: npt.ArrayLike,
    outline_px: npt.ArrayLike,
    brick: _core.Brick,
    camera: _core.CameraIntrinsics,
    T_camera_brick_guess: npt.ArrayLike,
    config: Optional[_core.RefineConfig] = None,
) -> _core.RefineResult:
    """A registered pose refined against the exact box and the colour outline (beyond the
    thesis; docs/weak_axis.md): Gauss-Newton on point-to-box residuals of the (N, 3) points
    and pixel residuals of the (K, 2) outline pixels (``Segmentation.outline``; may be empty),
    with the pose's covariance in the brick frame."""
    return _core.refine_pose(scene_camera, outline_px, brick, camera,
                             T_camera_brick_guess,
                             config if config is not None else _core.RefineConfig())


def initial_yaw(points_camera: npt.ArrayLike, R_world_camera: npt.ArrayLike) -> float:
    """eq. (8)-(10): the brick's yaw in the world from the SVD of its ground-plane footprint."""
    return _core.initial_yaw(points_camera, R_world_camera)


def initial_pose(
    points_camera: npt.ArrayLike, R_world_camera: npt.ArrayLike, yaw: float, brick: _core.Brick,
    model: Optional[_core.ModelConfig] = None,
) -> npt.NDArray[np.float64]:
    """eq. (7), (11): T_camera_brick of the brick lying flat with ``yaw`` at its points' mean
    (corrected for the visible faces' offset from the centre, computed with ``model``, the
    tracker's model options by default)."""
    return _core.initial_pose(points_camera, R_world_camera, yaw, brick,
                              model if model is not None else _TRACKER.model)
