"""Pose parametrisation and pose errors (frames: docs/frames.md)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from brickfit import _core


def planar_transform(x: float, y: float, z: float, yaw: float) -> npt.NDArray[np.float64]:
    """The (4, 4) transform at (x, y, z) turned by ``yaw`` (rad) about z: a pose on the ground."""
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = [x, y, z]
    return T


def planar_yaw(T: npt.ArrayLike) -> float:
    """The heading of a transform's x axis on the ground (about z, rad): the inverse of
    :func:`planar_transform`'s yaw."""
    T = np.asarray(T, dtype=np.float64)
    return float(np.arctan2(T[1, 0], T[0, 0]))


def wrap_angle(angle: float) -> float:
    """``angle`` wrapped into [-pi, pi)."""
    return float((angle + np.pi) % (2 * np.pi) - np.pi)


def pose_to_transform(pose: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """[x, y, z, alpha, beta, theta] (the filter's pose, eq. 4) to T_camera_brick (4, 4)."""
    return _core.pose_to_transform(np.asarray(pose, dtype=np.float64))


def transform_to_pose(T_camera_brick: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """T_camera_brick (4, 4) to [x, y, z, alpha, beta, theta]."""
    return _core.transform_to_pose(np.asarray(T_camera_brick, dtype=np.float64))


def default_T_world_camera(pitch: float = np.pi / 4) -> npt.NDArray[np.float64]:
    """The default camera attitude: pitched down by ``pitch`` radians, no roll, at the origin."""
    return _core.default_T_world_camera(pitch)


def centre_error(T_estimated: npt.ArrayLike, T_true: npt.ArrayLike) -> float:
    """Distance in metres between two brick centres (translations of T_camera_brick)."""
    a = np.asarray(T_estimated, dtype=np.float64)
    b = np.asarray(T_true, dtype=np.float64)
    return float(np.linalg.norm(a[:3, 3] - b[:3, 3]))


def long_axis_error(T_estimated: npt.ArrayLike, T_true: npt.ArrayLike) -> float:
    """Angle in radians, in [0, pi/2], between the two bricks' long (x) axes.

    Modulo the brick's symmetry: the axis read either way round is the same axis.
    """
    a = np.asarray(T_estimated, dtype=np.float64)
    b = np.asarray(T_true, dtype=np.float64)
    return float(_core.long_axis_angle(a[:3, :3], b[:3, :3]))
