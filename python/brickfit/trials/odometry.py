"""Simulated wheel odometry of a skid-steer base: dead reckoning from the true motion with the
systematic errors such odometry has.

With ``drift = D`` (metres of error per metre driven), drawn once per trial with a random
sign each: a scale error of +-D on the distance driven, a heading drift of +-D rad per metre
driven (wheel radius and track-width errors), and a scale error of +-D on turns; so after
1 m straight the position is off by about 1.1 D (D along, D/2 across). The odometry frame
``odom`` is the world frame at the start of the trial; z, roll and pitch are taken as sensed
(an IMU and the ground give them), only x, y and heading are dead-reckoned.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from brickfit.geometry import planar_transform, planar_yaw, wrap_angle


class WheelOdometry:
    """``T_odom_base`` from the true base poses fed to :meth:`update` once per step."""

    def __init__(self, T_world_base: npt.ArrayLike, drift: float, rng: np.random.Generator) -> None:
        if not 0.0 <= drift < 1.0:
            raise ValueError(f"drift: expected metres per metre in [0, 1), got {drift}")
        T0 = np.array(T_world_base, dtype=np.float64)
        signs = rng.choice([-1.0, 1.0], size=3)
        self.drift = drift
        self.scale = 1.0 + signs[0] * drift           # on the distance driven
        self.heading_per_m = signs[1] * drift        # rad per metre driven
        self.turn_scale = 1.0 + signs[2] * drift     # on turns
        self._last = T0
        self._x, self._y, self._yaw = T0[0, 3], T0[1, 3], planar_yaw(T0)
        self.distance_driven = 0.0
        self.T_odom_base = T0.copy()

    def update(self, T_world_base: npt.ArrayLike) -> npt.NDArray[np.float64]:
        T = np.asarray(T_world_base, dtype=np.float64)
        step = np.linalg.inv(self._last) @ T          # the motion in the base frame
        forward, left = step[0, 3], step[1, 3]
        length = float(np.hypot(forward, left))
        turn = planar_yaw(step) * self.turn_scale + self.heading_per_m * length
        c, s = np.cos(self._yaw), np.sin(self._yaw)
        self._x += self.scale * (c * forward - s * left)
        self._y += self.scale * (s * forward + c * left)
        self._yaw += turn
        self.distance_driven += length
        self._last = T
        # z, roll and pitch as sensed: the true attitude with the true heading taken out.
        R_tilt = planar_transform(0, 0, 0, -planar_yaw(T))[:3, :3] @ T[:3, :3]
        self.T_odom_base = planar_transform(self._x, self._y, T[2, 3], self._yaw)
        self.T_odom_base[:3, :3] = self.T_odom_base[:3, :3] @ R_tilt
        return self.T_odom_base

    def error(self, T_world_base: npt.ArrayLike) -> tuple[float, float]:
        """(position error on the ground in m, heading error in rad) against the truth."""
        T = np.asarray(T_world_base, dtype=np.float64)
        d_yaw = wrap_angle(self._yaw - planar_yaw(T))
        return float(np.hypot(self._x - T[0, 3], self._y - T[1, 3])), d_yaw
