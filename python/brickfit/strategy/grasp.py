"""What both grasp strategies share: one control step (sense, fire the net, act), the pure
guards of the grasp cycle, the actions that change things, and the activity of each stage.

Three kinds of code, kept apart:

- **guards** (``_guards``) read the sensors' snapshot and the policy's state and return a bool;
  they change nothing (``check_guards=True`` makes the net verify it on every evaluation);
- **actions** (``_actions``) run once, when their transition fires: switch the magnet, start
  the lift, count a retry, restart the tracker;
- **activities** (``_activity``) run once per control step for the stage that holds the token:
  driving, aiming the camera, following the grasp pose. They command motion and keep the
  measurements the guards read (the arm's target and its IK error, how long the lift held).

The policy knows the robot only through :class:`~brickfit.strategy.interface.RobotInterface`.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.strategy.config import StrategyConfig
from brickfit.geometry import along_across, planar_yaw, wrap_angle
from brickfit.strategy.controller import MotionController, standoff_pose
from brickfit.strategy.interface import RobotInterface, Sensors
from brickfit.strategy.nets import STAGES, net_for
from brickfit.strategy.perception import BrickEstimator
from brickfit.strategy.petri import PetriNet

NO_FRAME_STAGES = ("grip", "lift", "retreat", "done", "failed")  # the pose is not used there


@dataclass
class Log:
    """Per control step: time, estimated distance base-brick, commanded speed, stage."""

    t: list[float] = field(default_factory=list)
    distance_est: list[float] = field(default_factory=list)
    base_speed_cmd: list[float] = field(default_factory=list)
    stage: list[str] = field(default_factory=list)


class GraspPolicy:
    """Runs one strategy's net against the robot. Subclasses give the net (``strategy``) and
    what differs between the strategies: where to look, where to grasp, when to reach."""

    strategy = ""
    stages: tuple[str, ...] = STAGES  # the net's stage places, one of which holds the token

    def __init__(self, robot: RobotInterface, brick: brickfit.Brick, prior_xy: npt.ArrayLike,
                 camera: brickfit.CameraIntrinsics, config: Optional[StrategyConfig] = None,
                 check_guards: bool = False, estimator: type[BrickEstimator] = BrickEstimator) -> None:
        self.cfg = config if config is not None else StrategyConfig()
        self.brick = brick
        self.goal_xy = np.array(prior_xy, dtype=np.float64).reshape(2)
        # the brick alone (the thesis's tracker), or one brick of a stockpile (PileEstimator)
        self.estimator = estimator(camera, brick, self.cfg)
        self.control = MotionController(robot, self.cfg)
        self.sensors: Optional[Sensors] = None
        self.reach_q: Optional[np.ndarray] = None
        self.reach_err = np.inf
        self.grasp_yaw = 0.0
        self.grasp_turn = 0   # of the yaws yaw + k pi/2 that fit the plate, the k chosen
        self.grip_height: Optional[float] = None
        self.lift_q: Optional[np.ndarray] = None
        self.lift_from: Optional[np.ndarray] = None  # the magnet where it gripped (odometry frame)
        self.lift_started = 0.0
        self.up_since: Optional[float] = None
        self.contact_lost_since: Optional[float] = None
        self.attempts = 1
        # align: whether this approach comes in along the brick's axis (decided at the first
        # estimate of each search, perceive(); None before it)
        self.aligned: Optional[bool] = None
        self.reason = ""
        self.log = Log()
        self.net: PetriNet = self.make_net()
        if check_guards:
            self.net.guard_state = self.state_digest

    # --- the control step --------------------------------------------------------------------
    def tick(self) -> str:
        """One control step: read the sensors, track, fire the net, act. Returns the stage."""
        s = self.sensors = self.control.robot.read()
        self.perceive(s)
        self.net.step(self, time=s.time)
        stage = self.stage()
        speed = self._activity(stage, s)
        self.log.t.append(s.time)
        self.log.distance_est.append(self.distance())
        self.log.base_speed_cmd.append(speed)
        self.log.stage.append(stage)
        return stage

    def perceive(self, s: Sensors) -> None:
        """The step's perception, before the net fires: the brick's estimator takes the frame.
        With ``align``, the first estimate of a search decides the approach (``aligned``): along
        the brick's axis when the straight line from the base to the brick lies more than
        ``align_min_angle`` off that axis, else straight at it."""
        self.estimator.update(s.frame, s.time)
        T = self.estimator.T_odom_brick
        if self.cfg.align and self.aligned is None and T is not None:
            d = T[:2, 3] - s.T_odom_base[:2, 3]
            off = abs(wrap_angle(float(np.arctan2(d[1], d[0])) - planar_yaw(T)))
            self.aligned = min(off, np.pi - off) > self.cfg.align_min_angle

    def wants_frame(self) -> bool:
        """Whether the next control step reads a camera frame: while estimating, in every stage
        that uses the brick's pose (search, track, settle, reach, descend). From the grip on
        (grip, lift, retreat, done, failed) the magnet's contact and the encoders decide, so the
        robot need not render (nor the tracker run) there; a retry's search starts estimating
        again. The loop asks before each step and sends no frame (``Sensors.frame`` None) when
        this is False."""
        return self.estimator.running and self.stage() not in NO_FRAME_STAGES

    def make_net(self) -> PetriNet:
        """The strategy's net, its guards and actions bound by name."""
        return net_for(self.strategy, self._guards(), self._actions(), self.cfg.max_attempts)

    def stage(self) -> str:
        for name in self.stages:
            if self.net.marking.get(name, 0):
                return name
        raise RuntimeError(f"net {self.net.name!r}: no stage place holds a token: {self.net.marked()}")

    # --- what the guards read ----------------------------------------------------------------
    @property
    def now(self) -> float:
        return self.sensors.time if self.sensors is not None else 0.0

    def in_stage_for(self) -> float:
        """Time since the stage token entered its place: the last firing's (every transition of
        the nets moves it), so a guard evaluated right after a firing in the same step sees 0."""
        return self.now - (self.net.log[-1].time if self.net.log else 0.0)

    def target_xy(self) -> npt.NDArray[np.float64]:
        T = self.estimator.T_odom_brick
        return T[:2, 3] if T is not None else self.goal_xy

    def distance(self) -> float:
        base = self.sensors.T_odom_base[:2, 3] if self.sensors is not None else np.zeros(2)
        return float(np.linalg.norm(self.target_xy() - base))

    def base_at_goal(self) -> bool:
        return abs(self.distance() - self.cfg.standoff) < self.cfg.base_at_goal

    def approach_axis(self) -> Optional[npt.NDArray[np.float64]]:
        """The brick's length axis (odometry frame, ground plane) that the base comes in along
        with ``align``; None without ``align``, an aligned approach (``aligned``), an estimate
        or sensors (then straight at it)."""
        T = self.estimator.T_odom_brick
        if not (self.cfg.align and self.aligned) or T is None or self.sensors is None:
            return None
        return T[:2, 0].copy()

    def on_axis(self) -> bool:
        """Without ``align`` always; with it, the base within ``align_lateral`` of the brick's
        axis and facing the brick within ``align_reach_heading`` (the reach does not start
        while the base still swings in from the side)."""
        axis = self.approach_axis()
        if axis is None:
            return True
        Tb = self.sensors.T_odom_base
        _, heading = standoff_pose(Tb[:2, 3], self.target_xy(), axis, self.cfg.standoff)
        return (abs(along_across(self.target_xy(), axis, Tb[:2, 3])[1]) < self.cfg.align_lateral
                and abs(wrap_angle(heading - planar_yaw(Tb))) < self.cfg.align_reach_heading)

    def drive_in(self, s: Sensors, standoff: float) -> float:
        """Towards the brick, ``standoff`` short of it: along its axis with ``align``
        (MotionController.drive_to_pose), else straight at it."""
        axis = self.approach_axis()
        if axis is None:
            return self.control.drive_to(s, self.target_xy(), standoff)
        return self.control.drive_to_pose(s, self.target_xy(), axis, standoff)

    def contact(self) -> bool:
        return self.sensors is not None and self.sensors.magnet_on and self.sensors.magnet_contact

    def grip_missed(self) -> bool:
        return not self.contact() and self.in_stage_for() > self.cfg.grip_timeout

    def contact_lost(self) -> bool:
        """The magnet's contact gone for at least ``contact_debounce`` (watched by _watch_lift)."""
        return self.contact_lost_since is not None and self.now - self.contact_lost_since >= self.cfg.contact_debounce

    def lift_failed(self) -> bool:
        return self.contact_lost() or (self.up_since is None and self.in_stage_for() > self.cfg.lift_timeout)

    def _guards(self) -> dict[str, Callable[["GraspPolicy"], bool]]:
        # the guards read p.cfg when they run (a wall build changes it per brick)
        guards: dict[str, Callable[[GraspPolicy], bool]] = {
            "found": lambda p: p.estimator.seen_within(p.now, p.cfg.fresh_estimate),
            "lost_tracking": lambda p: p.estimator.lost(p.now),
            "above_plate": lambda p: p.reach_err < p.cfg.ik_tolerance and p.control.settled(p.sensors, p.reach_q,
                                                                                         p.cfg.hover_tolerance),
            "at_grasp_pose": lambda p: (p.reach_err < p.cfg.ik_tolerance and p.base_at_goal()
                                        and p.control.settled(p.sensors, p.reach_q, p.cfg.grasp_tolerance)),
            "attached": lambda p: p.contact(),
            "grip_missed": lambda p: p.grip_missed(),
            "give_up_grip": lambda p: p.grip_missed(),
            "lifted": lambda p: p.up_since is not None and p.now - p.up_since >= p.cfg.lift_hold,
            "lift_failed": lambda p: p.lift_failed(),
            "give_up_lift": lambda p: p.lift_failed(),
            "retreated": lambda p: p.in_stage_for() >= p.cfg.retreat_time,
        }
        for stage in self.stages:
            guards[f"timeout_{stage}"] = lambda p: p.now >= p.cfg.trial_timeout
        return guards

    # --- actions -----------------------------------------------------------------------------
    def _actions(self) -> dict[str, Callable[["GraspPolicy"], None]]:
        actions: dict[str, Callable[[GraspPolicy], None]] = {
            "above_plate": lambda p: p._start_reach(),  # the descent computes its own target
            "at_grasp_pose": lambda p: p.control.set_magnet(True),
            "retreated": lambda p: p._look_again(),  # look again: the brick may have moved
            "attached": lambda p: p._start_lift(),
            "grip_missed": lambda p: p._retry("no magnet contact after the descent"),
            "lift_failed": lambda p: p._retry("grip lost or not lifted in time"),
            "give_up_grip": lambda p: p._give_up(f"no magnet contact, attempt {p.attempts} of {p.cfg.max_attempts}"),
            "give_up_lift": lambda p: p._give_up(f"lift failed, attempt {p.attempts} of {p.cfg.max_attempts}"),
        }
        for stage in self.stages:
            actions[f"timeout_{stage}"] = (lambda st: lambda p: p._give_up(f"trial time out in {st}"))(stage)
        return actions

    def _look_again(self) -> None:
        self.estimator.restart()
        self.aligned = None

    def _start_reach(self) -> None:
        self.reach_q, self.reach_err = None, np.inf

    def _start_lift(self) -> None:
        s = self.sensors
        self.grip_height = self.control.magnet_height(s)
        self.lift_from, self.lift_started = self.control.magnet_position(s), s.time
        self.lift_q = self.control.lift_solution(s, self.grasp_yaw)
        self.up_since = self.contact_lost_since = None

    def _retry(self, why: str) -> None:
        self.control.set_magnet(False)
        self.reason = f"attempt {self.attempts}: {why}"
        self.attempts += 1
        if self.estimator.T_odom_brick is not None:
            self.goal_xy = self.estimator.T_odom_brick[:2, 3].copy()  # look where it was last seen
        self._start_reach()

    def _give_up(self, why: str) -> None:
        self.control.set_magnet(False)
        self.reason = why

    # --- activities --------------------------------------------------------------------------
    def _activity(self, stage: str, s: Sensors) -> float:
        """What the marked stage does this step; returns the commanded base speed."""
        c = self.cfg
        if stage in ("search", "track", "settle"):
            self.control.look_at(s, self.look_target(s))
            if stage == "settle":
                return self.control.stop()
            # aligned, the base waits on the axis just behind the stand-off (then it drives in
            # along the axis), not observe_margin back from the brick wherever it came from
            return self.drive_in(s, c.standoff + (c.align_join if self.approach_axis() is not None else c.observe_margin))
        if stage in ("reach", "descend"):
            point, yaw = self.grasp_target(s)
            height = c.hover if stage == "reach" else -c.press
            # The descent keeps the quarter turn chosen above the plate (no flip on the way down).
            turns = (self.grasp_turn,) if stage == "descend" else (0, 1, 2, 3)
            self.reach_q, self.reach_err, self.grasp_turn = self.choose_grasp(s, point + [0, 0, height], yaw, turns)
            self.grasp_yaw = yaw + self.grasp_turn * np.pi / 2
            self.control.set_arm(self.reach_q)
            # from the axis (align) the brick is straight ahead: the last stretch straight at it
            return self.control.drive_to(s, self.target_xy(), c.standoff)
        if stage == "lift":
            if c.lift_speed > 0:  # straight up at lift_speed: the target rises step by step
                rise = min(c.lift, c.lift_speed * (s.time - self.lift_started))
                self.lift_q = self.control.lift_solution(s, self.grasp_yaw, rise, self.lift_from)
            self.control.set_arm(self.lift_q)
            self._watch_lift(s)
        if stage == "retreat":
            self.control.look_at(s, np.append(self.target_xy(), c.look_height))
        return self.control.stop()

    def choose_grasp(self, s: Sensors, point: npt.ArrayLike, yaw: float, turns: tuple[int, ...]
                     ) -> tuple[npt.NDArray[np.float64], float, int]:
        """The magnet's quarter turn above the plate: the one the arm reaches best
        (``MotionController.grasp_solution``). Returns (q, position error, k)."""
        return self.control.grasp_solution(s, point, yaw, turns)

    def _watch_lift(self, s: Sensors) -> None:
        if self.contact():
            self.contact_lost_since = None
            up = self.control.magnet_height(s) >= self.grip_height + self.cfg.lift_check
            self.up_since = (self.up_since if self.up_since is not None else s.time) if up else None
        else:
            self.up_since = None
            self.contact_lost_since = s.time if self.contact_lost_since is None else self.contact_lost_since

    # --- what differs between the strategies -------------------------------------------------
    def look_target(self, s: Sensors) -> npt.NDArray[np.float64]:
        raise NotImplementedError

    def grasp_target(self, s: Sensors) -> tuple[npt.NDArray[np.float64], float]:
        """The plate's centre (odometry frame) and the grasp yaw."""
        raise NotImplementedError

    # --- state, for the purity check ---------------------------------------------------------
    def state_digest(self) -> bytes:
        """A digest of all the state a guard could change: the marking, the policy's and the
        estimator's fields, the number of commands sent."""
        h = hashlib.blake2b(digest_size=16)
        e = self.estimator
        values = [tuple(sorted(self.net.marking.items())), self.reach_q, self.reach_err,
                  self.grasp_yaw, self.grasp_turn, self.grip_height, self.lift_q, self.lift_from, self.lift_started,
                  self.up_since, self.contact_lost_since,
                  self.attempts, self.reason, self.goal_xy, self.aligned, e.T_odom_brick, e.last_valid_t, tuple(e.recent),
                  e.running, len(e.tracker_s), len(e.valid), e.reinitialisations,
                  getattr(e, "target_id", None), getattr(e, "choices", None), getattr(e, "_target_last_seen", None),
                  getattr(e, "_taken_id", None), self.control.commands_sent,
                  getattr(self.control.robot, "commands_sent", None), len(self.log.t), len(self.net.log)]
        for v in values:
            h.update(v.tobytes() if isinstance(v, np.ndarray) else repr(v).encode())
        return h.digest()

    def outcome(self) -> dict[str, object]:
        """The end of the run as the strategy sees it."""
        return {"final_stage": self.stage(), "attempts": self.attempts, "reason": self.reason}
