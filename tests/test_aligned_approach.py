"""The aligned approach (StrategyConfig.align, used by the stockpile trials): the base comes in
along the target brick's length axis instead of straight at it from wherever it started, so
that its footprint stays in the brick's corridor between the neighbouring rows. Checked on a
kinematic unicycle (the commands integrated, the turn rate clipped at the base's 1.2 rad/s),
against the geometry of green seed 34, where the straight approach's front wheel pushed the
blue row 16 cm."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from brickfit.geometry import planar_transform, planar_yaw, wrap_angle
from brickfit.strategy.config import StrategyConfig
from brickfit.strategy.controller import MotionController, approach_waypoint, standoff_pose

DT = 1 / 30
MAX_TURN = 1.2  # rad/s, the simulated base's limit (brickfit.sim.robot.BaseLimits)
# green seed 34: the target (the stacked green brick) 1.93 m ahead, 0.56 m right, turned 16 deg
TARGET = np.array([1.93, -0.56])
AXIS_YAW = np.radians(16.4)
AXIS = np.array([np.cos(AXIS_YAW), np.sin(AXIS_YAW)])
STANDOFF = 1.05 + 0.2  # the green stand-off and align_join: where the track stage waits
# The blue row's corridor: its near end 0.6 m along the axis from the target's centre (the
# rows are centred on one line), its nearest side 0.85 m across (towards +across) from the
# stacked green target; the base (wheels 0.38 m aside, corners 0.57 m from its centre) touches
# it when its centre is more than 0.85 - 0.38 across while less than 0.6 + 0.57 along.
BLUE_ALONG, BLUE_ACROSS = 0.6 + 0.57, 0.85 - 0.38


class Recorder:
    def __init__(self) -> None:
        self.command = (0.0, 0.0)

    def drive(self, speed: float, turn_rate: float) -> None:
        self.command = (speed, turn_rate)


def drive(step, cfg: StrategyConfig, seconds: float = 12.0) -> np.ndarray:
    """Integrates ``step(controller, sensors)`` from the origin facing +x; returns the path
    (x, y, yaw) per control step."""
    robot = Recorder()
    control = MotionController(robot, cfg)  # type: ignore[arg-type]
    x = y = yaw = 0.0
    path = []
    for _ in range(int(seconds / DT)):
        step(control, SimpleNamespace(T_odom_base=planar_transform(x, y, 0.0, yaw)))
        v, w = robot.command
        w = float(np.clip(w, -MAX_TURN, MAX_TURN))
        x, y, yaw = x + v * np.cos(yaw) * DT, y + v * np.sin(yaw) * DT, wrap_angle(yaw + w * DT)
        path.append((x, y, yaw))
    return np.array(path)


def axis_offsets(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Along the axis (towards the robot's side) and across it, from the target."""
    rel = np.atleast_2d(xy) - TARGET
    return -(rel @ AXIS), rel @ np.array([-AXIS[1], AXIS[0]])


def test_along_across_is_signed_in_the_axis_frame():
    from brickfit.geometry import along_across

    assert along_across((1.0, 1.0), (0.0, 2.0), (1.5, 3.0)) == pytest.approx((2.0, -0.5))  # right of +y
    assert along_across((0.0, 0.0), (1.0, 0.0), (-1.0, 0.25)) == pytest.approx((-1.0, 0.25))


def test_the_standoff_pose_lies_on_the_axis_at_the_end_that_faces_the_base():
    goal, heading = standoff_pose((0.0, 0.0), TARGET, AXIS, 1.0)
    np.testing.assert_allclose(goal, TARGET - AXIS, atol=1e-12)
    assert heading == pytest.approx(AXIS_YAW)
    goal_flipped, heading_flipped = standoff_pose((0.0, 0.0), TARGET, -AXIS, 1.0)  # the axis's sign is free
    np.testing.assert_allclose(goal_flipped, goal, atol=1e-12)
    assert heading_flipped == pytest.approx(heading)
    behind, _ = standoff_pose((4.0, 0.0), TARGET, AXIS, 1.0)  # from beyond the brick: its other end
    np.testing.assert_allclose(behind, TARGET + AXIS, atol=1e-12)


def test_off_the_axis_the_base_steers_for_a_join_point_behind_the_standoff_on_it():
    cfg = StrategyConfig(align=True)
    point, remaining, on_axis = approach_waypoint((0.0, 0.0), TARGET, AXIS, 1.05, cfg)
    along, across = axis_offsets(point)
    assert not on_axis
    assert abs(across[0]) < 1e-9 and along[0] == pytest.approx(1.05 + cfg.align_join)
    assert remaining == pytest.approx(float(np.linalg.norm(point)) + cfg.align_join)
    # far back and off the axis: it joins at 45 degrees (as far along as it is across)
    far = TARGET - 3.0 * AXIS + 0.5 * np.array([-AXIS[1], AXIS[0]])
    point, _, on_axis = approach_waypoint(far, TARGET, AXIS, 1.05, cfg)
    assert not on_axis and axis_offsets(point)[0][0] == pytest.approx(3.0 - 0.5)
    # the band: 2 align_lateral wide align_join behind the stand-off, 1 at it
    behind = TARGET - (1.05 + cfg.align_join) * AXIS + 1.5 * cfg.align_lateral * np.array([-AXIS[1], AXIS[0]])
    assert approach_waypoint(behind, TARGET, AXIS, 1.05, cfg)[2]
    at = TARGET - 1.05 * AXIS + 1.5 * cfg.align_lateral * np.array([-AXIS[1], AXIS[0]])
    assert not approach_waypoint(at, TARGET, AXIS, 1.05, cfg)[2]


def test_a_base_past_the_standoff_backs_up_to_the_axis():
    cfg = StrategyConfig(align=True)
    robot = Recorder()
    near = TARGET - 0.8 * AXIS  # 0.25 m past a 1.05 m stand-off, facing the brick
    MotionController(robot, cfg).drive_to_pose(  # type: ignore[arg-type]
        SimpleNamespace(T_odom_base=planar_transform(near[0], near[1], 0.0, AXIS_YAW)), TARGET, AXIS, 1.05)
    assert robot.command[0] < 0
    path = drive(lambda c, s: c.drive_to_pose(s, TARGET, AXIS, 1.05), cfg, seconds=8.0)
    assert axis_offsets(path[-1, :2])[0][0] == pytest.approx(1.05, abs=0.04)  # from the origin, not stalled


def test_without_align_the_base_drives_straight_at_the_brick_as_before():
    from brickfit.strategy.grasp import GraspPolicy

    policy = GraspPolicy.__new__(GraspPolicy)  # only the driving's state: no net, no robot
    policy.cfg = StrategyConfig()
    policy.estimator = SimpleNamespace(T_odom_brick=planar_transform(TARGET[0], TARGET[1], 0.1, AXIS_YAW))
    s = SimpleNamespace(T_odom_base=planar_transform(0.1, 0.2, 0.0, 0.3))
    policy.sensors = s
    commands = []
    for drive_in in (True, False):
        robot = Recorder()
        policy.control = MotionController(robot, policy.cfg)  # type: ignore[arg-type]
        if drive_in:
            policy.drive_in(s, 1.5)  # type: ignore[arg-type]
        else:
            policy.control.drive_to(s, TARGET, 1.5)  # type: ignore[arg-type]
        commands.append(robot.command)
    assert commands[0] == commands[1] and commands[0][0] > 0


def test_the_reach_waits_for_the_base_on_the_axis():
    from brickfit.strategy.nonstop import NonstopPolicy

    policy = NonstopPolicy.__new__(NonstopPolicy)  # only the guard's state: no net, no robot
    policy.cfg = StrategyConfig(align=True, standoff=1.05, stop_distance=1.55)
    policy.estimator = SimpleNamespace(T_odom_brick=planar_transform(TARGET[0], TARGET[1], 0.1, AXIS_YAW),
                                       converged=lambda now, loose=False: True)
    policy.goal_xy = TARGET
    policy.aligned = True
    in_reach = policy._guards()["in_reach"]
    beside = TARGET - 1.3 * AXIS + 0.3 * np.array([-AXIS[1], AXIS[0]])  # near enough, 0.3 m off the axis
    policy.sensors = SimpleNamespace(T_odom_base=planar_transform(beside[0], beside[1], 0.0, AXIS_YAW), time=1.0)
    assert not in_reach(policy)
    on = TARGET - 1.3 * AXIS
    policy.sensors = SimpleNamespace(T_odom_base=planar_transform(on[0], on[1], 0.0, AXIS_YAW), time=1.0)
    assert in_reach(policy)
    policy.sensors = SimpleNamespace(T_odom_base=planar_transform(on[0], on[1], 0.0, AXIS_YAW + 0.6), time=1.0)
    assert not in_reach(policy)  # on the axis, but facing 34 deg away
    policy.cfg = StrategyConfig(standoff=1.05, stop_distance=1.55)
    policy.sensors = SimpleNamespace(T_odom_base=planar_transform(beside[0], beside[1], 0.0, AXIS_YAW), time=1.0)
    assert in_reach(policy)  # without align the axis does not matter


def test_only_an_oblique_approach_is_aligned():
    from brickfit.strategy.grasp import GraspPolicy

    def decided(base_yaw: float, brick_xy: np.ndarray, brick_yaw: float, cfg: StrategyConfig) -> object:
        policy = GraspPolicy.__new__(GraspPolicy)
        policy.cfg, policy.aligned = cfg, None
        T = planar_transform(brick_xy[0], brick_xy[1], 0.1, brick_yaw)
        policy.estimator = SimpleNamespace(T_odom_brick=T, update=lambda frame, time: None)
        policy.perceive(SimpleNamespace(frame=None, time=0.0, T_odom_base=planar_transform(0.0, 0.0, 0.0, base_yaw)))
        return policy.aligned

    align = StrategyConfig(align=True)
    assert decided(0.0, TARGET, AXIS_YAW, align) is True            # seed 34: 32 degrees off the axis
    assert decided(0.0, np.array([2.0, 0.1]), 0.05, align) is False  # nearly along it: straight
    assert decided(0.0, np.array([2.0, 0.1]), 0.05 + np.pi, align) is False  # the axis's sign is free
    assert decided(0.0, TARGET, AXIS_YAW, StrategyConfig()) is None  # without align: never decided


def test_the_aligned_settings_are_checked():
    with pytest.raises(ValueError, match="align: expected True or False"):
        StrategyConfig(align="yes")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="align_turn_only"):
        StrategyConfig(align_turn_only=0.0)
    with pytest.raises(ValueError, match="align_lookahead"):
        StrategyConfig(align_lookahead=0.0)
    with pytest.raises(ValueError, match="in_reach_margin"):  # it would wait outside in_reach for ever
        StrategyConfig(align=True, align_join=0.6)


def test_green_seed_34_is_picked_without_pushing_the_blue_row():
    """The trial itself (rendered, the multi-brick tracker, 2 % odometry drift): straight at
    the target, the front-left wheel pushed a blue brick 16 cm; aligned, no brick moves 2 cm."""
    from brickfit.trials import TrialConfig, run_trial

    record = run_trial(TrialConfig(seed=34, strategy="nonstop", scene="stockpile", colour="green",
                                   odometry_drift=0.02))
    assert record["success"], record["reason"]
    assert record["neighbours_max_moved_m"] < 0.02
    assert record["picked"]["named"]


def test_drive_to_turns_on_the_spot_beyond_turn_only_and_drives_as_before_within_it():
    """MotionController.drive_to's ``turn_only``: a target further aside than it is turned to on
    the spot (speed 0, turning towards it); nearer, the command is drive_to's without it."""
    sent = []
    robot = SimpleNamespace(drive=lambda v, w: sent.append((v, w)))
    control = MotionController(robot, StrategyConfig())  # type: ignore[arg-type]
    s = SimpleNamespace(T_odom_base=np.eye(4))
    turn_only = np.radians(20.0)
    for bearing_deg in (5.0, 15.0, 30.0, -60.0, 150.0):
        b = np.radians(bearing_deg)
        target = [2.0 * np.cos(b), 2.0 * np.sin(b)]
        control.drive_to(s, target, 0.5, 0.6)  # type: ignore[arg-type]
        control.drive_to(s, target, 0.5, 0.6, turn_only)  # type: ignore[arg-type]
        (v0, w0), (v1, w1) = sent[-2], sent[-1]
        assert w1 == w0 and np.sign(w1) == np.sign(bearing_deg)
        if abs(bearing_deg) > 20.0:
            assert v1 == 0.0 and (v0 > 0.0 or abs(bearing_deg) >= 90.0)
        else:
            assert v1 == v0 > 0.0
