"""The simulated mobile manipulator: an ATRV-like skid-steer base (0.80 x 0.55 m, four wheels of
0.15 m radius), a 6-DoF arm, an electromagnet and an eye-in-hand RGB-D camera, in pybullet.

Kinematics (``models/atrv_arm.urdf``; the base frame has x forward, z up, origin at the
chassis centre, 0.25 m above the ground):

| joint | axis | at (parent frame) | limits (rad) | max speed (rad/s) |
|---|---|---|---|---|
| arm_joint1 | yaw, z | (0.22, 0, 0.20) on the base | +-3.1 | 1.5 |
| arm_joint2 | shoulder pitch, -y | 0.12 above joint 1 | -1.6 .. 1.9 | 1.5 |
| arm_joint3 | elbow pitch, -y | 0.45 along the upper arm | +-2.8 | 1.8 |
| arm_joint4 | wrist roll, x | 0.40 along the forearm | +-3.1 | 2.5 |
| arm_joint5 | wrist pitch, -y | 0.06 further | +-2.2 | 2.5 |
| arm_joint6 | tool roll, x | 0.06 further | +-3.1 | 3.0 |

The magnet's face is 0.10 m beyond joint 6 along the tool axis (+x of the last link); the
shoulder is 0.57 m above the ground, and the reach from it is about 1.0 m. Positive pitch
raises the arm. The camera sits 0.13 m above the wrist (link 5), looking along the tool axis (the magnet
stays out of its view).

The base is driven by wheel velocity commands through the physics engine (never
teleported), within speed and acceleration limits; the arm by joint position control within
its speed limits. The magnet holds a brick with a fixed constraint, only when switched on with
its face on the brick's plate (see :meth:`Robot.plate_contact`), which is also its contact
sensor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import numpy.typing as npt
import pybullet

from brickfit import _core
from brickfit.geometry import planar_transform, require_number
from brickfit.sim.kinematics import ARM_JOINTS, R_LINK_OPTICAL, URDF, ArmKinematics
from brickfit.sim.scene import BrickScene, pybullet_from_transform, transform_from_pybullet

WHEELS_LEFT = ("wheel_front_left_joint", "wheel_rear_left_joint")
WHEELS_RIGHT = ("wheel_front_right_joint", "wheel_rear_right_joint")
WHEEL_RADIUS = 0.15      # m
TRACK_WIDTH = 0.66       # m, between the left and right wheels


@dataclass
class BaseLimits:
    max_speed: float = 1.0         # m/s
    max_turn_rate: float = 1.2     # rad/s
    max_accel: float = 1.0         # m/s^2
    max_turn_accel: float = 2.0    # rad/s^2


@dataclass
class MagnetTolerance:
    """The magnet holds only with its face on the plate: touching the brick (within ``gap``),
    its centre over the plate's outline, its normal within ``tilt`` of the plate's normal.
    It holds with at most ``max_force``; a brick pulled ``release_gap`` away is lost."""

    gap: float = 0.002         # m
    tilt: float = float(np.radians(15.0))
    max_force: float = 500.0   # N
    release_gap: float = 0.01  # m


class Robot:
    """The robot in a :class:`BrickScene`, placed at (x, y) with a heading ``yaw`` (rad)."""

    def __init__(self, scene: BrickScene, x: float = 0.0, y: float = 0.0, yaw: float = 0.0,
                 limits: Optional[BaseLimits] = None, magnet: Optional[MagnetTolerance] = None) -> None:
        if not isinstance(scene, BrickScene):
            raise TypeError(f"scene: expected a BrickScene, got {type(scene).__name__}")
        for name, value in (("x", x), ("y", y), ("yaw", yaw)):
            require_number(value, name, -_core.MAX_COORDINATE, _core.MAX_COORDINATE, "number (m or rad)")
        self.scene, self.client = scene, scene.client
        position, orientation = pybullet_from_transform(planar_transform(x, y, 0.25, yaw))
        self.body = pybullet.loadURDF(str(URDF), position, orientation, physicsClientId=self.client)
        self.joints = {}
        self.links = {}
        for j in range(pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            info = pybullet.getJointInfo(self.body, j, physicsClientId=self.client)
            self.joints[info[1].decode()] = j
            self.links[info[12].decode()] = j
        self.arm = [self.joints[n] for n in ARM_JOINTS]
        info = [pybullet.getJointInfo(self.body, j, physicsClientId=self.client) for j in self.arm]
        self.arm_lower = np.array([i[8] for i in info])
        self.arm_upper = np.array([i[9] for i in info])
        self.arm_max_speed = np.array([i[11] for i in info])
        self.limits = limits if limits is not None else BaseLimits()
        self.magnet_tolerance = magnet if magnet is not None else MagnetTolerance()
        self._v = self._w = 0.0
        self._constraint: Optional[int] = None
        self.held: Optional[int] = None
        self.magnet_switched_on = False
        self.kinematics = ArmKinematics()
        for w in (*WHEELS_LEFT, *WHEELS_RIGHT):
            # Skid-steering slides the wheels along their axles (link y): less friction that way.
            pybullet.changeDynamics(self.body, self.joints[w], lateralFriction=0.9, anisotropicFriction=[1.0, 0.15, 1.0],
                                    physicsClientId=self.client)
        self.set_arm([0.0, 1.2, -2.2, 0.0, 0.6, 0.0], hold=True)

    # --- base --------------------------------------------------------------------------------
    def drive(self, speed: float, turn_rate: float, dt: float) -> None:
        """Commands a forward speed (m/s) and a turn rate (rad/s), reached within the base's
        acceleration limits over ``dt`` seconds, through the wheels' velocity motors."""
        lim = self.limits
        speed = float(np.clip(speed, -lim.max_speed, lim.max_speed))
        turn_rate = float(np.clip(turn_rate, -lim.max_turn_rate, lim.max_turn_rate))
        self._v += float(np.clip(speed - self._v, -lim.max_accel * dt, lim.max_accel * dt))
        self._w += float(np.clip(turn_rate - self._w, -lim.max_turn_accel * dt, lim.max_turn_accel * dt))
        left = (self._v - self._w * TRACK_WIDTH / 2) / WHEEL_RADIUS
        right = (self._v + self._w * TRACK_WIDTH / 2) / WHEEL_RADIUS
        for names, rate in ((WHEELS_LEFT, left), (WHEELS_RIGHT, right)):
            for n in names:
                pybullet.setJointMotorControl2(self.body, self.joints[n], pybullet.VELOCITY_CONTROL,
                                               targetVelocity=rate, force=120.0, physicsClientId=self.client)

    def stop(self, dt: float) -> None:
        self.drive(0.0, 0.0, dt)

    @property
    def commanded(self) -> tuple[float, float]:
        return self._v, self._w

    def T_world_base(self) -> npt.NDArray[np.float64]:
        position, orientation = pybullet.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        return transform_from_pybullet(position, orientation)

    def base_speed(self) -> float:
        v, _ = pybullet.getBaseVelocity(self.body, physicsClientId=self.client)
        return float(np.hypot(v[0], v[1]))

    # --- arm ---------------------------------------------------------------------------------
    def set_arm(self, q: npt.ArrayLike, hold: bool = False) -> None:
        """Joint position targets (rad), clipped to the limits, reached at the joints' speed
        limits; ``hold`` also resets the joints there at once (for the start of a trial)."""
        q = np.clip(np.asarray(q, dtype=np.float64), self.arm_lower, self.arm_upper)
        for j, qi, vmax in zip(self.arm, q, self.arm_max_speed):
            if hold:
                pybullet.resetJointState(self.body, j, qi, physicsClientId=self.client)
            pybullet.setJointMotorControl2(self.body, j, pybullet.POSITION_CONTROL, targetPosition=qi,
                                           maxVelocity=vmax, force=400.0, physicsClientId=self.client)

    def arm_angles(self) -> npt.NDArray[np.float64]:
        return np.array([pybullet.getJointState(self.body, j, physicsClientId=self.client)[0] for j in self.arm])

    def solve_ik(self, p_world: npt.ArrayLike, tool_axis_world: npt.ArrayLike = (0.0, 0.0, -1.0),
                 yaw: float = 0.0, iterations: int = 200) -> tuple[npt.NDArray[np.float64], float]:
        """Joint angles that put the magnet's face at ``p_world`` with the tool axis along
        ``tool_axis_world`` (default: pointing down) turned by ``yaw`` about it, from the
        robot's true pose and joint angles; and the remaining position error (m) of that
        solution, from forward kinematics (:class:`ArmKinematics`)."""
        return self.kinematics.solve_ik(self.T_world_base(), self.arm_angles(), p_world, tool_axis_world, yaw,
                                        iterations)

    # --- frames ------------------------------------------------------------------------------
    def T_world_link(self, name: str) -> npt.NDArray[np.float64]:
        state = pybullet.getLinkState(self.body, self.links[name], computeForwardKinematics=True,
                                      physicsClientId=self.client)
        return transform_from_pybullet(state[4], state[5])

    def T_world_camera(self) -> npt.NDArray[np.float64]:
        """The eye-in-hand camera's optical frame (x right, y down, z forward) in the world."""
        T = self.T_world_link("camera_link")
        T[:3, :3] = T[:3, :3] @ R_LINK_OPTICAL
        return T

    # --- magnet ------------------------------------------------------------------------------
    def plate_contact(self, brick_body: int) -> bool:
        """The magnet's contact sensor for one brick: its face touches the brick (within
        ``gap``, from the collision shapes), the face's centre is over the white plate (the
        plate covers only part of the top face: :meth:`BrickScene.plate_outline`), and the
        face is within ``tilt`` of the plate's plane."""
        half = self.scene.plate_outline(brick_body)
        if half is None:
            return False
        touching = pybullet.getClosestPoints(self.body, brick_body, self.magnet_tolerance.gap,
                                             linkIndexA=self.links["magnet"], physicsClientId=self.client)
        if not touching:
            return False
        T_world_brick = self.scene.T_world_brick(brick_body)
        face = self.T_world_link("magnet_face")
        p = np.linalg.inv(T_world_brick) @ np.append(face[:3, 3], 1.0)  # face centre in the brick frame
        normal_face = T_world_brick[:3, :3].T @ face[:3, 0]             # tool axis in the brick frame
        inside = abs(p[0]) <= half[0] and abs(p[1]) <= half[1] and p[2] > 0.0
        aligned = np.arccos(np.clip(-normal_face[2], -1.0, 1.0)) <= self.magnet_tolerance.tilt
        return bool(inside and aligned)

    def magnet_contact(self) -> bool:
        """The contact sensor: the face is on some brick's plate (or holds one)."""
        return self.held is not None or any(self.plate_contact(b) for b in self.scene.bricks)

    def set_magnet(self, on: bool) -> None:
        """Switches the magnet. Switched on, it grips the first brick whose plate its face
        touches (now or later, see :meth:`update_magnet`); switched off, it lets go."""
        self.magnet_switched_on = bool(on)
        if not on:
            self.magnet_off()
        self.update_magnet()

    def update_magnet(self) -> None:
        """Once per control step: a magnet switched on grips a plate it touches; a held brick
        pulled further than ``release_gap`` from the face is lost."""
        if not self.magnet_switched_on:
            return
        if self.held is not None:
            near = pybullet.getClosestPoints(self.body, self.held, self.magnet_tolerance.release_gap,
                                             linkIndexA=self.links["magnet"], physicsClientId=self.client)
            if not near:
                self._release()  # lost it; the magnet stays switched on
            return
        for b in self.scene.bricks:
            if self.plate_contact(b):
                self._grip(b)
                return

    def magnet_on(self, brick_body: int) -> bool:
        """Switches the magnet on and returns whether it holds ``brick_body``."""
        self.set_magnet(True)
        return self.held == brick_body

    def _grip(self, brick_body: int) -> None:
        face = self.T_world_link("magnet_face")
        T_face_brick = np.linalg.inv(face) @ self.scene.T_world_brick(brick_body)
        pos, orn = pybullet_from_transform(T_face_brick)
        self._constraint = pybullet.createConstraint(
            self.body, self.links["magnet_face"], brick_body, -1, pybullet.JOINT_FIXED, [0, 0, 0],
            parentFramePosition=pos, childFramePosition=[0, 0, 0], parentFrameOrientation=orn,
            physicsClientId=self.client)
        pybullet.changeConstraint(self._constraint, maxForce=self.magnet_tolerance.max_force,
                                  physicsClientId=self.client)
        self.held = brick_body

    def magnet_off(self) -> None:
        self.magnet_switched_on = False
        self._release()

    def _release(self) -> None:
        if self._constraint is not None:
            pybullet.removeConstraint(self._constraint, physicsClientId=self.client)
        self._constraint, self.held = None, None

    def close(self) -> None:
        """Releases the kinematic model's client (the scene closes its own)."""
        self.kinematics.close()
