"""Pictures of what the tracker saw: the mask, the fitted model and the brick's box."""

from __future__ import annotations

from typing import Optional, Sequence

import cv2
import numpy as np
import numpy.typing as npt

from brickfit import _core
from brickfit.geometry import transform_points

_EDGES = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)]


def project(points_camera: npt.ArrayLike, camera: _core.CameraIntrinsics) -> npt.NDArray[np.float64]:
    """Pixel coordinates (N, 2) of points (N, 3) in the camera frame."""
    p = np.asarray(points_camera, dtype=np.float64).reshape(-1, 3)
    z = np.where(p[:, 2] > 1e-6, p[:, 2], np.nan)
    return np.stack([camera.fx * p[:, 0] / z + camera.cx, camera.fy * p[:, 1] / z + camera.cy], axis=1)


def box_corners(brick: _core.Brick) -> npt.NDArray[np.float64]:
    """The brick's 8 corners in the brick frame (index bits: x, y, z)."""
    s = np.array([[(i & 1) * 2 - 1, ((i >> 1) & 1) * 2 - 1, ((i >> 2) & 1) * 2 - 1] for i in range(8)], float)
    return s * [brick.length / 2, brick.width / 2, brick.height / 2]


def draw_box(image: npt.NDArray[np.uint8], T_camera_brick: npt.ArrayLike, brick: _core.Brick,
             camera: _core.CameraIntrinsics, colour: tuple[int, int, int], thickness: int = 2) -> None:
    uv = project(transform_points(T_camera_brick, box_corners(brick)), camera)
    if not np.all(np.isfinite(uv)):
        return
    for a, b in _EDGES:
        cv2.line(image, tuple(int(round(v)) for v in uv[a]), tuple(int(round(v)) for v in uv[b]),
                 colour, thickness, cv2.LINE_AA)


def draw_estimate(
    rgb: npt.NDArray[np.uint8],
    camera: _core.CameraIntrinsics,
    brick: _core.Brick,
    mask: Optional[npt.NDArray[np.bool_]] = None,
    T_camera_brick: Optional[npt.ArrayLike] = None,
    model_brick: Optional[npt.ArrayLike] = None,
    T_camera_brick_true: Optional[npt.ArrayLike] = None,
    lines: Sequence[str] = (),
) -> npt.NDArray[np.uint8]:
    """An RGB picture: the mask tinted cyan, the model's points (yellow) and box (green) at
    the estimate, the true box (blue) when given, and text lines at the top left."""
    out = np.ascontiguousarray(rgb.copy())
    if mask is not None and mask.any():
        tint = out[mask].astype(np.float32) * 0.5 + np.array([0, 160, 160], np.float32) * 0.5
        out[mask] = tint.astype(np.uint8)
    if T_camera_brick_true is not None:
        draw_box(out, T_camera_brick_true, brick, camera, (60, 90, 255), 1)
    if T_camera_brick is not None:
        if model_brick is not None and len(model_brick):
            uv = project(transform_points(T_camera_brick, model_brick), camera)
            uv = np.rint(uv[np.all(np.isfinite(uv), axis=1)]).astype(int)
            inside = (uv[:, 0] >= 0) & (uv[:, 0] < out.shape[1]) & (uv[:, 1] >= 0) & (uv[:, 1] < out.shape[0])
            out[uv[inside, 1], uv[inside, 0]] = (255, 230, 0)
        draw_box(out, T_camera_brick, brick, camera, (0, 220, 0), 2)
    return _banner(out, lines)


# Box colours per brick colour (RGB), bright enough to see on the brick itself.
TRACK_RGB = {"red": (255, 150, 150), "green": (150, 255, 150), "blue": (150, 190, 255), "orange": (255, 220, 120)}


def draw_tracks(rgb: npt.NDArray[np.uint8], camera: _core.CameraIntrinsics, tracks: Sequence[object],
                bricks: dict[str, _core.Brick], lines: Sequence[str] = ()) -> npt.NDArray[np.uint8]:
    """An RGB picture of brickfit.MultiTracker's tracks: each box drawn at its pose (thick when
    valid, thin when not; coasting ones not drawn), labelled with its id and status."""
    out = np.ascontiguousarray(rgb.copy())
    for tr in tracks:
        if tr.status == "coasting":
            continue
        brick = bricks[tr.colour]
        colour = TRACK_RGB.get(tr.colour, (255, 255, 255))
        draw_box(out, tr.pose, brick, camera, colour, 2 if tr.valid else 1)
        if tr.pose[2, 3] > 0.05:
            u, v = project(tr.pose[:3, 3][None], camera)[0]
            if np.isfinite(u) and np.isfinite(v):
                cv2.putText(out, f"{tr.id} {tr.status[:5]}", (int(u) - 20, int(v)), cv2.FONT_HERSHEY_SIMPLEX, 0.4,
                            (255, 255, 255), 1, cv2.LINE_AA)
    return _banner(out, lines)


def _banner(out: npt.NDArray[np.uint8], lines: Sequence[str]) -> npt.NDArray[np.uint8]:
    """Text lines at the top left, on a darkened band."""
    if lines:
        band = out[: 8 + 20 * len(lines)]
        band[:] = (band.astype(np.float32) * 0.35).astype(np.uint8)
    for i, text in enumerate(lines):
        cv2.putText(out, text, (8, 20 + 20 * i), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return out


def save_rgb(path: str, rgb: npt.NDArray[np.uint8]) -> None:
    """Writes an RGB image (PNG or JPEG by the path's suffix)."""
    if not cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
        raise OSError(f"path: could not write an image to {path}")
