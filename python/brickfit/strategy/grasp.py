"""The grasp strategies' behaviour: the guards and actions of the nets in ``nets.py``,
written against :class:`RobotInterface` only. The strategy never sees the world: it has the
robot's own state (its base pose, its arm, its camera's frames, its magnet's switch) and
the prior location of the brick, as the thesis assumes.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Optional, Protocol

import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.strategy.nets import nonstop_net, paper_net
from brickfit.strategy.petri import PetriNet


class RobotInterface(Protocol):
    """What a strategy may use: nothing of the world but what the robot itself knows."""

    time: float

    def T_world_base(self) -> npt.NDArray[np.float64]: ...
    def drive(self, speed: float, turn_rate: float) -> None: ...
    def set_arm(self, q: npt.ArrayLike) -> None: ...
    def arm_settled(self, q: npt.ArrayLike, tolerance: float = 0.03) -> bool: ...
    def solve_ik(self, p_world: npt.ArrayLike, tool_axis_world: npt.ArrayLike = (0, 0, -1),
                 yaw: float = 0.0) -> tuple[npt.NDArray[np.float64], float]: ...
    def T_world_magnet(self) -> npt.NDArray[np.float64]: ...
    def magnet(self, on: bool) -> bool: ...
    def latest_frame(self) -> Optional[tuple[np.ndarray, np.ndarray, np.ndarray, float]]: ...


@dataclass
class StrategyConfig:
    standoff: float = 0.72           # m: the base stops with the brick this far ahead of its centre
    observe_margin: float = 0.5      # m: before the reach, the base stays this much further away
    cruise_speed: float = 0.8        # m/s
    stop_distance: float = 1.3       # paper: stop to settle within this distance (m; >= standoff + observe_margin)
    settle_min: float = 0.25         # paper: s, shortest stop
    converged_position: float = 0.004  # m: std of the last estimates' centres
    converged_yaw: float = np.radians(1.5)
    converged_window: int = 8
    lost_timeout: float = 1.5        # s without a valid estimate: back to searching
    trial_timeout: float = 25.0      # s
    hover: float = 0.06              # m above the plate before the last approach
    press: float = 0.004             # m into the plate when switching the magnet on
    lift: float = 0.25               # m
    lift_hold: float = 1.0           # s


@dataclass
class Log:
    t: list[float] = field(default_factory=list)
    distance_est: list[float] = field(default_factory=list)   # base centre to estimated brick, m
    base_speed_cmd: list[float] = field(default_factory=list)
    valid: list[bool] = field(default_factory=list)
    tracker_s: list[float] = field(default_factory=list)
    reinitialisations: int = 0


class GraspStrategy:
    """Runs one of the nets (``"paper"``: thesis Fig. 11; ``"nonstop"``: Fig. 18)."""

    def __init__(self, kind: str, robot: RobotInterface, brick: brickfit.Brick, prior_xy: npt.ArrayLike,
                 camera: brickfit.CameraIntrinsics, config: StrategyConfig = StrategyConfig()) -> None:
        if kind not in ("paper", "nonstop"):
            raise ValueError(f"kind: expected 'paper' or 'nonstop', got {kind!r}")
        self.kind, self.robot, self.brick, self.cfg = kind, robot, brick, config
        self.goal_xy = np.asarray(prior_xy, dtype=np.float64)
        self.tracker = brickfit.Tracker(camera, brick, mode="kf")
        self.T_world_brick: Optional[np.ndarray] = None
        self.last_valid_t = -np.inf
        self.recent: deque = deque(maxlen=config.converged_window)
        self.estimating = True
        self.phase_t0 = 0.0
        self.reach_q: Optional[np.ndarray] = None
        self.reach_step = 0
        self.lift_t0: Optional[float] = None
        self.stopped_time = 0.0
        self.log = Log()
        guards = {
            "found": lambda r: self._valid_recently(0.0),
            "lost_tracking": lambda r: self._lost(),
            "lost_settling": lambda r: self._lost(),
            # Near the plate the wrist camera is closer than the sensor's range: reaching goes
            # on from the last estimate, and only a brick lost before the hover is searched for.
            "lost_reaching": lambda r: self._lost() and self.reach_step == 0
            and self.robot.time - self.phase_t0 > 2 * self.cfg.lost_timeout,
            "close": lambda r: self._distance() < self.cfg.stop_distance,
            "converged": lambda r: self._converged(),
            "in_reach": lambda r: self._distance() < self.cfg.standoff + 0.6 and self._converged(loose=True),
            "at_grasp_pose": lambda r: self._reach_done(),
            "attached": lambda r: self.robot.magnet(True),
            "lifted": lambda r: self.lift_t0 is not None and self.robot.time - self.lift_t0 >= self.cfg.lift_hold,
        }
        for stage in ("search", "track", "settle", "reach", "grip", "lift"):
            guards[f"timeout_{stage}"] = lambda r: self.robot.time > self.cfg.trial_timeout
        actions = {"converged": self._stop_estimating, "in_reach": lambda r: self._start_reach(),
                   "close": lambda r: self._mark(),
                   "attached": lambda r: self._start_lift(), "found": lambda r: self._mark()}
        self.net: PetriNet = (paper_net if kind == "paper" else nonstop_net)(guards, actions)

    # --- perception --------------------------------------------------------------------------
    def _perceive(self) -> None:
        frame = self.robot.latest_frame()
        if frame is None or not self.estimating:
            return
        rgb, depth, T_world_camera, stamp = frame
        est = self.tracker.update(rgb, depth, T_world_camera, stamp)
        self.log.tracker_s.append(est.times["total"])
        self.log.reinitialisations += int(est.reinitialized)
        if est.valid:
            self.T_world_brick = T_world_camera @ est.pose
            self.last_valid_t = self.robot.time
            c, s = self.T_world_brick[0, 0], self.T_world_brick[1, 0]
            self.recent.append((*self.T_world_brick[:2, 3], np.arctan2(s, c)))
        self.log.valid.append(est.valid)

    def _valid_recently(self, within: float) -> bool:
        return self.T_world_brick is not None and self.robot.time - self.last_valid_t <= max(within, 0.05)

    def _lost(self) -> bool:
        return self.estimating and self.robot.time - self.last_valid_t > self.cfg.lost_timeout

    def _distance(self) -> float:
        target = self.T_world_brick[:2, 3] if self.T_world_brick is not None else self.goal_xy
        return float(np.linalg.norm(target - self.robot.T_world_base()[:2, 3]))

    def _converged(self, loose: bool = False) -> bool:
        if len(self.recent) < self.recent.maxlen:
            return False
        a = np.array(self.recent)
        yaw = np.unwrap(2 * a[:, 2]) / 2  # the brick's yaw modulo pi
        k = 3.0 if loose else 1.0
        settled = self.kind == "nonstop" or self.robot.time - self.phase_t0 >= self.cfg.settle_min
        return bool(settled and np.max(np.std(a[:, :2], axis=0)) < k * self.cfg.converged_position
                    and np.std(yaw) < k * self.cfg.converged_yaw)

    def _mark(self) -> None:
        self.phase_t0 = self.robot.time

    # --- actions -----------------------------------------------------------------------------
    def _stop_estimating(self, _=None) -> None:
        self.estimating = False  # the thesis stops estimating before reaching
        self._start_reach()

    def _grasp_target(self) -> tuple[np.ndarray, float]:
        """The plate's centre and the brick's yaw: estimated (nonstop), or a pre-set grasp
        relative to the base (paper: the estimate only chose where the base stops)."""
        T = self.T_world_brick
        top = T[:3, 3] + T[:3, 2] * (self.brick.height / 2)
        yaw = float(np.arctan2(T[1, 0], T[0, 0]))
        return top, yaw

    def _start_reach(self) -> None:
        self.reach_step = 0
        self.reach_q = None

    def _reach_done(self) -> bool:
        top, yaw = self._grasp_target()
        if self.kind == "paper":
            # The pre-set arm configuration: the plate assumed straight ahead at the standoff.
            Tb = self.robot.T_world_base()
            ahead = Tb[:3, :3] @ np.array([self.cfg.standoff, 0.0, 0.0]) + Tb[:3, 3]
            top = np.array([ahead[0], ahead[1], self.brick.height])
            yaw = float(np.arctan2(Tb[1, 0], Tb[0, 0]))
        heights = (self.cfg.hover, -self.cfg.press)
        if self.reach_step >= len(heights):
            return True
        # The brick is the same turned by pi, and the magnet is round: of the grasp yaws that fit
        # the plate, take the one the arm reaches best (a yaw against the arm's joint limits
        # left the magnet 9-10 cm short of the plate in the trials).
        target = top + [0.0, 0.0, heights[self.reach_step]]
        q, err = min((self.robot.solve_ik(target, yaw=yaw + k * np.pi / 2) for k in range(4)),
                     key=lambda solution: solution[1])
        self.robot.set_arm(q)
        # To the hover pose while the base still moves in; down onto the plate once it is there.
        ready = err < 0.01 and (self.robot.arm_settled(q, 0.05) if self.reach_step == 0 else
                                self.robot.arm_settled(q) and self._base_at_goal())
        if ready:
            self.reach_step += 1
        return self.reach_step >= len(heights)

    def _start_lift(self) -> None:
        self.lift_t0 = None

    def _base_at_goal(self) -> bool:
        return abs(self._standoff_error()) < 0.04

    def _standoff_error(self) -> float:
        return self._distance() - self.cfg.standoff

    # --- control -----------------------------------------------------------------------------
    def _drive(self, stage: str) -> None:
        Tb = self.robot.T_world_base()
        target = self.T_world_brick[:2, 3] if self.T_world_brick is not None else self.goal_xy
        d = target - Tb[:2, 3]
        heading = np.arctan2(Tb[1, 0], Tb[0, 0])
        bearing = float(np.arctan2(d[1], d[0]) - heading)
        bearing = (bearing + np.pi) % (2 * np.pi) - np.pi
        # Until the reach, keep the brick where the camera still sees it whole.
        standoff = self.cfg.standoff + (0.0 if stage == "reach" else self.cfg.observe_margin)
        remaining = float(np.linalg.norm(d)) - standoff
        stopped = stage in ("settle", "grip", "lift", "done", "failed")
        if stopped:
            speed = turn = 0.0
        else:
            # Trapezoidal: cruise, then brake at 0.8 m/s^2 to stop at the stand-off.
            profile = np.sign(remaining) * min(self.cfg.cruise_speed, np.sqrt(2 * 0.8 * abs(remaining)))
            speed = float(np.clip(profile, -0.3, self.cfg.cruise_speed)) * max(0.0, np.cos(bearing))
            turn = 2.5 * bearing
        self.robot.drive(speed, turn)
        self.log.base_speed_cmd.append(speed)

    def _aim_camera(self, stage: str) -> None:
        if stage not in ("search", "track", "settle"):
            return
        Tb = self.robot.T_world_base()
        if self.kind == "paper" or self.T_world_brick is None:
            target = np.append(self.goal_xy if self.T_world_brick is None else self.T_world_brick[:2, 3], 0.1)
            if self.kind == "paper":  # a fixed look posture: ahead of the base, pitched down
                target = Tb[:3, :3] @ np.array([1.1, 0.0, 0.0]) + Tb[:3, 3]
                target[2] = 0.1
        else:
            target = self.T_world_brick[:3, 3]  # nonstop: keep the brick centred
        shoulder = Tb[:3, :3] @ np.array([0.22, 0.0, 0.32]) + Tb[:3, 3]
        d = target - shoulder
        d_h = d[:2] / max(np.linalg.norm(d[:2]), 1e-6)
        eye = shoulder + np.array([0.35 * d_h[0], 0.35 * d_h[1], 0.35])
        q, _ = self.robot.solve_ik(eye, tool_axis_world=target - eye, yaw=0.0)
        self.robot.set_arm(q)

    def tick(self) -> str:
        """One control step: perceive, fire the net, act. Returns the stage."""
        self._perceive()
        stage_before = self._stage()
        self.net.step(self, time=self.robot.time)
        stage = self._stage()
        if stage != stage_before:
            self.phase_t0 = self.robot.time
        if stage == "lift":
            if self.lift_t0 is None:
                self.lift_t0 = self.robot.time + 1.0  # counts once the arm is up
                top = self.robot.T_world_magnet()[:3, 3] + [0, 0, self.cfg.lift]
                self._lift_q, _ = self.robot.solve_ik(top, yaw=0.0)
            self.robot.set_arm(self._lift_q)
        self._aim_camera(stage)
        self._drive(stage)
        Tb = self.robot.T_world_base()
        target = self.T_world_brick[:2, 3] if self.T_world_brick is not None else self.goal_xy
        self.log.t.append(self.robot.time)
        self.log.distance_est.append(float(np.linalg.norm(target - Tb[:2, 3])))
        return stage

    def _stage(self) -> str:
        for s in ("done", "failed", "lift", "grip", "reach", "settle", "track", "search"):
            if self.net.marking.get(s, 0):
                return s
        return "?"
