"""Pose parametrisation and pose errors (frames: docs/frames.md)."""

from __future__ import annotations

import math
import numbers

import numpy as np
import numpy.typing as npt

from brickfit import _core


def require_number(value: object, name: str, lo: float = -np.inf, hi: float = np.inf, what: str = "number") -> None:
    """A ValueError naming `name` unless `value` is a real number (not a bool), finite, in
    [lo, hi]."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not (np.isfinite(value) and lo <= value <= hi):
        bounds = "" if (lo, hi) == (-np.inf, np.inf) else f" in [{lo:g}, {hi:g}]"
        raise ValueError(f"{name}: expected a finite {what}{bounds}, got {value!r}")


def as_float_array(value: npt.ArrayLike, name: str, shape: tuple[int, ...]) -> npt.NDArray[np.float64]:
    """``value`` as a float64 array of ``shape``, or a TypeError / ValueError naming ``name``:
    numbers only (no complex, no objects, no ragged lists), of that shape, finite."""
    expected = f"a {shape} array of finite real numbers"
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected {expected}, got {type(value).__name__}") from None
    if a.dtype.kind not in "biuf":
        raise TypeError(f"{name}: expected {expected}, got an array of dtype {a.dtype}")
    if a.shape != shape:
        raise ValueError(f"{name}: expected {expected}, got shape {a.shape}")
    a = a.astype(np.float64, copy=False)
    if not np.isfinite(a).all():
        raise ValueError(f"{name}: expected {expected}, got non-finite values")
    return a


def as_transform(value: npt.ArrayLike, name: str, tolerance: float = 1e-6) -> npt.NDArray[np.float64]:
    """``value`` as a rigid (4, 4) float64 transform, or a TypeError / ValueError naming
    ``name``: a rotation (orthonormal, determinant +1, within ``tolerance``), a translation
    within the core's ``MAX_COORDINATE`` (1e5 m), and the last row [0, 0, 0, 1]."""
    T = as_float_array(value, name, (4, 4))
    if np.abs(T[:3, 3]).max() > _core.MAX_COORDINATE:
        raise ValueError(f"{name}: expected a translation within {_core.MAX_COORDINATE:.0f} m, got {T[:3, 3]}")
    R = T[:3, :3]
    if (np.abs(R.T @ R - np.eye(3)).max() > tolerance or np.linalg.det(R) < 0
            or np.abs(T[3] - [0, 0, 0, 1]).max() > tolerance):
        raise ValueError(f"{name}: expected a rigid transform (a rotation, a translation, last row [0, 0, 0, 1])")
    return T


def planar_transform(x: float, y: float, z: float, yaw: float) -> npt.NDArray[np.float64]:
    """The (4, 4) transform at (x, y, z) turned by ``yaw`` (rad) about z: a pose on the ground."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0, x], [s, c, 0.0, y], [0.0, 0.0, 1.0, z], [0.0, 0.0, 0.0, 1.0]], dtype=np.float64)


def camera_mount(height: float, pitch: float) -> npt.NDArray[np.float64]:
    """T_world_camera of a camera ``height`` metres above the ground (world z = 0), pitched down
    by ``pitch`` radians, no roll: :func:`default_T_world_camera` raised to its mount."""
    T = np.asarray(_core.default_T_world_camera(pitch), dtype=np.float64).copy()
    T[2, 3] = height
    return T


def planar_yaw(T: npt.ArrayLike) -> float:
    """The heading of a transform's x axis on the ground (about z, rad): the inverse of
    :func:`planar_transform`'s yaw."""
    T = np.asarray(T, dtype=np.float64)
    return math.atan2(float(T[1, 0]), float(T[0, 0]))


def wrap_angle(angle: float) -> float:
    """``angle`` wrapped into [-pi, pi)."""
    return float((angle + np.pi) % (2 * np.pi) - np.pi)


def along_across(origin_xy: npt.ArrayLike, axis_xy: npt.ArrayLike, xy: npt.ArrayLike) -> tuple[float, float]:
    """Where ``xy`` lies from ``origin_xy`` on the ground (m): along the direction ``axis_xy``
    (any length; made unit) and across it (positive to its left), both signed."""
    a = np.asarray(axis_xy, dtype=np.float64)[:2]
    a = a / max(float(np.linalg.norm(a)), 1e-9)
    d = np.asarray(xy, dtype=np.float64)[:2] - np.asarray(origin_xy, dtype=np.float64)[:2]
    return float(d[0] * a[0] + d[1] * a[1]), float(-d[0] * a[1] + d[1] * a[0])


def transform_points(T: npt.ArrayLike, points: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Points (N, 3) in a frame b, given T_a_b, in frame a: p_a = R p_b + t."""
    T = np.asarray(T, dtype=np.float64)
    return np.asarray(points, dtype=np.float64).reshape(-1, 3) @ T[:3, :3].T + T[:3, 3]


def pose_to_transform(pose: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """[x, y, z, alpha, beta, theta] (the filter's pose, eq. 4) to T_camera_brick (4, 4)."""
    return _core.pose_to_transform(as_float_array(pose, "pose", (6,)))


def transform_to_pose(T_camera_brick: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """T_camera_brick (4, 4) to [x, y, z, alpha, beta, theta]."""
    return _core.transform_to_pose(as_float_array(T_camera_brick, "T_camera_brick", (4, 4)))


def default_T_world_camera(pitch: float = np.pi / 4) -> npt.NDArray[np.float64]:
    """The default camera attitude: pitched down by ``pitch`` radians, no roll, at the origin."""
    return _core.default_T_world_camera(pitch)


def centre_error(T_estimated: npt.ArrayLike, T_true: npt.ArrayLike) -> float:
    """Distance in metres between two brick centres (translations of T_camera_brick)."""
    a = as_transform(T_estimated, "T_estimated")
    b = as_transform(T_true, "T_true")
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3]))


def long_axis_error(T_estimated: npt.ArrayLike, T_true: npt.ArrayLike) -> float:
    """Angle in radians, in [0, pi/2], between the two bricks' long (x) axes.

    Modulo the brick's symmetry: the axis read either way round is the same axis.
    """
    a = as_transform(T_estimated, "T_estimated")
    b = as_transform(T_true, "T_true")
    return float(_core.long_axis_angle(a[:3, :3], b[:3, :3]))
