"""The arm's kinematic model: inverse and forward kinematics of ``models/atrv_arm.urdf`` in a
pybullet client of its own, which holds the robot's model and nothing else.

This is what the robot knows of itself, so a strategy may hold it without any path to the
simulated world (the world is another client). The base is placed where the caller says
(its odometry pose, say) and the joints at the given angles before each query, so nothing
here has a state of its own between calls.
"""

from __future__ import annotations

import weakref
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pybullet

from brickfit.sim.scene import pybullet_from_transform, transform_from_pybullet

URDF = Path(__file__).resolve().parent / "models" / "atrv_arm.urdf"
ARM_JOINTS = tuple(f"arm_joint{i}" for i in range(1, 7))
# The camera's optical frame (x right, y down, z forward) in the camera link (x forward).
R_LINK_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def tool_rotation(tool_axis: npt.ArrayLike, yaw: float) -> npt.NDArray[np.float64]:
    """The magnet face's rotation with its x axis (the tool axis) along ``tool_axis``, turned
    by ``yaw`` about it (the face's y axis is perpendicular to the horizontal ``yaw`` direction)."""
    a = np.asarray(tool_axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    ref = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    y_axis = np.cross(a, ref)
    if np.linalg.norm(y_axis) < 1e-6:
        y_axis = np.cross(a, [0.0, 1.0, 0.0])
    y_axis /= np.linalg.norm(y_axis)
    return np.stack([a, y_axis, np.cross(a, y_axis)], axis=1)


class ArmKinematics:
    """IK and FK of the arm. ``close()`` releases the pybullet client (also on collection)."""

    def __init__(self, urdf: Path = URDF) -> None:
        self.client = pybullet.connect(pybullet.DIRECT)
        self._finalizer = weakref.finalize(self, _disconnect, self.client)
        self.body = pybullet.loadURDF(str(urdf), useFixedBase=True, physicsClientId=self.client)
        info = [pybullet.getJointInfo(self.body, j, physicsClientId=self.client)
                for j in range(pybullet.getNumJoints(self.body, physicsClientId=self.client))]
        self.joints = {i[1].decode(): i[0] for i in info}
        self.links = {i[12].decode(): i[0] for i in info}
        self.arm = [self.joints[n] for n in ARM_JOINTS]
        self.movable = [i[0] for i in info if i[2] != pybullet.JOINT_FIXED]
        self.arm_lower = np.array([info[j][8] for j in self.arm])
        self.arm_upper = np.array([info[j][9] for j in self.arm])
        self.arm_max_speed = np.array([info[j][11] for j in self.arm])
        lower = [info[j][8] for j in self.movable]
        upper = [info[j][9] for j in self.movable]
        # Continuous joints (the wheels) have no limits: give IK a full turn.
        self._ranges = [max(u - l, 1e-3) if u > l else 6.28 for l, u in zip(lower, upper)]
        self._lower = [l if u > l else -3.14 for l, u in zip(lower, upper)]
        self._upper = [u if u > l else 3.14 for l, u in zip(lower, upper)]
        self._boxes: dict[tuple[float, ...], int] = {}  # load_clearance's boxes, by size

    def close(self) -> None:
        self._finalizer()

    def _place(self, T_world_base: npt.ArrayLike, q: npt.ArrayLike) -> None:
        position, orientation = pybullet_from_transform(T_world_base)
        pybullet.resetBasePositionAndOrientation(self.body, position, orientation, physicsClientId=self.client)
        for j, qi in zip(self.arm, np.asarray(q, dtype=np.float64)):
            pybullet.resetJointState(self.body, j, float(qi), physicsClientId=self.client)

    def _T_world_link(self, name: str) -> npt.NDArray[np.float64]:
        state = pybullet.getLinkState(self.body, self.links[name], computeForwardKinematics=True,
                                      physicsClientId=self.client)
        return transform_from_pybullet(state[4], state[5])

    def T_base_link(self, q: npt.ArrayLike, name: str) -> npt.NDArray[np.float64]:
        """Forward kinematics: the link ``name`` in the base frame at joint angles ``q``."""
        self._place(np.eye(4), q)
        return self._T_world_link(name)

    def T_base_magnet(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """The magnet's face (x along the tool axis) in the base frame."""
        return self.T_base_link(q, "magnet_face")

    def T_base_camera(self, q: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """The eye-in-hand camera's optical frame (x right, y down, z forward) in the base frame."""
        T = self.T_base_link(q, "camera_link")
        T[:3, :3] = T[:3, :3] @ R_LINK_OPTICAL
        return T

    def load_clearance(self, q: npt.ArrayLike, T_magnet_load: npt.ArrayLike, size: npt.ArrayLike,
                       margin: float = 0.05, links: tuple[str, ...] = ("arm_link2", "arm_link3")) -> float:
        """The least distance (m, up to ``margin``; negative: overlapping) between a box of
        ``size`` (length, width, height, m) held at ``T_magnet_load`` in the magnet's frame and
        the robot's ``links`` (``"base"``: the chassis) at joint angles ``q``: whether a held
        brick's posture is clear of the arm. A 1.2 m brick rolled about the tool axis swept
        into the upper arm and the forearm, and the joint stood blocked short of its angle
        (build seed 6's blue brick, docs/wall.md)."""
        size = tuple(float(v) for v in np.asarray(size, dtype=np.float64))
        if len(size) != 3 or min(size) <= 0:
            raise ValueError(f"size: expected three positive lengths (m), got {size}")
        box = self._boxes.get(size)
        if box is None:
            shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[v / 2 for v in size],
                                                  physicsClientId=self.client)
            box = self._boxes[size] = pybullet.createMultiBody(0.0, shape, physicsClientId=self.client)
        self._place(np.eye(4), q)
        T = self._T_world_link("magnet_face") @ np.asarray(T_magnet_load, dtype=np.float64)
        position, orientation = pybullet_from_transform(T)
        pybullet.resetBasePositionAndOrientation(box, position, orientation, physicsClientId=self.client)
        least = float(margin)
        for name in links:
            link = -1 if name == "base" else self.links[name]
            for c in pybullet.getClosestPoints(box, self.body, float(margin), linkIndexB=link, physicsClientId=self.client):
                least = min(least, float(c[8]))
        return least

    def solve_ik(self, T_world_base: npt.ArrayLike, q_rest: npt.ArrayLike, p_world: npt.ArrayLike,
                 tool_axis: npt.ArrayLike = (0.0, 0.0, -1.0), yaw: float = 0.0,
                 iterations: int = 60, rounds: int = 1, tolerance: float = 1e-3) -> tuple[npt.NDArray[np.float64], float]:
        """Joint angles that put the magnet's face at ``p_world`` with the tool axis along
        ``tool_axis`` (default: pointing down) turned by ``yaw`` about it, for the base at
        ``T_world_base`` and starting from ``q_rest``; and the remaining position error (m)
        of that solution, from forward kinematics. ``world`` is whatever frame
        ``T_world_base`` is given in (the odometry frame, for a strategy). ``rounds``: solves
        in a row, each from the last one's angles, until the error is within ``tolerance``
        (m): pybullet's solver, started far from the answer (the arm folded at home), stops in
        a false minimum 10-30 cm off targets well in reach; restarted from where it stopped it
        gets there (measured from the home posture over a grid 0.55-0.95 m ahead, 0.25-0.65 m
        up, yaws 0, 45 and 90 degrees: 25 of 45 targets off by more than 1 cm in one round, 2
        in up to eight)."""
        if rounds < 1:
            raise ValueError(f"rounds: expected >= 1, got {rounds}")
        q, err = self._solve_once(T_world_base, q_rest, p_world, tool_axis, yaw, iterations)
        for _ in range(rounds - 1):
            if err <= tolerance:
                break
            q_next, err_next = self._solve_once(T_world_base, q, p_world, tool_axis, yaw, iterations)
            if err_next >= err:
                break
            q, err = q_next, err_next
        return q, err

    def _solve_once(self, T_world_base: npt.ArrayLike, q_rest: npt.ArrayLike, p_world: npt.ArrayLike,
                    tool_axis: npt.ArrayLike, yaw: float, iterations: int) -> tuple[npt.NDArray[np.float64], float]:
        p_world = np.asarray(p_world, dtype=np.float64)
        R = tool_rotation(tool_axis, yaw)
        _, q_xyzw = pybullet_from_transform(np.block([[R, np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]]))
        self._place(T_world_base, q_rest)
        rest = [pybullet.getJointState(self.body, j, physicsClientId=self.client)[0] for j in self.movable]
        sol = pybullet.calculateInverseKinematics(
            self.body, self.links["magnet_face"], list(map(float, p_world)), q_xyzw, lowerLimits=self._lower,
            upperLimits=self._upper, jointRanges=self._ranges, restPoses=rest, maxNumIterations=iterations,
            residualThreshold=1e-5, physicsClientId=self.client)
        q_all = dict(zip(self.movable, sol))
        q = np.clip(np.array([q_all[j] for j in self.arm]), self.arm_lower, self.arm_upper)
        self._place(T_world_base, q)
        return q, float(np.linalg.norm(self._T_world_link("magnet_face")[:3, 3] - p_world))


def _disconnect(client: int) -> None:
    if pybullet.isConnected(client):
        pybullet.disconnect(client)
