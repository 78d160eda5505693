"""The simulated robot: base driven through the physics, arm kinematics, the magnet."""

import numpy as np
import pybullet
import pytest

import brickfit
from brickfit.sim import BrickScene
from brickfit.sim.robot import MagnetTolerance, Robot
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
    # On the plate (pressed 3 mm into it): it holds, and the brick rises with the arm.
    q, _ = robot.solve_ik(top + [0, 0, -0.003], yaw=0.3)
    robot.set_arm(q)
    run(scene, 1.5)
    assert robot.magnet_on(brick) and robot.held == brick
    q, _ = robot.solve_ik(top + [0, 0, 0.25], yaw=0.3)
    robot.set_arm(q)
    run(scene, 2.5)
    assert scene.T_world_brick(brick)[2, 3] > red.height / 2 + 0.15
    robot.set_magnet(False)
    run(scene, 1.5)
    assert scene.T_world_brick(brick)[2, 3] == pytest.approx(red.height / 2, abs=0.02)
    assert robot.held is None and not robot.magnet_contact()


def test_contact_sensor_needs_the_plate_not_just_the_top_face(world):
    """The plate covers 80 % of the top face's length: the magnet pressed on the top face near
    its end touches the brick but not the plate."""
    scene, robot, brick, red = world
    T = scene.T_world_brick(brick)
    for along, expected in ((0.0, True), (0.5 * 0.8 * red.length / 2, True), (0.135, False)):
        point = (T @ [along, 0.0, red.height / 2 - 0.003, 1.0])[:3]
        for height in (0.06, 0.0):    # above it first, then down: the arm must not sweep the brick
            q, err = robot.solve_ik(point + [0, 0, height], yaw=0.3)
            assert err < 0.01
            robot.set_arm(q)
            run(scene, 1.5)
        touching = pybullet.getClosestPoints(robot.body, brick, 0.002, linkIndexA=robot.links["magnet"],
                                             physicsClientId=scene.client)
        assert touching, along  # the face is on the brick in every case
        assert robot.plate_contact(brick) is expected, along
        assert robot.magnet_contact() is expected
        lift, _ = robot.solve_ik(point + [0, 0, 0.08], yaw=0.3)  # off again before the next point
        robot.set_arm(lift)
        run(scene, 1.0)
        assert not robot.magnet_contact()


def test_a_switched_on_magnet_grips_when_it_touches_and_drops_a_load_beyond_its_force(world):
    scene, robot, brick, red = world
    robot.magnet_tolerance = MagnetTolerance(max_force=3.0)  # N: less than the 1 kg brick's weight
    top = scene.T_world_brick(brick)[:3, 3] + [0, 0, red.height / 2]
    robot.set_magnet(True)            # on before it touches
    assert robot.held is None
    for height in (0.06, -0.003):
        q, _ = robot.solve_ik(top + [0, 0, height], yaw=0.3)
        robot.set_arm(q)
        run(scene, 1.5, robot.update_magnet)
    assert robot.held == brick
    q, _ = robot.solve_ik(top + [0, 0, 0.25], yaw=0.3)
    robot.set_arm(q)
    run(scene, 2.0, robot.update_magnet)
    assert robot.held is None and robot.magnet_switched_on and not robot.magnet_contact()
    assert scene.T_world_brick(brick)[2, 3] < red.height / 2 + 0.05  # it stayed down (or fell back)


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


def test_the_held_load_clearance_sees_a_long_brick_rolled_into_the_arm():
    """ArmKinematics.load_clearance: a 1.2 m brick held across the tool axis (build seed 6's
    blue brick, its survey posture) overlaps the upper arm with the tool roll near 0 and is
    clear a quarter turn away; bad sizes are refused."""
    from brickfit.sim.kinematics import ArmKinematics

    kin = ArmKinematics()
    T_magnet_brick = np.array([[0.0, 0.0, -1.0, 0.1], [0.0, -1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0, 0, 0, 1.0]])
    q = np.array([0.014, 1.782, -1.276, 0.004, -1.713, 0.0])
    blue = (1.2, 0.2, 0.2)
    assert kin.load_clearance(q, T_magnet_brick, blue) < -0.1  # 0.145 m into the upper arm
    q[5] = -1.2
    assert kin.load_clearance(q, T_magnet_brick, blue) == pytest.approx(0.05)  # the margin: nothing within it
    q[5] = 0.0
    assert kin.load_clearance(q, T_magnet_brick, (0.3, 0.2, 0.2)) >= 0.0  # a red brick there is clear
    with pytest.raises(ValueError, match="size"):
        kin.load_clearance(q, T_magnet_brick, (1.2, 0.0, 0.2))
    kin.close()
