"""What a strategy may know of the robot, and how it commands it.

The strategy sees the world only through the robot's own sensors: wheel odometry (which
drifts), the arm's joint encoders, the magnet's contact sensor and the eye-in-hand camera.
Its "world" is therefore the **odometry frame** ``odom`` (gravity-aligned, z up, fixed to the
ground where the robot started; it drifts from the true world as the base drives): the base
pose, the camera pose given with each frame and the brick's estimate are all in it
(``docs/frames.md``). It commands the base (speed, turn rate), the arm (joint targets) and
the magnet (on/off), and it has the arm's kinematic model, the robot's own: nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Protocol

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class CameraFrame:
    """One aligned RGB-D frame with the camera's pose in the odometry frame."""

    rgb: npt.NDArray[np.uint8]
    depth: npt.NDArray[np.float32]
    T_odom_camera: npt.NDArray[np.float64]
    stamp: float


@dataclass(frozen=True)
class Sensors:
    """A snapshot of everything the robot senses, taken once per control step."""

    time: float                              # s, the robot's clock
    T_odom_base: npt.NDArray[np.float64]     # wheel odometry
    arm_q: npt.NDArray[np.float64]           # joint encoders, rad
    magnet_on: bool                          # the magnet's switch as last commanded
    magnet_contact: bool                     # the magnet's face touches a ferromagnetic plate
    frame: Optional[CameraFrame]             # a new camera frame, or None


class Kinematics(Protocol):
    """The arm's kinematic model, in the odometry frame given the base's odometry pose."""

    def solve_ik(self, T_odom_base: npt.ArrayLike, q_rest: npt.ArrayLike, p_odom: npt.ArrayLike,
                 tool_axis: npt.ArrayLike = (0.0, 0.0, -1.0), yaw: float = 0.0, iterations: int = 60,
                 rounds: int = 1, tolerance: float = 1e-3) -> tuple[npt.NDArray[np.float64], float]: ...

    def T_base_magnet(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]: ...


class RobotInterface(Protocol):
    """The robot as a strategy sees it."""

    kinematics: Kinematics

    def read(self) -> Sensors: ...
    def drive(self, speed: float, turn_rate: float) -> None: ...
    def set_arm(self, q: npt.ArrayLike) -> None: ...
    def set_magnet(self, on: bool) -> None: ...
