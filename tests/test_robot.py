"""The simulated robot: base driven through the physics, arm kinematics, the magnet."""

import numpy as np
import pybullet
import pytest

import brickfit
from brickfit.sim import BrickScene
from brickfit.sim.robot import Robot
from brickfit.sim.scene import brick_on_ground

DT = 1.0 / 240.0


def run(scene, seconds, before_step=None):
    for _ in range(int(round(seconds / DT))):
        if before_step:
            before_step()
        pybullet.stepSimulation(physicsClientId=scene.client)


@pytest.fixture()
def world():
    scene = BrickScene(renderer="tiny")
    pybullet.setTimeStep(DT, physicsClientId=scene.client)
    red = brickfit.Brick.mbzirc("red")
    brick = scene.add_brick(red, brick_on_ground(red, 0.95, 0.1, 0.3), plate=0.8)
    robot = Robot(scene)
    run(scene, 0.5)
    yield scene, robot, brick, red
    scene.close()


def test_base_drives_through_the_wheels_within_its_limits(world):
    scene, robot, _, _ = world
    start = robot.T_world_base()[:3, 3].copy()
    run(scene, 0.25, lambda: robot.drive(-3.0, 0.0, DT))      # asks for more than the limit
    assert robot.commanded[0] == pytest.approx(-0.25, abs=1e-6)  # 1 m/s^2 for 0.25 s
    run(scene, 2.0, lambda: robot.drive(-3.0, 0.0, DT))
    assert robot.commanded[0] == pytest.approx(-1.0)
    assert robot.base_speed() == pytest.approx(1.0, abs=0.1)
    moved = robot.T_world_base()[:3, 3] - start
    assert -2.2 < moved[0] < -1.3 and abs(moved[1]) < 0.1   # backwards, straight, ~1.6 m
    run(scene, 1.5, lambda: robot.stop(DT))
    assert robot.base_speed() < 0.05


def test_base_turns_by_skid_steering(world):
    scene, robot, _, _ = world
    run(scene, 2.0, lambda: robot.drive(0.0, 0.8, DT))
    T = robot.T_world_base()
    assert np.degrees(np.arctan2(T[1, 0], T[0, 0])) > 45.0


def test_arm_reaches_the_plate_and_not_beyond_its_reach(world):
    scene, robot, brick, red = world
    top = scene.T_world_brick(brick)[:3, 3] + [0, 0, red.height / 2]
    q, err = robot.solve_ik(top, yaw=0.3)
    assert err < 0.01
    assert np.all(q >= robot.arm_lower) and np.all(q <= robot.arm_upper)
    _, far = robot.solve_ik([2.0, 0.0, 0.2])
    assert far > 0.5


def test_magnet_does_not_grip_through_the_side(world):
    scene, robot, brick, red = world
    top = scene.T_world_brick(brick)[:3, 3] + [0, 0, red.height / 2]
    q, _ = robot.solve_ik(top + [0.0, -0.25, -0.1], tool_axis_world=(0.0, 1.0, 0.0))
    robot.set_arm(q)
    run(scene, 2.0)
    assert not robot.plate_contact(brick)
    assert not robot.magnet_on(brick) and robot.held is None


def test_magnet_holds_only_from_the_plate(world):
    scene, robot, brick, red = world
    top = scene.T_world_brick(brick)[:3, 3] + [0, 0, red.height / 2]
    # 5 cm above the plate: too far.
    q, _ = robot.solve_ik(top + [0, 0, 0.05], yaw=0.3)
    robot.set_arm(q)
    run(scene, 2.0)
    assert not robot.plate_contact(brick) and not robot.magnet_on(brick)
    # On the plate: it holds, and the brick rises with the arm.
    q, _ = robot.solve_ik(top + [0, 0, 0.005], yaw=0.3)
    robot.set_arm(q)
    run(scene, 1.5)
    assert robot.magnet_on(brick) and robot.held == brick
    q, _ = robot.solve_ik(top + [0, 0, 0.25], yaw=0.3)
    robot.set_arm(q)
    run(scene, 2.5)
    assert scene.T_world_brick(brick)[2, 3] > red.height / 2 + 0.15
    robot.magnet_off()
    run(scene, 1.5)
    assert scene.T_world_brick(brick)[2, 3] == pytest.approx(red.height / 2, abs=0.02)


def test_eye_in_hand_camera_sees_the_brick(world):
    scene, robot, brick, red = world
    from brickfit.sim import RgbdCamera

    # Point the tool (and the camera) at the brick from 0.6 m above it.
    top = scene.T_world_brick(brick)[:3, 3] + [0, 0, red.height / 2]
    q, _ = robot.solve_ik(top + [-0.25, 0.0, 0.45], tool_axis_world=(0.5, 0.0, -1.0))
    robot.set_arm(q, hold=True)
    camera = RgbdCamera(brickfit.CameraIntrinsics(), seed=0, renderer="tiny")
    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), red)
    for k in range(5):
        frame = camera.render(scene, robot.T_world_camera(), stamp=k / 30)
        est = tracker.update(frame.rgb, frame.depth, frame.T_world_camera, frame.stamp)
        assert est.valid, est.status
    # Seen steeply from above the sides show little: the same 2 cm bound as the edge-on views.
    assert brickfit.centre_error(est.pose, frame.T_camera_brick[brick]) < 0.02
