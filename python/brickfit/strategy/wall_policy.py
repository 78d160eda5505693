"""The wall-building strategy (docs/wall.md): the nonstop grasp of one brick of the pattern's
next colour out of its stockpile, then carry, survey the wall's base, place, inspect, and the
next brick; the net is :func:`~brickfit.strategy.wall_net.wall_net`.

What the strategy knows: a **map** (the wall's base frame ``T_map_wall`` and where each
colour's stockpile lies, ``pile_xy_map``; the odometry frame is the map at the start, up to
the map's own error) and its sensors. Every survey of the base re-localises the map in the
odometry frame (``T_odom_map``), so the drift of the wheel odometry is reset at the wall on
every trip; the piles' priors follow.

The brick is placed relative to the base as seen at the stand-off, with the base stopped: the
survey and the placing share one standstill, so no odometry drift enters between them. The
grip's offset (where on the brick the magnet took it, and at which yaw) is taken from the
brick's last estimate before the grip; the magnet's pose at the slot is the slot's pose with
that offset undone.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Callable, Optional

import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.geometry import along_across, planar_transform, planar_yaw, wrap_angle
from brickfit.strategy.config import StrategyConfig
from brickfit.strategy.interface import RobotInterface, Sensors
from brickfit.strategy.nonstop import NonstopPolicy
from brickfit.strategy.petri import PetriNet
from brickfit.strategy.pile_perception import PileEstimator
from brickfit.strategy.wall_net import CARRYING_STAGES, WALL_STAGES, wall_net
from brickfit.strategy.wall_perception import (END_WINDOW, SEGMENT_LENGTH, SEGMENT_WIDTH, WallEstimator,
                                               held_outline, neighbour_points, neighbour_shift)

# m: a brick longer than this (blue) is carried, surveyed and placed with the long brick's care
LONG_BRICK = 1.0


def face_yaw(R: npt.ArrayLike) -> float:
    """The tool's yaw of a magnet face rotation ``R`` (kinematics.tool_rotation: the face's z
    axis is -(cos, sin) of the yaw)."""
    z = np.asarray(R)[:3, 2]
    return float(np.arctan2(-z[1], -z[0]))


WALL_FRAME_STAGES = ("search", "track", "reach", "descend", "sight", "survey", "inspect")
# The arm's rest posture (brickfit.sim.robot's start): after a placement the look posture faces
# the wall behind the robot, and solved from there as the base turns the IK runs into the first
# joint's limit (the camera then looks at the robot itself): the arm goes here first.
HOME_Q = (0.0, 1.2, -2.2, 0.0, 0.6, 0.0)


@dataclass(frozen=True)
class WallConfig:
    """The placing's settings (SI units); the grasp's are :class:`StrategyConfig`'s."""

    # m: the base stops this far from the brick to take out of a pile; the arena's piles lie
    # broadside to the robot (a brick's near face 0.1 m from its centre, whatever its length)
    pick_standoff: float = 0.9
    # m: a brick to pick lies this near its pile's prior, in the odometry frame at the brick's
    # start (not one laid, 5 m off): at 1.5 m the last red of a pile, 0.8 m beyond the prior's
    # nearest brick with the odometry's drift since the last survey on top, lay 1.53 m from it,
    # seen and valid for 100 s but never chosen, to the build's time out (seed 2 of session
    # 20's sweep, traced in session 21)
    pile_radius: float = 2.5
    approach_out: float = 1.4       # m: the approach point, this far out from the slot across the wall
    near_wall: float = 0.15         # m: at the approach point within this (a realignment's: twice this)
    place_standoff: float = 0.75    # m: base centre to slot centre when placing
    standoff_tolerance: float = 0.05  # m: the base this near its stand-off pose, or it realigns
    # m: a base that a survey finds further than this along the wall from its slot backs out,
    # goes to the approach point and comes in again from there (a survey that moved the estimate 1 m
    # along, after an 11 m search, sent the base straight at the slot from the side: it stood
    # along the wall, and the arm's reach from there knocked the laid brick away; a red, red
    # build, seed 0, in an experiment with the ground drawn lower, docs/wall.md); the first
    # survey of a build moves it up to about half a metre (the map's error), which the
    # straight realignment handles (at 0.25 m, going out more often, 0 of 2 builds were
    # complete that were with 0.6: docs/wall.md, session 18)
    realign_lateral: float = 0.6
    aim_tolerance: float = float(np.radians(8.0))  # the base's heading off the slot by at most this
    # the magnet in the base frame while carrying: ahead of the base, the arm stretched, the brick
    # clear of its links (over the base, at (0.3, 0, 1.0), the arm folds where the brick hangs; a
    # green brick was lost in transport there, build seed 1)
    carry: tuple[float, float, float] = (0.70, 0.0, 0.80)
    stow_speed: float = 0.3         # m/s, the magnet from the lift to the carry posture
    carry_speed: float = 0.6        # m/s with a brick
    carry_speed_long: float = 0.4   # m/s with a brick longer than 1 m (blue)
    # s: a look's frames are pooled from look_settle on once the arm is within look_tolerance
    # (rad, each joint) of its look posture, or from look_settle_max on whatever: pooled after a
    # fixed 0.6 s, the inspection's frames were taken with the camera still rising (from 0.23 m
    # to 0.59 m up), too near for the depth, and it missed the green bricks (layer without blue)
    look_settle: float = 0.6
    look_tolerance: float = 0.03
    look_settle_max: float = 2.5
    look_frames: int = 6            # frames pooled per look
    end_tries: int = 3              # surveys that must see the end before one without it is taken
    end_scan: float = 0.6           # m: the end is also looked for this far either side
    # surveys at one stand-off without a fit before the estimate as it stands is taken (the
    # last fitted survey's; unbounded, a survey that never fitted looped until the build's time
    # out: seeds 0 and 1 of the full layer, sessions 13-14)
    survey_max: int = 6
    # m: the look posture's eye out from the shoulder and above it with a brick longer than 1 m
    # (blue; StrategyConfig's eye_out and eye_up, 0.35 and 0.35, put a 1.2 m brick into the
    # robot's body and arm, which blocked the look)
    survey_eye_long: tuple[float, float] = (0.35, 0.55)
    # m: in a look posture the held brick's corners ahead of this (from the base's centre) or
    # higher than survey_above over the ground (the base's top is 0.35 m up)
    survey_front: float = 0.5
    survey_above: float = 0.5
    end_view: float = 2.2           # m: the slot this near an end of the segment: look at that end
    # m: the brick's bottom above its slot's surface before it is lowered: above the tops of the
    # laid bricks beside it (0.2 m), so that the move there (from the carry posture) does not
    # sweep the held brick through them (at 5 and 15 cm it knocked the previous brick away); at
    # 0.26 m some slots were out of the arm's reach (3.3 cm off, build seed 2)
    hover: float = 0.22
    lower_speed: float = 0.08       # m/s
    press: float = 0.003            # m: lowered this far below the slot's surface
    lower_timeout: float = 5.0      # s
    hover_timeout: float = 3.0      # s above the slot: then within hover_reach of it will do
    hover_reach: float = 0.05       # m
    carry_wrist_slack: float = 0.2  # rad past the wrist's limit a carry posture's half turn is taken to the limit
    set_down_tolerance: float = 0.004  # m: the magnet (encoders and the arm's model) this near its target to let go
    # IK solves in a row, each from the last one's angles, for the poses over the slot
    # (ArmKinematics.solve_ik's rounds: one, from the survey's posture, can stop centimetres off)
    ik_rounds: int = 8
    # look at the wall's base from the approach point before driving in (off: measured worse over
    # 10 seeds in session 19, docs/wall.md; off, the build is the one of commit 54203b4's sweep)
    sight: bool = False
    sight_facing: float = 0.35      # rad: the sight turns the base on the spot to face the slot within this first
    carry_first_max: float = 3.0    # s: after the sight the drive in waits at most this for the carry posture
    sight_into: float = 0.5         # m: the sight looks this far into the segment from its nearer end
    sight_max_angle: float = 0.35   # rad: a sight's correction turning the estimate further is not believed
    sight_max_offset: float = 0.6   # m: nor one shifting it further across
    load_clear: float = 0.02        # m: a long brick's look posture this clear of the arm and the base (kinematics.load_clearance)
    # rad: the wrist's last joint kept this far from its limits (+-3.1 rad) where a turn allows
    wrist_margin: float = 1.0
    # m: a laid neighbour (unless the inspection found it further than this off its slot) is
    # the position along's reference where the segment's end is not looked for (a blue brick
    # held: without it the position along was the odometry's since the last end seen, 8.5 cm
    # off in a green, blue build, seed 1; 1.3 cm with it); a shift beyond neighbour_max_shift
    # is not believed (the odometry's heading drift put the map 43 cm off along at a blue slot
    # after a trip to the piles, build seed 1 of the layer)
    neighbour_found: float = 0.05
    neighbour_max_shift: float = 0.5
    neighbour_along: bool = True
    leave_distance: float = 1.4    # m from the slot the base backs out to before it turns for the pile
    leave_stall: float = 2.0        # s without 2 cm more out: the backing out is given up
    home_time: float = 1.5          # s with the arm going to HOME_Q before a search
    release_time: float = 0.4       # s with the magnet off before the arm withdraws
    withdraw_rise: float = 0.12     # m straight up after the release
    # m: the magnet this far above its lowering command (the encoders and the arm's model): the
    # brick stands on something above its slot, so it is lifted back up and the base looked at
    # again (``blocked``). A blue brick lowered 32 cm short along the segment onto its red
    # neighbour pressed on it until the base was pushed and spun 98 deg, and it fell off the
    # wall, 2.1 m from its slot (build seed 6, docs/wall.md). Laid on its slot the magnet stops
    # ``press`` above its command.
    blocked_lag: float = 0.03
    # a brick's lowerings blocked at most this often: after that it is pressed down as before
    # (a green lowered onto a blue laid 43 cm off was blocked 4 times in a row, the survey giving
    # the same place each time, and the build's retries were gone: seed 1, commit 77a1e6d)
    blocked_max: int = 1
    rise_settle: float = 0.5        # s: the brick held up at least this long before the look again
    inspect_time: float = 0.7       # s of frames for the placement's check
    # m: the inspection's eye out from the shoulder and above it: the laid brick's top 0.9 m
    # away (StrategyConfig's look posture, 0.35 and 0.35, put it 0.5 m from the camera, the
    # depth's near limit: the inspection found the brick in 4 of 24 placements, 2 of those off)
    inspect_eye: tuple[float, float] = (0.3, 0.6)
    # a laid brick the inspection measures further than this off its slot (m in the ground
    # plane, or rad in yaw) is gripped again and placed again (``adjust``, one retry each);
    # bricks longer than 1 m are not (their wrist's range is planned for the carry only)
    adjust_position: float = 0.02
    adjust_yaw: float = float(np.radians(2.0))
    regrasp_gap: float = 0.08       # m: the magnet stops this far above the laid brick's plate before it descends
    regrip_time: float = 1.0        # s with the magnet on the plate before it counts as missed
    adjust_max: int = 1             # adjustments of one brick at most
    retries: int = 4                # in all, for the whole build


# m: a look posture is scored by how much of the segment this far either side of its target
# along the segment the held brick leaves in view (``_survey_q``), weighed STRETCH_WEIGHT
# against the share of the image the brick covers: scored without it (the same full-layer
# builds, seed 1), the green brick's survey saw 0.59 m of the near edge (0.6 needed) six times
# and the blue brick's look at its neighbour's end did not see it; with it both did
EDGE_STRETCH = 0.4
STRETCH_WEIGHT = 2.0
END_WIDEN = 2          # the end's scan widened at most this many end_scan steps (_end_widening)
INSPECT_VISIBLE = 0.3  # the inspection's tracker: a brick with less of its silhouette seen in its colour is occluded


@dataclass(frozen=True)
class BrickJob:
    """One brick of the plan: its colour and its slot in the wall frame."""

    colour: str
    T_wall_slot: npt.NDArray[np.float64]
    label: str = ""


@dataclass
class Placement:
    """What the strategy measured of one placed brick (its own view, not the truth)."""

    job: int
    colour: str
    survey: dict[str, Any]
    measured_error_m: Optional[float] = None
    measured_yaw_error_rad: Optional[float] = None
    adjusted: bool = False  # an adjustment (grip again, place again) began after this measurement


def carry_wrist(q6: float, now: float, limit: float, slack: float) -> float:
    """The carry posture's last joint angle nearest the wrist's angle ``now``: ``q6`` turned by
    any number of half turns (a brick held at its centre is the same turned by pi), within
    the joint's symmetric ``limit``, one up to ``slack`` past it taken to the limit."""
    options = [float(np.clip(v, -limit, limit)) for v in q6 + np.pi * np.arange(-2, 3) if abs(v) <= limit + slack]
    return min(options, key=lambda v: abs(v - now)) if options else float(np.clip(q6, -limit, limit))


class WallPolicy(NonstopPolicy):
    """Builds a wall of ``jobs`` (in laying order) with the nonstop grasp."""

    strategy = "nonstop"
    stages = WALL_STAGES

    def __init__(self, robot: RobotInterface, camera: brickfit.CameraIntrinsics, jobs: list[BrickJob],
                 T_map_wall: npt.ArrayLike, pile_xy_map: dict[str, tuple[float, float]],
                 config: Optional[StrategyConfig] = None, wall: Optional[WallConfig] = None,
                 check_guards: bool = False, T_odom_map: Optional[npt.ArrayLike] = None) -> None:
        if not jobs:
            raise ValueError("jobs: expected at least one brick to lay, got none")
        missing = sorted({j.colour for j in jobs} - set(pile_xy_map))
        if missing:
            raise ValueError(f"pile_xy_map: expected a stockpile for every colour of the jobs, missing {missing}")
        self.jobs = list(jobs)
        self.wall = wall if wall is not None else WallConfig()
        self.camera = camera
        self.T_map_wall = np.array(T_map_wall, dtype=np.float64)
        self.T_odom_map = np.eye(4) if T_odom_map is None else np.array(T_odom_map, dtype=np.float64)
        self.pile_xy_map = {c: np.asarray(xy, dtype=np.float64) for c, xy in pile_xy_map.items()}
        self.base_cfg = config if config is not None else StrategyConfig()
        self.job = -1
        self.wall_view = WallEstimator(camera, self.T_odom_map @ self.T_map_wall)
        self.grip_yaw = 0.0  # the brick's yaw less the magnet's at the grip (rad)
        self.place_yaw = 0.0
        self.place_turn = 0
        self.lower_started = 0.0
        self.look_phase = 0
        self.look_since = 0.0
        self.look_pooled = 0
        self.look_q: Optional[npt.NDArray[np.float64]] = None
        self.look_aimed: Optional[float] = None      # when the survey's look was aimed (_aimed)
        self.inspect_q: Optional[npt.NDArray[np.float64]] = None
        self.inspect_aimed: Optional[float] = None   # when the inspection's look was aimed
        self.T_magnet_brick = np.eye(4)
        self.survey_ok = False
        self.survey_tries = 0
        self.looks_here = 0
        self.placements: list[Placement] = []
        self.inspector: Any = None
        self.inspected_pose: Optional[npt.NDArray[np.float64]] = None
        self.carry_q: Optional[np.ndarray] = None
        self.stow_from: Optional[npt.NDArray[np.float64]] = None
        self.stow_started = 0.0
        self.stow_yaw = (0.0, 0.0)  # the tool's yaw at the lift's end and the turn to the carry's
        # the magnet's position and yaw at the carry posture (after the survey), and the turn to the place's yaw
        self.hover_from: Optional[npt.NDArray[np.float64]] = None
        self.hover_started = 0.0
        self.hover_arrived: Optional[float] = None  # when the straight line over the slot ended
        self.neighbour_pts: list[npt.NDArray[np.float64]] = []  # a laid neighbour's points over a survey
        self.carry_turn = 0
        # the adjustment: the laid brick's plate (odometry frame), the magnet's yaw there, when
        # the descent onto it began
        self.regrasp_point: Optional[npt.NDArray[np.float64]] = None
        self.regrasp_yaw = 0.0
        self.regrasp_descent: Optional[float] = None
        self.T_odom_regrasp_brick = np.eye(4)
        self.home_until = 0.0
        self.leave_xy: Optional[npt.NDArray[np.float64]] = None
        self.leave_best = (0.0, 0.0)  # the furthest the base has backed out from leave_xy (m), and when
        self.reapproach = False  # a realignment backs out, goes to the approach point and comes in from there (off_approach_line)
        self.came_out = False  # the base went out to the approach point since the stow (a realignment's way out)
        self.sight_done = True  # the sight from the approach point has looked (or is not wanted)
        self.sight_fit: Optional[dict[str, Any]] = None  # what it saw: the fit's record, and whether it was taken
        self.sight_facing_done = False  # the base turned to face the slot for the sight
        self.carry_first = False  # the drive in waits for the arm back in the carry posture (after the sight)
        self.rise_point = np.zeros(3)  # where a blocked brick's magnet goes up to (odometry frame)
        self.blocked_here = 0  # this brick's blocked lowerings
        first = jobs[0].colour
        super().__init__(robot, brickfit.Brick.mbzirc(first), self.pile_xy_map[first], camera,
                         self._config_for(brickfit.Brick.mbzirc(first)), check_guards, PileEstimator)

    # --- the net -----------------------------------------------------------------------------
    def make_net(self) -> PetriNet:
        return wall_net(len(self.jobs), self._guards(), self._actions(), self.wall.retries)

    def _config_for(self, brick: brickfit.Brick) -> StrategyConfig:
        standoff = self.wall.pick_standoff
        c = self.base_cfg
        return replace(c, standoff=standoff, lift_speed=c.lift_speed or 0.1,
                       stop_distance=max(c.stop_distance, standoff + c.observe_margin))

    # --- where things are, in the odometry frame ---------------------------------------------
    def T_odom_slot(self) -> npt.NDArray[np.float64]:
        return self.wall_view.T_odom_wall @ self.jobs[self.job].T_wall_slot

    def approach_xy(self) -> npt.NDArray[np.float64]:
        """Out from the slot across the wall (the wall frame's -y), approach_out from its near edge."""
        T = self.T_odom_slot()
        out = -self.wall_view.T_odom_wall[:2, 1]
        return T[:2, 3] + out * (self.wall.approach_out + float(self.jobs[self.job].T_wall_slot[1, 3]))

    def slot_distance(self) -> float:
        return float(np.linalg.norm(self.T_odom_slot()[:2, 3] - self.sensors.T_odom_base[:2, 3]))

    def slot_bearing(self) -> float:
        d = self.T_odom_slot()[:2, 3] - self.sensors.T_odom_base[:2, 3]
        return wrap_angle(float(np.arctan2(d[1], d[0])) - planar_yaw(self.sensors.T_odom_base))

    def at_approach(self, s: Sensors) -> bool:
        """Whether the base is within ``near_wall`` of the approach point."""
        return float(np.linalg.norm(self.approach_xy() - s.T_odom_base[:2, 3])) < self.wall.near_wall

    def off_approach_line(self, s: Sensors) -> bool:
        """Whether the base is further than ``realign_lateral`` along the wall from its slot."""
        along, _ = along_across(self.T_odom_slot()[:2, 3], self.wall_view.T_odom_wall[:2, 0], s.T_odom_base[:2, 3])
        return abs(along) > self.wall.realign_lateral

    def at_standoff(self) -> bool:
        return (abs(self.slot_distance() - self.wall.place_standoff) < self.wall.standoff_tolerance
                and abs(self.slot_bearing()) < self.wall.aim_tolerance)

    def _magnet_off_command(self) -> Optional[npt.NDArray[np.float64]]:
        """Where the magnet is (encoders and the arm's model) less where the last command puts
        it, in the base frame (m); None without a command or sensors."""
        if self.reach_q is None or self.sensors is None:
            return None
        kin = self.robot_kinematics()
        return kin.T_base_magnet(self.sensors.arm_q)[:3, 3] - kin.T_base_magnet(self.reach_q)[:3, 3]

    def magnet_error(self) -> float:
        """How far, in the ground plane, the magnet is from where the last command puts it (the
        brick on its slot stops it short in height)."""
        d = self._magnet_off_command()
        return np.inf if d is None else float(np.linalg.norm(d[:2]))

    def magnet_lag(self) -> float:
        """How far above where the last command puts it the magnet is (m): a lowered brick
        standing on something lags its command."""
        d = self._magnet_off_command()
        return 0.0 if d is None else float(d[2])

    # --- guards --------------------------------------------------------------------------------
    def _guards(self) -> dict[str, Callable[["WallPolicy"], bool]]:
        guards = super()._guards()
        w = self.wall
        guards.update({
            "next_brick": lambda p: True,
            "complete": lambda p: True,
            "lifted": guards["lifted"],
            "stowed_arm": lambda p: p.stow_share(p.sensors) >= 1.0 and p.control.settled(p.sensors, p.carry_q, 0.08),
            "near_wall": lambda p: p.at_approach(p.sensors),
            "sighted": lambda p: p.sight_done,
            # not while a realignment goes out to the approach point (its turn there can sweep
            # the slot's bearing at the stand-off's distance)
            "arrived": lambda p: p.at_standoff() and not p.reapproach,
            "surveyed": lambda p: p.survey_ok and p.at_standoff(),
            "realign": lambda p: p.survey_ok and not p.at_standoff(),
            # above the slot; after hover_timeout, near it will do (the lowering solves its
            # targets again on the way down, where the arm reaches better)
            "over_slot": lambda p: p.hover_share(p.sensors) >= 1.0 and p.control.settled(p.sensors, p.reach_q, p.cfg.grasp_tolerance) and (
                (p.reach_err < p.cfg.ik_tolerance and p.magnet_error() < 2 * w.set_down_tolerance)
                or (p.hover_arrived is not None and p.now - p.hover_arrived > w.hover_timeout
                    and p.reach_err < w.hover_reach and p.magnet_error() < 0.02)),
            "blocked": lambda p: p.blocked_here < w.blocked_max and p.magnet_lag() > w.blocked_lag,
            "risen": lambda p: p.in_stage_for() >= w.rise_settle and p.control.settled(p.sensors, p.reach_q, 0.05),
            "set_down": lambda p: p.now - p.lower_started > (w.hover + w.press) / w.lower_speed and (
                p.magnet_error() < w.set_down_tolerance or p.now - p.lower_started > w.lower_timeout),
            "let_go": lambda p: p.in_stage_for() >= w.release_time,
            "withdrawn": lambda p: p.in_stage_for() >= 0.8 and p.control.settled(p.sensors, p.reach_q, 0.1),
            # an adjustment needs a retry left (the net's pool): without one the placement stands
            "inspected": lambda p: p.inspected_enough() and not (
                p.wants_adjust() and p.net.marking.get("retries_left", 0) > 0),
            "adjust": lambda p: p.inspected_enough() and p.wants_adjust(),
            "regripped": lambda p: p.regrasp_descent is not None and (
                p.control.magnet_height(p.sensors) < p.regrasp_point[2] + 0.005  # type: ignore[index]
                or p.now - p.regrasp_descent > w.regrasp_gap / w.lower_speed + 1.0),
            "reattached": lambda p: p.contact(),
            "regrip_missed": lambda p: not p.contact() and p.in_stage_for() > w.regrip_time,
            "recovered": lambda p: p.in_stage_for() >= p.cfg.retreat_time,
            "recovered_away": lambda p: p.in_stage_for() >= p.cfg.retreat_time,
        })
        for s in CARRYING_STAGES:
            guards[f"dropped_{s}"] = lambda p: p.contact_lost()
            guards[f"give_up_{s}"] = lambda p: p.contact_lost()
        return guards

    # --- actions -------------------------------------------------------------------------------
    def _actions(self) -> dict[str, Callable[["WallPolicy"], None]]:
        actions = super()._actions()
        attached = actions["attached"]

        def on_attached(p: "WallPolicy") -> None:
            attached(p)
            p._remember_grip(p.estimator.T_odom_brick, p.grasp_yaw)

        actions.update({
            "next_brick": lambda p: p._next_brick(),
            "complete": lambda p: setattr(p, "reason", ""),
            "attached": on_attached,
            "lifted": lambda p: p._start_stow(),
            "near_wall": lambda p: p._start_sight(),
            "arrived": lambda p: p._start_survey(),
            "realign": lambda p: p._start_realign(),
            "surveyed": lambda p: p._start_place(),
            "over_slot": lambda p: setattr(p, "lower_started", p.now),
            "blocked": lambda p: p._start_rise(),
            "risen": lambda p: p._start_survey(),
            "set_down": lambda p: p.control.set_magnet(False),
            "let_go": lambda p: p._start_withdraw(),
            "withdrawn": lambda p: p._start_inspect(),
            "inspected": lambda p: p._finish_inspect(),
            "adjust": lambda p: p._start_regrasp(),
            "regripped": lambda p: p.control.set_magnet(True),
            "reattached": lambda p: p._regripped(),
            "regrip_missed": lambda p: p._regrip_missed(),
            "recovered": lambda p: p._recovered(),
            "recovered_away": lambda p: p._recovered(),
        })
        for s in CARRYING_STAGES:
            actions[f"dropped_{s}"] = (lambda st: lambda p: p._retry(f"brick lost in {st}"))(s)
            actions[f"give_up_{s}"] = (lambda st: lambda p: p._give_up(f"brick lost in {st}, no retry left"))(s)
        return actions

    def _next_brick(self) -> None:
        self.job += 1
        self.reapproach = False
        job = self.jobs[self.job]
        self.brick = brickfit.Brick.mbzirc(job.colour)
        self.cfg = self._config_for(self.brick)
        self.control.cfg = self.cfg
        self.estimator = PileEstimator(self.camera, self.brick, self.cfg)
        xy = self.pile_xy_map[job.colour]
        self.goal_xy = (self.T_odom_map @ np.array([xy[0], xy[1], 0.0, 1.0]))[:2]
        self.estimator.region = (self.goal_xy.copy(), self.wall.pile_radius)
        self._start_reach()
        self.grip_yaw = 0.0
        self.home_until = self.now + self.wall.home_time
        self.blocked_here = 0

    def _start_realign(self) -> None:
        """A survey found the base off its stand-off: straight in again, or (off the approach
        line, :meth:`off_approach_line`) backing out first, then out to the approach point and
        in from there."""
        self.reapproach = self.off_approach_line(self.sensors)
        if self.reapproach:
            self.leave_xy = self.T_odom_slot()[:2, 3].copy()
            self.leave_best = (0.0, self.now)

    def _back_out(self, s: Sensors, max_speed: Optional[float] = None) -> Optional[float]:
        """Backs the base straight out from ``leave_xy`` (facing it) to ``leave_distance``;
        returns the commanded speed, or None (and ``leave_xy`` cleared) once it is out, or once
        it has got no further out for ``leave_stall`` (backing into a brick knocked off the
        wall, build seed 2 of the full layer stood 350 s there)."""
        assert self.leave_xy is not None
        w = self.wall
        out = float(np.linalg.norm(self.leave_xy - s.T_odom_base[:2, 3]))
        if out > self.leave_best[0] + 0.02:
            self.leave_best = (out, s.time)
        if out < w.leave_distance - 0.05 and s.time - self.leave_best[1] < w.leave_stall:
            return self.control.drive_to(s, self.leave_xy, w.leave_distance, max_speed)
        self.leave_xy = None
        return None

    def _recovered(self) -> None:
        self.estimator.restart()
        self.home_until = self.now + self.wall.home_time

    def _remember_grip(self, T_odom_brick: npt.NDArray[np.float64], tool_yaw: float) -> None:
        """The brick in the magnet's frame, from its pose ``T_odom_brick`` at the grip (the
        pick's last estimate, or the inspection's for an adjustment), and the brick's yaw less
        the tool's ``tool_yaw``."""
        s = self.sensors
        T_odom_magnet = s.T_odom_base @ self.robot_kinematics().T_base_magnet(s.arm_q)
        self.T_magnet_brick = np.linalg.inv(T_odom_magnet) @ T_odom_brick
        self.grip_yaw = wrap_angle(planar_yaw(T_odom_brick) - tool_yaw)

    def stow_share(self, s: Sensors) -> float:
        """How far along its straight line the stow's target is (1: at the carry posture)."""
        if self.stow_from is None:
            return 1.0
        goal = (s.T_odom_base @ np.array([*self.wall.carry, 1.0]))[:3]
        span = float(np.linalg.norm(goal - self.stow_from))
        return 1.0 if span < 1e-6 else min(1.0, self.wall.stow_speed * (s.time - self.stow_started) / span)

    def _carry_yaw(self, s: Sensors) -> float:
        """The magnet's yaw that puts the held brick's long axis across the base."""
        return planar_yaw(s.T_odom_base) + np.pi / 2 - self.grip_yaw

    def _carry_solution(self, s: Sensors) -> npt.NDArray[np.float64]:
        """The carry posture, the brick's long axis across the base: reached along a straight
        line from where the lift ended (at ``stow_speed``, solved each step), so the brick
        leaves the pile without swinging through its neighbours or the robot; a brick longer
        than 1 m turns with it the way ``_wrist_turn`` chose."""
        Tb = s.T_odom_base
        goal = (Tb @ np.array([*self.wall.carry, 1.0]))[:3]
        start = self.stow_from if self.stow_from is not None else goal
        share = self.stow_share(s)
        if self.long_brick:
            yaw = self.stow_yaw[0] + share * self.stow_yaw[1]
        else:  # the carry's yaw at once (turned on the way, a red brick's pile was knocked apart)
            yaw = self._carry_yaw(s) + self.carry_turn * np.pi
        q, _ = self.robot_kinematics().solve_ik(Tb, s.arm_q, start + share * (goal - start), yaw=yaw)
        return q

    def robot_kinematics(self) -> Any:
        return self.control.robot.kinematics

    @property
    def long_brick(self) -> bool:
        """Whether the brick held (or to pick) is longer than LONG_BRICK (blue)."""
        return self.brick.length > LONG_BRICK

    def _tool_yaw(self, T_odom_base: npt.NDArray[np.float64], q: npt.ArrayLike) -> float:
        """The tool's yaw at joint angles ``q``, as ``_magnet_target`` gives it."""
        return face_yaw(T_odom_base @ self.robot_kinematics().T_base_magnet(q))

    def _magnet_yaw(self, s: Sensors) -> float:
        """The tool's yaw now (encoders and the arm's model)."""
        return self._tool_yaw(s.T_odom_base, s.arm_q)

    def _wrist_turn(self, T_odom_base: npt.NDArray[np.float64], q: npt.ArrayLike, targets: list[float]
                    ) -> tuple[int, float, float]:
        """Of the tool yaws ``targets`` (the same brick pose turned by pi), the one to turn to
        from joint angles ``q``: the turn (rad, signed) and the wrist's last joint's angle at
        its end. That joint turns the tool about its axis within +-3.1 rad, so a turn that the
        shorter way takes it past its limit goes the other way; of the targets, the one that
        keeps the joint ``wrist_margin`` from its limits with the least turn (else the one with
        the most margin). Carried at the limit, a blue brick could not be laid (the IK stopped
        there 8 cm off the slot); turned the long way round over the pile, it caught the arm.
        A brick up to 1 m long turns the shorter way whatever the limit (the IK stops a few
        degrees short there): turned the long way round, a red brick swept its pile's top
        layer apart. Returns (index, turn, joint angle)."""
        q = np.asarray(q, dtype=np.float64)
        yaw_now = self._tool_yaw(T_odom_base, q)
        dq = np.zeros(6)
        dq[5] = 0.05
        sign = 1.0 if wrap_angle(self._tool_yaw(T_odom_base, q + dq) - yaw_now) > 0 else -1.0  # the yaw per q6
        limit = float(self.robot_kinematics().arm_upper[5])
        options = []
        for k, target in enumerate(targets):
            d = wrap_angle(target - yaw_now)
            q6 = q[5] + sign * d
            if not self.long_brick:  # a short brick: the shorter way (the IK stops at the limit)
                options.append((False, abs(d), k, float(d), float(np.clip(q6, -limit, limit))))
                continue
            if abs(q6) > limit:  # the other way round
                d -= np.sign(d) * 2 * np.pi
                q6 = q[5] + sign * d
            margin = limit - abs(q6)
            tight = margin < self.wall.wrist_margin
            options.append((tight, -margin if tight else abs(d), k, float(d), float(q6)))
        _, _, k, d, q6 = min(options)
        return k, d, q6

    def choose_grasp(self, s: Sensors, point: npt.ArrayLike, yaw: float, turns: tuple[int, ...]
                     ) -> tuple[npt.NDArray[np.float64], float, int]:
        """The magnet's quarter turn above the plate: of those the arm reaches (within the IK's
        tolerance), the one from which the stow turns the brick to across the base the least
        way with the wrist's last joint clear of its limits (``_wrist_turn``; then the survey's
        rolls and the place keep clear of them too); else the one reached best."""
        solved = [self.control.grasp_solution(s, point, yaw, (k,)) for k in turns]
        good = [x for x in solved if x[1] <= self.cfg.ik_tolerance]
        if len(turns) == 1 or not good or self.estimator.T_odom_brick is None or not self.long_brick:
            return min(solved, key=lambda x: x[1])
        brick_yaw = planar_yaw(self.estimator.T_odom_brick)

        def stow_turn(x: tuple[npt.NDArray[np.float64], float, int]) -> tuple[bool, float]:
            grip_yaw = wrap_angle(brick_yaw - (yaw + x[2] * np.pi / 2))
            carry = planar_yaw(s.T_odom_base) + np.pi / 2 - grip_yaw
            _, d, q6 = self._wrist_turn(s.T_odom_base, x[0], [carry, carry + np.pi])
            limit = float(self.robot_kinematics().arm_upper[5])
            return (limit - max(abs(q6), abs(x[0][5])) < self.wall.wrist_margin, abs(d))

        return min(good, key=stow_turn)

    def _start_stow(self) -> None:
        s = self.sensors
        self.stow_from = self.control.magnet_position(s)
        self.stow_started = self.now
        self.carry_turn, turn, _ = self._wrist_turn(s.T_odom_base, s.arm_q, [self._carry_yaw(s) + k * np.pi for k in (0, 1)])
        self.stow_yaw = (self._magnet_yaw(s), turn)
        self.carry_q = self._carry_solution(s)
        # a realignment's way out is over (a brick dropped during it: the search backed out from
        # the slot, leave_xy, and this brick is new)
        self.reapproach = self.came_out = False

    def _start_survey(self, first: bool = True) -> None:
        if first:
            self.looks_here = 0
            self.reapproach = False
        self.wall_view.start_survey()
        self.neighbour_pts = []
        self.look_phase, self.look_since, self.look_pooled, self.look_q = 0, self.now, 0, None
        self.look_aimed = None
        self.survey_ok = False

    def _start_sight(self) -> None:
        """At the approach point: one look at the wall's base before the drive in
        (:meth:`_sight_target`). The odometry over a trip from the pile
        leaves the estimate 0.2-0.4 m and up to 10 deg off (0.01 rad of heading drift a metre
        driven and 1 % on turns); driven in on it, the base stood 0.54 m from a slot it
        took for 0.75 m away, 23 deg off the wall's normal, and its corner pushed the laid green
        brick beside it 5 cm and 10 deg (build seed 5, docs/wall.md)."""
        self.sight_fit = None
        self.sight_done = not self.wall.sight
        if self.sight_done:
            return
        self.wall_view.start_survey()
        self.looks_here = 0
        self.sight_facing_done = False
        self.look_since, self.look_pooled, self.look_q, self.look_aimed = self.now, 0, None, None

    def _sight_turn(self, s: Sensors) -> Optional[float]:
        """Turns the base on the spot to face the slot within ``sight_facing`` before the
        sight's look (returns the command; None once facing it): the transport ends facing
        wherever it came from, and a look posture 2.2 rad round on the first joint swung the
        held red brick into the chassis and tore it off the magnet (build seed 3, commit
        4e1edfb). The drive in then needs no turn."""
        if self.sight_done or self.sight_facing_done:
            return None
        if abs(self.slot_bearing()) > self.wall.sight_facing:
            self.control.set_arm(self.carry_q)
            return self.control.drive_to(s, self.T_odom_slot()[:2, 3], 0.0, None, 0.0)
        self.sight_facing_done = True
        self.look_since = self.now
        return None

    def _sight_target(self) -> npt.NDArray[np.float64]:
        """``sight_into`` into the segment from the end the survey looks for (its near edge,
        the end in view whatever the slot: rendered from the approach point, the estimate off
        up to 0.4 m along, 0.2 m across and 8 deg, 16 of 16 seeds fitted and saw the end, by
        hand; looking at the end itself, the edge's stretch was too short in 3 of 12), or,
        with no end looked for (a blue brick), the slot's stretch of the edge the survey fits."""
        x, _ = self._slot_and_end()
        end = self._end_wanted()
        if end is not None:
            x = end + (self.wall.sight_into if end == 0.0 else -self.wall.sight_into)
        return (self.wall_view.T_odom_wall @ np.array([x, self._edge_y(), 0.0, 1.0]))[:3]

    def _sight_step(self, s: Sensors) -> None:
        """The sight's look (as one of the survey's, ``_survey_q``), then a fit of the edge
        for the estimate's yaw and offset across, and its position along from the end where
        it is seen within ``END_WINDOW`` (else kept: the last survey's, carried by the
        odometry); a fit turning the estimate more than ``sight_max_angle`` or shifting it
        more than ``sight_max_offset`` across is not taken. The survey at the stand-off then
        measures all three as before, from an estimate near the truth."""
        if self.sight_done:
            return
        self._pool_look(s, self._sight_target())
        if self.look_pooled < self.wall.look_frames:
            return
        prior, last = self.wall_view.T_odom_wall.copy(), dict(self.wall_view.last_fit)
        fitted = self.wall_view.fit(self._end_wanted(), self._edge())
        fit = dict(self.wall_view.last_fit)
        taken = bool(fitted and abs(float(fit["angle_rad"])) <= self.wall.sight_max_angle  # type: ignore[arg-type]
                     and abs(float(fit["offset_m"])) <= self.wall.sight_max_offset)  # type: ignore[arg-type]
        if taken:
            self._relocalise_map()
        else:
            self.wall_view.T_odom_wall, self.wall_view.last_fit = prior, last
        self.sight_fit = dict(fit, taken=taken)
        self.sight_done, self.carry_first = True, True
        self.look_q, self.look_aimed = None, None
        if not self.long_brick and self.carry_q is not None:
            self._carry_wrist_near()  # back to the carry posture for the drive in, as after a survey

    def _relocalise_map(self) -> None:
        """The map in the odometry frame from the wall's estimate (the piles' priors follow)."""
        self.T_odom_map = self.wall_view.T_odom_wall @ np.linalg.inv(self.T_map_wall)

    def _slot_and_end(self) -> tuple[float, float]:
        """The slot's x along the segment (wall frame) and the segment's end nearer it."""
        x = float(self.jobs[self.job].T_wall_slot[0, 3])
        return x, (0.0 if x < SEGMENT_LENGTH / 2 else SEGMENT_LENGTH)

    def _end_wanted(self) -> Optional[float]:
        """The end of the segment the survey must see (its x in the wall frame), or None: the
        slot farther than ``end_view`` from both ends, or a brick longer than 1 m held (blue:
        the look postures towards an end 1-2 m aside turn a 1.2 m brick into the robot's body
        and arm, and it caught them; its survey looks only at the slot's stretch of the edge,
        and the position along is the one the last survey that saw an end re-localised, or its
        laid neighbour's; looked for after a blocked lowering, the blue brick fell off the magnet
        in the survey twice, build seed 6, session 20)."""
        x, end = self._slot_and_end()
        return end if abs(x - end) <= self.wall.end_view and not self.long_brick else None

    def _neighbour(self) -> Optional[int]:
        """The job laid just before this one beside its slot (the same layer), unless the
        last inspection after its release (an adjustment's, after one) measured it further than
        ``neighbour_found`` off its slot (one that did not see it is no reason to distrust it:
        the inspection missed the green neighbour of the blue brick in a build, seed 1; but an
        unseen neighbour may be off, a quarter-turned one shifts its end by half its length
        less its width); else None."""
        j = self.job - 1
        if j < 0 or abs(self.jobs[j].T_wall_slot[2, 3] - self.jobs[self.job].T_wall_slot[2, 3]) > 0.05:
            return None
        last = [p.measured_error_m for p in self.placements if p.job == j][-1:]
        return j if not last or last[0] is None or last[0] < self.wall.neighbour_found else None

    def _survey_neighbour(self) -> Optional[tuple[BrickJob, int, brickfit.Brick]]:
        """The laid neighbour the survey places against (``neighbour_along``, :meth:`_neighbour`)
        where the segment's end is not looked for, or where a survey at this stand-off has
        already missed it (the end is still looked for, and taken when seen; a green brick
        whose three surveys missed the end was laid 32 cm off along from the odometry's
        estimate, build seed 3 of the full layer, beside a red laid 5 mm off): its job, the
        side of it that faces the slot (+1: its larger x) and its brick; else None."""
        looked = self._end_wanted() is None or self.looks_here >= 1
        nb = self._neighbour() if self.wall.neighbour_along and looked else None
        if nb is None:
            return None
        other = self.jobs[nb]
        side = 1 if other.T_wall_slot[0, 3] < self.jobs[self.job].T_wall_slot[0, 3] else -1
        return other, side, brickfit.Brick.mbzirc(other.colour)

    def _along_from_neighbour(self) -> bool:
        """The position along the segment from the laid neighbour's facing end (its points
        pooled over the survey; :func:`~brickfit.strategy.wall_perception.neighbour_shift`),
        where the survey could not look for the segment's end or missed it: the brick is placed
        relative to the brick that is really there, ``SLOT_GAP`` from it as the slots are.
        Returns whether it did (the neighbour's end seen, the shift believed)."""
        neighbour = self._survey_neighbour()
        if neighbour is None or not self.neighbour_pts:
            return False
        other, side, brick = neighbour
        shift = neighbour_shift(np.concatenate(self.neighbour_pts), self.wall_view.T_odom_wall, other.T_wall_slot,
                                brick.length, side, brick.height, self.wall.neighbour_max_shift)
        self.wall_view.last_fit["neighbour_shift_m"] = shift
        if shift is not None and abs(shift) < self.wall.neighbour_max_shift:
            self.wall_view.T_odom_wall = self.wall_view.T_odom_wall @ planar_transform(shift, 0.0, 0.0, 0.0)
            return True
        return False

    def _edge(self) -> str:
        """The segment's long edge the survey fits: the near one, or with a brick longer than
        1 m held the far one (from the placing stand-off the held blue brick hides the near)."""
        return "far" if self.long_brick else "near"

    def _edge_y(self) -> float:
        return 0.0 if self._edge() == "near" else SEGMENT_WIDTH

    def _look_targets(self) -> list[npt.NDArray[np.float64]]:
        """Where the survey aims the camera (odometry frame): the nearer end of the segment
        when it must be seen (``_end_wanted``), where the estimate has it and ``end_scan`` either
        side, further after surveys that missed it (``_end_offsets``; looks outside the segment
        only up to 0.4 m beyond its estimated end, and ``end_scan`` further each widening: the
        odometry's drift over a trip can put the end half a metre off, after a long one a metre);
        else the slot's
        stretch of the edge it fits (``_edge``: the near one, the far one with a blue brick).
        With the end in view the slot's stretch is not looked at: the near edge there lies 0.55
        m ahead of the base's centre, under the look posture's eye, and the looks at it saw the
        robot's own body and a ragged strip of the plate beside it, points 0-4 cm inside the
        edge that put the fit 1.5-2 cm off across at the slot (builds seeds 0-1); the end's
        looks see 1.2 m of the edge, straight (the line's yaw within 0.1 deg). With a laid
        neighbour to place against (:meth:`_survey_neighbour`: without the end, or after a
        survey that missed it), also the neighbour's end that faces the slot."""
        x, _ = self._slot_and_end()
        end = self._end_wanted()
        targets = []
        if end is not None:
            beyond = 0.4 + self._end_extra()  # past the segment's ends, as estimated
            for d in self._end_offsets():
                if -beyond <= end + d <= SEGMENT_LENGTH + beyond:
                    targets.append(self.wall_view.T_odom_wall @ np.array([end + d, 0.0, 0.0, 1.0]))
        if end is None:
            targets.append(self.wall_view.T_odom_wall @ np.array([x, self._edge_y(), 0.0, 1.0]))
        neighbour = self._survey_neighbour()
        if neighbour is not None:  # the laid neighbour's end that faces the slot, at mid-height
            other, side, brick = neighbour
            targets.append(self.wall_view.T_odom_wall @ other.T_wall_slot
                           @ np.array([side * brick.length / 2, 0.0, 0.0, 1.0]))
        return [t[:3] for t in targets]

    def _end_widening(self) -> int:
        """How many ``end_scan`` steps further either side this survey looks for the end: one
        more with each survey at this stand-off before it (each missed the end, or fitted no
        edge at all), up to END_WIDEN (the odometry
        since the last end seen put it 1 m off along after an 11 m search, and the three looks
        0.6 m apart missed it three times: the brick was laid 0.98 m off its slot, the
        inspection measuring it 6 mm off against the same wrong estimate; docs/wall.md)."""
        return min(self.looks_here, END_WIDEN)

    def _end_extra(self) -> float:
        """How much further (m) this survey's looks and its window for the end reach: the
        widening in ``end_scan`` steps."""
        return self._end_widening() * self.wall.end_scan

    def _end_offsets(self) -> list[float]:
        """Where along, from the end's estimate, the survey looks for it (m): there, then
        ``end_scan`` either side, and further each widening; only there in the first survey
        after a sight that saw the end (:meth:`sight_saw_end`)."""
        if self.looks_here == 0 and self.sight_saw_end():
            return [0.0]  # the end where the sight saw it, from the approach point a few seconds before
        scan = self.wall.end_scan
        return [0.0] + [sign * k * scan for k in range(1, 2 + self._end_widening()) for sign in (1.0, -1.0)]

    def sight_saw_end(self) -> bool:
        """Whether this brick's sight was taken with the segment's end seen."""
        f = self.sight_fit
        return bool(f is not None and f.get("taken") and f.get("end_seen") is not None)

    def _survey_q(self, s: Sensors, target: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """A look posture for ``target`` with the brick on the magnet out of its way: the
        camera looks along the tool axis, so the held brick is always in the lower part of its
        view. Of the postures aiming the camera at, or up to 20 degrees below, the target and
        rolled about the tool axis in eighths of a turn, the one whose image shows the target
        clear of the brick (the brick's corners projected by the kinematic model) and the brick
        clear of the robot (ahead of ``survey_front`` or above ``survey_above``) and the wrist's last joint clear of
        its limits (``wrist_margin``), with the most of the segment's stretch through the target
        (``EDGE_STRETCH`` either side) clear of the brick and the least of the image covered;
        the n-th survey at one stand-off takes the n-th of the rolls' best postures, by score,
        among those with no penalty (else those in view, else the best)."""
        kin, Tb = self.robot_kinematics(), s.T_odom_base
        shoulder = Tb[:3, :3] @ np.asarray(self.cfg.shoulder) + Tb[:3, 3]
        d = target - shoulder
        d_h = d[:2] / max(np.linalg.norm(d[:2]), 1e-6)
        out, up = self.wall.survey_eye_long if self.long_brick else (self.cfg.eye_out, self.cfg.eye_up)
        eye = shoulder + np.array([out * d_h[0], out * d_h[1], up])
        ray = target - eye
        dist_h, elev = float(np.linalg.norm(ray[:2])), float(np.arctan2(ray[2], np.linalg.norm(ray[:2])))
        half = np.array([self.brick.length, self.brick.width, self.brick.height]) / 2
        corners = np.array([[sx * half[0], sy * half[1], sz * half[2], 1.0]
                            for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]).T
        cam = self.camera
        # the stretch of the segment through the target, along it (EDGE_STRETCH)
        along = self.wall_view.T_odom_wall[:3, 0]
        stretch = np.array([[*(target + d * along), 1.0] for d in np.linspace(-EDGE_STRETCH, EDGE_STRETCH, 9)]).T
        best: dict[int, tuple[float, npt.NDArray[np.float64]]] = {}  # per roll, its best posture
        start_clear = self._load_clearance(s.arm_q) if self.long_brick else 0.0  # where the held brick starts
        for below in np.radians([0.0, 8.0, 14.0, 20.0]):
            e = elev - below
            axis = np.array([d_h[0] * np.cos(e), d_h[1] * np.cos(e), np.sin(e)])
            for roll, yaw in enumerate(np.arange(8) * np.pi / 4):
                q, _ = kin.solve_ik(Tb, s.arm_q, eye, tool_axis=axis, yaw=float(yaw))
                T_cam_odom = np.linalg.inv(Tb @ kin.T_base_camera(q))
                brick = T_cam_odom @ Tb @ kin.T_base_magnet(q) @ self.T_magnet_brick @ corners
                t = T_cam_odom @ np.append(target, 1.0)
                if t[2] < 0.1 or np.any(brick[2] < 0.02):
                    continue
                u, v = cam.fx * t[0] / t[2] + cam.cx, cam.fy * t[1] / t[2] + cam.cy
                bu, bv = cam.fx * brick[0] / brick[2] + cam.cx, cam.fy * brick[1] / brick[2] + cam.cy
                lo_u, hi_u = np.clip([bu.min(), bu.max()], 0, cam.width)
                lo_v, hi_v = np.clip([bv.min(), bv.max()], 0, cam.height)
                covered = (hi_u - lo_u) * (hi_v - lo_v) / (cam.width * cam.height)
                margin = 40
                inside = margin <= u < cam.width - margin and margin <= v < cam.height - margin
                clear = not (lo_u - margin <= u <= hi_u + margin and lo_v - margin <= v <= hi_v + margin)
                # the held brick ahead of the base's front or above it, and above the ground: a
                # 1.2 m brick turned into the robot caught its body and arm, which blocked the look
                in_base = kin.T_base_magnet(q) @ self.T_magnet_brick @ corners
                height = (Tb @ in_base)[2]
                clash = bool(np.any((in_base[0] < self.wall.survey_front) & (height < self.wall.survey_above))
                             or np.any(height < 0.05))
                # and (a long brick) the wrist's last joint clear of its limits, and the brick
                # clear of the arm there and on the way
                tight = self.long_brick and (float(kin.arm_upper[5]) - abs(q[5]) < self.wall.wrist_margin
                                             or not self._load_path_clear(s.arm_q, q, start_clear))
                # the share of the stretch in the image and clear of the brick's box
                st = T_cam_odom @ stretch
                eu, ev = cam.fx * st[0] / np.maximum(st[2], 1e-6) + cam.cx, cam.fy * st[1] / np.maximum(st[2], 1e-6) + cam.cy
                seen = ((st[2] > 0.1) & (eu >= 0) & (eu < cam.width) & (ev >= 0) & (ev < cam.height)
                        & ~((eu >= lo_u) & (eu <= hi_u) & (ev >= lo_v) & (ev <= hi_v)))
                score = (covered + STRETCH_WEIGHT * (1.0 - float(np.mean(seen))) + (0.0 if inside and clear else 10.0)
                         + (5.0 if clash or tight else 0.0))
                if roll not in best or score < best[roll][0]:
                    best[roll] = (score, q)
        if not best:
            return kin.solve_ik(Tb, s.arm_q, eye, tool_axis=ray)[0]
        # a survey looked at again from the same stand-off takes the next roll's best: the same
        # posture again saw the same (the held brick over the segment's end, three surveys in a
        # row: a green brick, build seed 1)
        ranked = sorted(best.values(), key=lambda x: x[0])
        good = [x for x in ranked if x[0] < 5.0] or [x for x in ranked if x[0] < 10.0] or ranked[:1]
        return good[self.looks_here % len(good)][1]

    def _held_outline(self, s: Sensors) -> Optional[npt.NDArray[np.float64]]:
        """The held brick's box in this frame's image (pixels; :func:`held_outline`), from the
        encoders and the grip (``T_magnet_brick``)."""
        if s.frame is None:
            return None
        T_odom_brick = s.T_odom_base @ self.robot_kinematics().T_base_magnet(s.arm_q) @ self.T_magnet_brick
        return held_outline(np.linalg.inv(s.frame.T_odom_camera) @ T_odom_brick,
                            (self.brick.length, self.brick.width, self.brick.height), self.camera)

    def _load_clearance(self, q: npt.ArrayLike) -> float:
        """The held brick's clearance from the arm's first three links and the base at ``q``
        (m; :meth:`ArmKinematics.load_clearance`)."""
        return self.robot_kinematics().load_clearance(
            q, self.T_magnet_brick, (self.brick.length, self.brick.width, self.brick.height),
            links=("arm_link1", "arm_link2", "arm_link3", "base"))

    def _load_path_clear(self, q_from: npt.ArrayLike, q_to: npt.ArrayLike, start_clear: float,
                         samples: int = 6) -> bool:
        """Whether the held brick stays clear of the arm's links and the base on the way from
        ``q_from`` (where its clearance is ``start_clear``, :meth:`_load_clearance`) to ``q_to``
        (each joint at its top speed, as the position control moves it) and by ``load_clear``
        at the end (on the way no closer than where it starts, where that is already in
        contact: the carry posture can leave the brick against the upper arm): a 1.2 m brick
        rolled to a look posture about the tool axis swept into the upper arm, the roll stood
        blocked 0.5-2.3 rad short and the camera saw only the brick's plate, six surveys in a
        row (build seed 6, docs/wall.md)."""
        if self._load_clearance(q_to) < self.wall.load_clear:
            return False
        floor = min(0.0, start_clear) - 0.01
        speed = self.robot_kinematics().arm_max_speed
        a, b = np.asarray(q_from, dtype=np.float64), np.asarray(q_to, dtype=np.float64)
        d = b - a
        duration = float(np.max(np.abs(d) / speed))
        for t in np.linspace(0.0, duration, samples + 1)[1:-1]:
            if self._load_clearance(a + np.sign(d) * np.minimum(np.abs(d), speed * t)) < floor:
                return False
        return True

    def _pool_look(self, s: Sensors, target: npt.NDArray[np.float64]) -> bool:
        """One step of a look at ``target`` (odometry frame): its posture chosen once
        (:meth:`_survey_q`), the arm sent there, and once it is aimed (:meth:`_aimed`) this
        step's frame pooled by the wall's estimator. Returns whether a frame was pooled."""
        if self.look_q is None:
            self.look_q = self._survey_q(s, target)
        self.control.set_arm(self.look_q)
        self.look_aimed = self._aimed(s, self.look_q, self.look_since, self.look_aimed)
        if self.look_aimed is None or s.frame is None:
            return False
        self.wall_view.observe(s.frame)
        self.look_pooled += 1
        return True

    def _survey_step(self, s: Sensors) -> None:
        targets = self._look_targets()
        if self.look_phase >= len(targets):
            return
        pooled = self._pool_look(s, targets[self.look_phase])
        if self.look_aimed is None:
            return
        if pooled:
            neighbour = self._survey_neighbour()
            if neighbour is not None:
                # the held brick left out where it has the neighbour's colour (else the colour
                # leaves it out, and its outline, from the grip's estimate, cut a blue brick's
                # green neighbour short: blues laid 14 and 43 cm off, commit 77a1e6d)
                hide = self._held_outline(s) if neighbour[2].name == self.brick.name else None
                self.neighbour_pts.append(neighbour_points(s.frame, self.camera, neighbour[2], hide))  # type: ignore[arg-type]
        if self.look_pooled >= self.wall.look_frames:
            self.look_phase += 1
            self.look_since, self.look_pooled, self.look_q, self.look_aimed = s.time, 0, None, None
            if self.look_phase == len(targets):
                wanted = self._end_wanted()
                fitted = self.wall_view.fit(wanted, self._edge(), END_WINDOW + self._end_extra())
                self.survey_tries += 1
                self.looks_here += 1
                end_missing = wanted is not None and self.wall_view.last_fit.get("end_seen") is None
                # with the end missed, the laid neighbour's end, when seen, gives the position along
                placed_along = fitted and (wanted is None or end_missing) and self._along_from_neighbour()
                if fitted and end_missing and not placed_along and self.looks_here < self.wall.end_tries:
                    fitted = False  # the position along would be the prior's: look again
                if fitted:
                    self._relocalise_map()
                    self.survey_ok = True
                elif self.looks_here >= self.wall.survey_max:
                    # the estimate as it stands (the last fit's, carried by the odometry
                    # since; the map's prior before the first): an unbounded survey looped to
                    # the build's time out
                    self.wall_view.last_fit = dict(self.wall_view.last_fit, unfitted_surveys=self.looks_here)
                    self._relocalise_map()
                    self.survey_ok = True
                else:  # look again
                    self._start_survey(first=False)

    def _magnet_target(self, height: float, k: int) -> tuple[npt.NDArray[np.float64], float]:
        """Where the magnet goes with the brick ``height`` m above its slot's surface, laid along
        the slot turned by ``k`` half turns (the same brick either way): the slot's pose with
        the grip undone (the brick as the magnet holds it, ``T_magnet_brick``), pointing down.
        Returns (position in the odometry frame, the tool's yaw)."""
        T = self.T_odom_slot().copy()
        T[2, 3] += height
        T_odom_magnet = T @ planar_transform(0.0, 0.0, 0.0, k * np.pi) @ np.linalg.inv(self.T_magnet_brick)
        return T_odom_magnet[:3, 3], face_yaw(T_odom_magnet)

    def hover_share(self, s: Sensors) -> float:
        """How far along its straight line the move over the slot is (1: above the slot; 0
        while the arm goes back to the carry posture first)."""
        if self.hover_from is None:
            return 0.0
        goal, _ = self._magnet_target(self.wall.hover, self.place_turn)
        span = float(np.linalg.norm(goal - self.hover_from[:3]))
        return 1.0 if span < 1e-6 else min(1.0, self.wall.stow_speed * (s.time - self.hover_started) / span)

    def _place_pose(self, s: Sensors, height: float, share: float = 1.0) -> tuple[npt.NDArray[np.float64], float, float]:
        """Joint angles with the brick ``height`` m above its slot's surface (``place_turn``'s
        half turn), or ``share`` of the way there along a straight line, the yaw turning with
        it, from the carry posture (``hover_from``), solved from the arm's
        angles now: a long brick turned in one solve from the survey's posture swept through
        the robot (the IK's answer turned the wrist 2.7 rad, and a blue brick stuck on the base
        and the arm). Returns (q, error, yaw)."""
        p, yaw = self._magnet_target(height, self.place_turn)
        if share < 1.0 and self.hover_from is not None:
            p = self.hover_from[:3] + share * (p - self.hover_from[:3])
            # the turn _wrist_turn chose, then the target's own yaw (the same, up to whole turns)
            yaw = self.hover_from[3] + share * self.hover_from[4]
        q, err = self.robot_kinematics().solve_ik(s.T_odom_base, s.arm_q, p, yaw=yaw, rounds=self.wall.ik_rounds)
        return q, err, yaw

    def _start_place(self) -> None:
        survey: dict[str, Any] = dict(self.wall_view.last_fit)
        if self.sight_fit is not None:
            survey["sight"] = self.sight_fit
        self.placements.append(Placement(self.job, self.jobs[self.job].colour, survey))
        # first back to the carry posture (the brick across the base, clear of the robot, the
        # wrist mid-range): from a look posture straight over the slot, a blue brick left along
        # the base's heading swept into the base
        self.hover_from, self.hover_arrived = None, None
        if not self.long_brick and self.carry_q is not None:
            # the carry posture with its last joint half a turn the other way (the same brick
            # turned by pi) when that is nearer the wrist as the survey left it: the stow's was
            # 3.9 rad away after a survey, and the turn back to it stuck (a red brick, seed 1
            # of the layer without blue, to the time out). Not solved again from the survey's
            # posture: the IK seeded there put the arm elsewhere and the brick was dropped.
            # Every half turn (the brick is the same turned by pi), one just past the joint's
            # limit taken to the limit (the carry's yaw a few degrees off does not matter; the
            # move over the slot turns to the place's yaw): build seed 3 of the full layer left
            # the wrist at its limit, 3.10 rad, the carry's -3.10 (3.18 turned by 2 pi) was
            # out of reach that way, and the turn to 0.04 swept the held green brick into the
            # arm's third link (188 N), where it stood to the time out.
            self._carry_wrist_near()
        self.reach_q, self.reach_err = self.carry_q, np.inf

    def _carry_wrist_near(self) -> None:
        """The carry posture's last joint the half turn nearest the wrist as a look left it
        (:func:`carry_wrist`; after the survey, and after the sight)."""
        assert self.carry_q is not None and self.sensors is not None
        q = self.carry_q.copy()
        q[5] = carry_wrist(float(q[5]), float(self.sensors.arm_q[5]), float(self.robot_kinematics().arm_upper[5]),
                           self.wall.carry_wrist_slack)
        self.carry_q = q

    def _start_hover(self, s: Sensors) -> None:
        """From the carry posture, the straight line over the slot (``_place_pose``)."""
        # the half turn is chosen once (re-chosen each step, two near-equal ones made the arm swing
        # between them and never settle over the slot)
        targets = [self._magnet_target(self.wall.hover, k) for k in (0, 1)]
        k, turn, _ = self._wrist_turn(s.T_odom_base, s.arm_q, [yaw for _, yaw in targets])
        # the other half turn when the arm reaches the slot only that way (the magnet off the
        # brick's centre puts the two targets apart along the slot)
        errors = [self.robot_kinematics().solve_ik(s.T_odom_base, s.arm_q, p, yaw=yaw, rounds=self.wall.ik_rounds)[1]
                  for p, yaw in targets]
        yaw_now = self._magnet_yaw(s)
        if errors[k] > self.cfg.ik_tolerance and errors[1 - k] <= self.cfg.ik_tolerance:
            k, turn = 1 - k, wrap_angle(targets[1 - k][1] - yaw_now)
        self.place_turn = k
        self.hover_from = np.array([*self.control.magnet_position(s), yaw_now, turn])
        self.hover_started = s.time

    def _start_rise(self) -> None:
        """The blocked brick straight back up by the hover's height (``blocked``), to be
        surveyed again (a red or green brick's survey looks for the segment's end)."""
        s = self.sensors
        self.reason = "lowering blocked above the slot: up again, the base looked at again"
        self.blocked_here += 1
        # the hover's height above where it stands (the hover's above the slot left it on its
        # neighbour, and the survey's first look posture dragged it across it and turned the
        # laid brick 16 deg)
        self.rise_point = self.control.magnet_position(s) + [0.0, 0.0, self.wall.hover]

    def _start_withdraw(self) -> None:
        s = self.sensors
        p = self.control.magnet_position(s) + [0.0, 0.0, self.wall.withdraw_rise]
        self.reach_q, _ = self.robot_kinematics().solve_ik(s.T_odom_base, s.arm_q, p, yaw=self.place_yaw,
                                                           rounds=self.wall.ik_rounds)

    def _aimed(self, s: Sensors, q: Optional[npt.NDArray[np.float64]], since: float, aimed: Optional[float]
               ) -> Optional[float]:
        """When a look commanded at ``since`` towards joint angles ``q`` was aimed: ``aimed``
        if it already was, now once ``look_settle`` has passed and the arm is within
        ``look_tolerance`` of ``q`` or ``look_settle_max`` has passed, else None."""
        if aimed is not None:
            return aimed
        return s.time if self._aim_due(s, q, s.time - since, self.wall.look_tolerance) else None

    def _aim_due(self, s: Sensors, q: Optional[npt.NDArray[np.float64]], elapsed: float, tolerance: float,
                 lead: float = 0.0) -> bool:
        """Whether a look ``elapsed`` s old towards ``q`` is aimed: ``look_settle`` passed and
        the arm within ``tolerance`` of ``q``, or ``look_settle_max`` passed (each less ``lead``)."""
        w = self.wall
        return elapsed >= w.look_settle - lead and (self.control.settled(s, q, tolerance)
                                                     or elapsed >= w.look_settle_max - lead)

    def inspected_enough(self) -> bool:
        """Whether the inspection has had ``inspect_time`` of frames since its look was aimed."""
        return self.inspect_aimed is not None and self.now - self.inspect_aimed >= self.wall.inspect_time

    def _start_inspect(self) -> None:
        # from above the brick's steel plate covers most of a laid brick's top (PLATE_SHARE 0.8
        # of its length and width), so a third of its silhouette in its colour is a brick in
        # plain view, not an occluded one (with the tracker's default 0.75, 3 laid red bricks of
        # 7 stayed "occluded", never valid: build seed 1; with 0.3 some of their frames gave a
        # valid track when replayed, the sweeps' inspections still missed 3 of 4 reds there)
        self.inspector = brickfit.MultiTracker(self.camera, bricks=[self.brick],
                                               config=brickfit.MultiConfig(occluded_below=INSPECT_VISIBLE))
        self.inspected_pose = None
        self.inspect_q, self.inspect_aimed = None, None

    def _inspected_error(self) -> Optional[tuple[float, float]]:
        """The inspected brick off its slot: (m in the ground plane, |yaw| rad modulo a half
        turn), or None when the inspection did not see it."""
        if self.inspected_pose is None:
            return None
        T_slot = self.T_odom_slot()
        d = wrap_angle(planar_yaw(self.inspected_pose) - planar_yaw(T_slot))
        return (float(np.linalg.norm(self.inspected_pose[:2, 3] - T_slot[:2, 3])),
                float(abs(wrap_angle(2 * d) / 2)))

    def _finish_inspect(self) -> None:
        self.leave_xy = self.T_odom_slot()[:2, 3].copy()
        self.leave_best = (0.0, self.now)
        error = self._inspected_error()
        if error is not None:
            self.placements[-1].measured_error_m, self.placements[-1].measured_yaw_error_rad = error
        self.inspector = None

    def wants_adjust(self) -> bool:
        """Whether the brick just laid is to be gripped again and placed again: the inspection
        saw it further off its slot than ``adjust_position`` or ``adjust_yaw``
        (:meth:`_inspected_error`), a brick up to 1 m long. The retries' pool is the net's."""
        error = self._inspected_error()
        if error is None or self.long_brick:
            return False
        if sum(p.adjusted for p in self.placements if p.job == self.job) >= self.wall.adjust_max:
            return False
        return error[0] > self.wall.adjust_position or error[1] > self.wall.adjust_yaw

    def _start_regrasp(self) -> None:
        """The adjustment begins: the placement as measured is kept (``adjusted``), the magnet's
        target is the laid brick's plate (its top face's centre where the inspection saw it),
        the yaw of the four quarter turns the arm reaches best."""
        self._finish_inspect()
        self.placements[-1].adjusted = True
        s, T = self.sensors, self.inspected_pose
        assert T is not None
        self.regrasp_point = (T @ np.array([0.0, 0.0, self.brick.height / 2, 1.0]))[:3]
        _, _, k = self.control.grasp_solution(s, self.regrasp_point + [0.0, 0.0, self.wall.regrasp_gap],
                                              planar_yaw(T))
        self.regrasp_yaw = wrap_angle(planar_yaw(T) + k * np.pi / 2)
        self.regrasp_descent = None
        self.T_odom_regrasp_brick = T.copy()

    def _regripped(self) -> None:
        """The laid brick is on the magnet again: its pose in the magnet's frame from the
        inspection's, the carry posture's turn for it, and the place again, straight from here
        to above its slot (not back to the carry posture first: the brick stays clear of its
        neighbours, going up as it goes over)."""
        s = self.sensors
        self.up_since = self.contact_lost_since = None  # the lift's watch starts afresh (as _start_lift's)
        self._remember_grip(self.T_odom_regrasp_brick, self._magnet_yaw(s))
        self.carry_turn, _, _ = self._wrist_turn(s.T_odom_base, s.arm_q, [self._carry_yaw(s) + k * np.pi for k in (0, 1)])
        self.carry_q = self._carry_solution(s)
        self._start_place()
        self._start_hover(s)

    def _regrip_missed(self) -> None:
        """No contact on the laid brick's plate: the magnet off, the arm up, and the brick
        looked at again (its measurement a new placement record: the one before keeps its
        ``adjusted``, the adjustment began after it)."""
        self.control.set_magnet(False)
        self._start_withdraw()
        self.placements.append(Placement(self.job, self.jobs[self.job].colour, dict(self.wall_view.last_fit)))

    def _regrasp_step(self, s: Sensors) -> None:
        """Over the laid brick's plate ``regrasp_gap`` up, then down at ``lower_speed`` to
        ``press`` below it (the magnet is switched on at the plate: ``regripped``)."""
        assert self.regrasp_point is not None
        w = self.wall
        if self.regrasp_descent is None:
            height = w.regrasp_gap
        else:
            height = max(-w.press, w.regrasp_gap - w.lower_speed * (s.time - self.regrasp_descent))
        q, err = self.robot_kinematics().solve_ik(s.T_odom_base, s.arm_q, self.regrasp_point + [0.0, 0.0, height],
                                                 yaw=self.regrasp_yaw, rounds=w.ik_rounds)
        self.reach_q, self.reach_err = q, err
        self.control.set_arm(q)
        if self.regrasp_descent is None and self.control.settled(s, q, self.cfg.hover_tolerance):
            self.regrasp_descent = s.time

    # --- the control step ----------------------------------------------------------------------
    def perceive(self, s: Sensors) -> None:
        """The pile's estimator takes the frame only while picking (the survey and the
        inspection read theirs in their stages' activities)."""
        if self.stage() in ("search", "track", "reach", "descend"):
            self.estimator.update(s.frame, s.time)

    def wants_frame(self) -> bool:
        """As the grasp's (:meth:`GraspPolicy.wants_frame`) while picking; in the survey and the
        inspection only once the look is about to be aimed (:meth:`_aimed`, a step's lead and
        twice the tolerance: this is asked before the step): the frames before it are not read,
        and a frame rendered with its noise is most of a step's cost."""
        stage = self.stage()
        lead = 0.1  # s, a few control steps
        if stage in ("sight", "survey", "inspect"):
            since, q, aimed = ((self.look_since, self.look_q, self.look_aimed) if stage in ("sight", "survey")
                               else (self.now - self.in_stage_for(), self.inspect_q, self.inspect_aimed))
            if aimed is not None or self.sensors is None:
                return aimed is not None
            return self._aim_due(self.sensors, q, self.now - since, 2 * self.wall.look_tolerance, lead)
        return stage in WALL_FRAME_STAGES and self.estimator.running

    def _activity(self, stage: str, s: Sensors) -> float:
        w = self.wall
        if stage in ("select", "built", "failed"):
            return self.control.stop()
        if stage in ("stow", "transport", "align"):
            if stage == "stow" or self.carry_q is None:
                self.carry_q = self._carry_solution(s)
            self.control.set_arm(self.carry_q)
            self._watch_lift(s)
            if stage == "stow":
                return self.control.stop()
            speed = w.carry_speed_long if self.long_brick else w.carry_speed
            if stage == "align" and self.reapproach:
                # first straight back from the slot, facing it (turned on the spot from a
                # stand-off along the wall, 0.3 m from the base's edge, the base swept the laid
                # row 12 cm along: build seed 2 of the full layer), then towards the approach
                # point, turning on the spot before it drives, and in from within twice
                # near_wall of it (the base turning on the spot drifts a few cm: it circled an
                # approach point 0.3-0.6 m away, 0.2 m from it, and never came within near_wall)
                if self.leave_xy is not None:
                    out = self._back_out(s, speed)
                    if out is not None:
                        return out
                if float(np.linalg.norm(self.approach_xy() - s.T_odom_base[:2, 3])) < 2 * w.near_wall:
                    self.reapproach, self.came_out = False, True
                else:
                    return self.control.drive_to(s, self.approach_xy(), 0.0, speed, self.cfg.align_turn_only)
            if stage == "transport":
                return self.control.drive_to(s, self.approach_xy(), 0.0, speed)
            # after going out to the approach point, turning on the spot first when the slot
            # lies more than align_turn_only aside (facing away, the base driving on while it
            # turned came in 25 deg off the wall's normal); not on the way in from the
            # transport (turning first there, the base came in on other headings and a blue
            # brick's turn over its slot, 2.6 rad, stuck: build seed 1)
            if self.carry_first:
                # the arm back from the sight's look posture before the base moves: swung back
                # while the base drove off, the brick was torn off the magnet twice in one
                # build's align (seed 3, the sight's first sweep)
                if not self.control.settled(s, self.carry_q, 0.08) and self.in_stage_for() < w.carry_first_max:
                    return self.control.stop()
                self.carry_first = False
            turn_only = self.cfg.align_turn_only if self.came_out else None
            return self.control.drive_to(s, self.T_odom_slot()[:2, 3], w.place_standoff, speed, turn_only)
        if stage == "sight":
            self._watch_lift(s)
            turn = self._sight_turn(s)
            if turn is not None:
                return turn
            self._sight_step(s)
            return self.control.stop()
        if stage == "survey":
            self._watch_lift(s)
            self._survey_step(s)
            return self.control.stop()
        if stage in ("place_hover", "lower"):
            self._watch_lift(s)
            height = w.hover if stage == "place_hover" else max(-w.press, w.hover - w.lower_speed
                                                                 * (s.time - self.lower_started))
            if stage == "place_hover" and self.hover_from is None:
                if not self.control.settled(s, self.carry_q, 0.08):
                    self.control.set_arm(self.carry_q)
                    return self.control.stop()
                self._start_hover(s)
            share = self.hover_share(s) if stage == "place_hover" else 1.0
            if share >= 1.0 and self.hover_arrived is None:
                self.hover_arrived = s.time
            self.reach_q, self.reach_err, self.place_yaw = self._place_pose(s, height, share)
            self.control.set_arm(self.reach_q)
            return self.control.stop()
        if stage in ("regrasp", "regrip"):
            self._regrasp_step(s)
            return self.control.stop()
        if stage == "rise":
            # solved again each step: pressed on its neighbour the arm had tipped the base up,
            # and a posture solved once was the same height again as the base settled back
            self._watch_lift(s)
            self.reach_q, _ = self.robot_kinematics().solve_ik(s.T_odom_base, s.arm_q, self.rise_point,
                                                               yaw=self.place_yaw, rounds=self.wall.ik_rounds)
            self.control.set_arm(self.reach_q)
            return self.control.stop()
        if stage in ("release", "withdraw"):
            if stage == "withdraw" and self.reach_q is not None:
                self.control.set_arm(self.reach_q)
            return self.control.stop()
        if stage == "inspect":
            self.inspect_q = self.control.look_at(s, self.T_odom_slot()[:3, 3], w.inspect_eye)
            self.inspect_aimed = self._aimed(s, self.inspect_q, s.time - self.in_stage_for(), self.inspect_aimed)
            if s.frame is not None and self.inspector is not None and self.inspect_aimed is not None:
                tracks = self.inspector.update(s.frame.rgb, s.frame.depth, s.frame.T_odom_camera, s.frame.stamp)
                target = self.T_odom_slot()[:3, 3]
                near = [t for t in tracks if t.valid and np.linalg.norm(t.T_world_brick[:2, 3] - target[:2]) < 0.15]
                if near:
                    self.inspected_pose = min(near, key=lambda t: np.linalg.norm(t.T_world_brick[:2, 3]
                                                                                  - target[:2])).T_world_brick.copy()
            return self.control.stop()
        if stage == "search" and self.leave_xy is not None:
            # first back straight out from the wall (turning on the spot beside the laid bricks,
            # the base knocked the one just laid 0.5 m away), the arm going home meanwhile
            self.control.set_arm(HOME_Q)
            speed = self._back_out(s)
            if speed is not None:
                return speed
            self.home_until = s.time + w.home_time
        if stage == "search" and s.time < self.home_until:
            self.control.set_arm(HOME_Q)
            return self.control.drive_to(s, self.target_xy(), self.cfg.standoff + self.cfg.observe_margin)
        if stage == "recover":
            self.control.look_at(s, np.append(self.goal_xy, self.cfg.look_height))
            return self.control.stop()
        return super()._activity(stage, s)

    # --- state, for the purity check -----------------------------------------------------------
    def state_digest(self) -> bytes:
        import hashlib

        h = hashlib.blake2b(super().state_digest(), digest_size=16)
        for v in (self.job, self.grip_yaw, self.place_yaw, self.place_turn, self.carry_turn, self.looks_here,
                  self.home_until, self.leave_xy, self.leave_best, self.reapproach, self.came_out, self.sight_done, self.sight_fit, self.carry_first, self.sight_facing_done, self.stow_from, self.stow_yaw, len(self.neighbour_pts), self.hover_from, self.hover_started, self.hover_arrived, self.stow_started, self.T_magnet_brick, self.lower_started, self.look_phase, self.look_since, self.look_aimed, self.inspect_aimed,
                  self.look_pooled, self.survey_ok, self.survey_tries, len(self.placements), self.carry_q,
                  self.wall_view.T_odom_wall, self.T_odom_map, self.inspected_pose,
                  self.regrasp_point, self.regrasp_yaw, self.regrasp_descent, self.T_odom_regrasp_brick,
                  repr([vars(p) for p in self.placements]), repr(self.wall_view.last_fit)):
            h.update(v.tobytes() if isinstance(v, np.ndarray) else repr(v).encode())
        return h.digest()

    def outcome(self) -> dict[str, object]:
        return {"final_stage": self.stage(), "attempts": self.attempts, "reason": self.reason,
                "jobs_started": self.job + 1}
