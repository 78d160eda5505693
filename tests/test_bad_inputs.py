"""Bad input raises ValueError naming the argument; frames without a usable brick give an
invalid estimate, never an exception or a crash."""

import numpy as np
import pytest

import brickfit
import brickfit.sim


@pytest.fixture()
def tracker(camera, red):
    return brickfit.Tracker(camera, red, mode="kf")


@pytest.mark.parametrize("rgb, message", [
    (np.zeros((480, 640, 3), np.float32), "rgb: expected a uint8 array of shape (480, 640, 3)"),
    (np.zeros((480, 640), np.uint8), "rgb"),
    (np.zeros((480, 640, 4), np.uint8), "rgb"),
    (np.zeros((240, 320, 3), np.uint8), "rgb: expected a uint8 (H, W, 3) image of 480x640 pixels, got a uint8 (H, W, 3) image of 240x320"),
    (np.zeros((0, 0, 3), np.uint8), "rgb"),
    ([[0, 0, 0]], "rgb: expected"),
])
def test_wrong_rgb(tracker, rgb, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        tracker.update(rgb, np.ones((480, 640), np.float32))


@pytest.mark.parametrize("depth", [np.ones((480, 640), np.float64), np.ones((480, 640), np.uint16),
                                   np.ones((480, 641), np.float32), np.ones((480, 640, 1), np.float32)])
def test_wrong_depth(tracker, depth):
    # Of the wrong kind, the binding says so in numpy's terms; of the wrong size, the core.
    with pytest.raises(ValueError, match=r"depth: expected a float32 (array of shape|\(H, W\) image of 480x640)"):
        tracker.update(np.zeros((480, 640, 3), np.uint8), depth)


@pytest.mark.parametrize("T, message", [
    (np.eye(3), r"T_world_camera: expected a \(4, 4\)"),
    (np.full((4, 4), np.nan), "T_world_camera: expected finite values"),
    (np.diag([2.0, 1.0, 1.0, 1.0]), "T_world_camera: expected a rigid transform"),
    (np.diag([-1.0, 1.0, 1.0, 1.0]), "T_world_camera: expected a rigid transform"),
])
def test_wrong_camera_pose(tracker, T, message):
    with pytest.raises(ValueError, match=message):
        tracker.update(np.zeros((480, 640, 3), np.uint8), np.ones((480, 640), np.float32), T)


def test_stamps_must_not_go_back(tracker):
    rgb, depth = np.zeros((480, 640, 3), np.uint8), np.ones((480, 640), np.float32)
    tracker.update(rgb, depth, stamp=1.0)
    with pytest.raises(ValueError, match="stamp"):
        tracker.update(rgb, depth, stamp=0.5)
    with pytest.raises(ValueError, match="stamp"):
        tracker.update(rgb, depth, stamp=float("nan"))


@pytest.mark.parametrize("kwargs, name", [({"fx": -1.0}, "fx"), ({"fy": float("nan")}, "fy"),
                                          ({"width": 0}, "width"), ({"cx": float("inf")}, "cx")])
def test_wrong_intrinsics(kwargs, name):
    with pytest.raises(ValueError, match=f"CameraIntrinsics.{name}"):
        brickfit.CameraIntrinsics(**kwargs)


def test_wrong_names_and_options(camera, red):
    with pytest.raises(ValueError, match="colour: expected one of"):
        brickfit.Brick.mbzirc("purple")
    with pytest.raises(ValueError, match="mode: expected one of"):
        brickfit.Tracker(camera, red, mode="fast")
    with pytest.raises(ValueError, match="unknown option 'max_rmss'"):
        brickfit.TrackerConfig(max_rmss=0.1)
    with pytest.raises(ValueError, match="min_inlier_ratio"):
        brickfit.Tracker(camera, red, config=brickfit.TrackerConfig(min_inlier_ratio=2.0))
    with pytest.raises(ValueError, match="max_iterations"):
        brickfit.Tracker(camera, red, config=brickfit.TrackerConfig(icp=brickfit.IcpConfig(max_iterations=0)))
    with pytest.raises(ValueError, match="Brick.length"):
        brickfit.Brick("b", -0.3, 0.2, 0.2, 1.0, brickfit.HsvRange(0, 10))
    with pytest.raises(ValueError, match="HsvRange.hue_max"):
        brickfit.HsvRange(0, 200)


def test_frame_without_brick_is_invalid(tracker):
    est = tracker.update(np.full((480, 640, 3), 90, np.uint8), np.ones((480, 640), np.float32))
    assert not est.valid and est.status == "no_brick"
    assert est.pixel_count == 0


def test_all_nan_and_all_zero_depth_are_invalid(tracker, one_frame):
    frame, _ = one_frame
    for depth in (np.full((480, 640), np.nan, np.float32), np.zeros((480, 640), np.float32),
                  np.full((480, 640), np.inf, np.float32)):
        est = tracker.update(frame.rgb, depth)
        assert not est.valid and est.status == "too_few_points"
        assert est.pixel_count > 1000


def test_holes_in_depth_are_survived(camera, red, one_frame):
    frame, truth = one_frame
    rng = np.random.default_rng(3)
    depth = frame.depth.copy()
    depth[rng.random(depth.shape) < 0.4] = np.nan       # 40 % of pixels without data
    depth[200:230, :] = 0.0                             # and a band of zeros
    est = brickfit.Tracker(camera, red).update(frame.rgb, depth, frame.T_world_camera)
    assert est.valid
    assert brickfit.centre_error(est.pose, truth) < 0.005


def test_tracker_recovers_after_bad_frames(thesis_frames, camera, red):
    r = thesis_frames[45.0]
    tracker = brickfit.Tracker(camera, red, mode="kf")
    assert tracker.update(r.frames[0].rgb, r.frames[0].depth, r.frames[0].T_world_camera).valid
    blank = np.zeros((480, 640, 3), np.uint8)
    assert not tracker.update(blank, r.frames[1].depth).valid
    est = tracker.update(r.frames[2].rgb, r.frames[2].depth, r.frames[2].T_world_camera)
    assert est.valid and est.reinitialized
    assert brickfit.centre_error(est.pose, r.truths[2]) < 0.01


def test_non_contiguous_arrays_are_accepted(camera, red, one_frame):
    frame, truth = one_frame
    rgb = np.asfortranarray(frame.rgb)
    depth = np.asfortranarray(frame.depth)
    est = brickfit.Tracker(camera, red).update(rgb, depth, frame.T_world_camera)
    assert est.valid and brickfit.centre_error(est.pose, truth) < 0.005


def test_lower_level_functions_validate_too(red):
    with pytest.raises(ValueError, match="scene_camera: expected an \\(N, 3\\) float array"):
        brickfit.icp(np.zeros((10, 2)), np.zeros((10, 3)), np.eye(4))
    with pytest.raises(ValueError, match="scene_camera: expected finite points"):
        brickfit.icp(np.full((10, 3), np.nan), np.zeros((10, 3)), np.eye(4))
    with pytest.raises(ValueError, match="T_camera_brick"):
        brickfit.generate_model(red, np.eye(3))
    with pytest.raises(ValueError, match=r"pose: expected a \(6,\) array of finite real numbers"):
        brickfit.pose_to_transform([0, 0, 1])
    with pytest.raises(ValueError, match="points_camera: expected at least 3 points"):
        brickfit.initial_yaw(np.zeros((2, 3)), np.eye(3))
    with pytest.raises(ValueError, match="roi"):
        brickfit.segment(np.zeros((10, 10, 3), np.uint8), red, roi=(0, 0, 0, 5))
    with pytest.raises(ValueError, match="camera: expected CameraIntrinsics"):
        brickfit.segment(np.zeros((10, 10, 3), np.uint8), red, depth=np.zeros((10, 10), np.float32))
    kf = brickfit.KalmanFilter()
    with pytest.raises(ValueError, match="dt"):
        kf.predict(-1.0)


def test_the_segmenter_checks_what_it_is_given_between_calls(red):
    """A mask or points asked for another image size than the one segmented: a ValueError
    naming the argument, not a crash (it used to index the first image's box in the second)."""
    from brickfit import _core

    rgb = np.zeros((2000, 2000, 3), np.uint8)
    rgb[900:1100, 900:1100] = (220, 20, 20)
    s = _core.Segmenter()
    assert s.segment(rgb, red.hsv).found
    small = brickfit.CameraIntrinsics(fx=50.0, fy=50.0, cx=31.5, cy=23.5, width=64, height=48)
    with pytest.raises(ValueError, match="depth: expected a float32 .* of 2000x2000 pixels"):
        s.back_project(np.ones((48, 64), np.float32), small)
    with pytest.raises(ValueError, match="height, width: expected a positive image size"):
        s.mask(-5, 10)
    with pytest.raises(ValueError, match=r"image_size \(height, width\): expected the segmented image's 2000x2000"):
        s.mask(48, 64)


# What the fuzzer (tests/fuzz/fuzz_api.py) found, each kept here as a regression test.
@pytest.mark.parametrize("call, error, message", [
    (lambda: brickfit.centre_error(np.float64(1.0), np.eye(4)), ValueError, r"T_estimated: expected a \(4, 4\)"),
    (lambda: brickfit.long_axis_error(np.eye(4), np.diag([2.0, 1, 1, 1])), ValueError, "T_true: expected a rigid"),
    (lambda: brickfit.centre_error(np.eye(4), np.full((4, 4), 1e300)), ValueError, "T_true"),
    (lambda: brickfit.pose_to_transform(np.zeros(6, np.complex64)), TypeError, "pose: expected"),
    (lambda: brickfit.segment(np.zeros((10, 10, 3), np.uint8), brickfit.Brick.mbzirc("red"), roi="roi"),
     TypeError, r"roi: expected None or \(x, y, width, height\)"),
    (lambda: brickfit.icp(np.ones((5, 3), np.float32), np.ones((5, 3), np.float32),
                          np.array([[1, 0, 0, 1e30], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])),
     ValueError, "T_camera_brick_guess: expected a translation within 100000 m"),
    (lambda: brickfit.icp(np.full((5, 3), 3e38, np.float32), np.ones((5, 3), np.float32), np.eye(4)),
     ValueError, "scene_camera: expected finite points within 100000 m"),
    (lambda: brickfit.refine_pose(np.ones((10, 3), np.float32), np.ones((4, 2), np.complex64),
                                  brickfit.Brick.mbzirc("red"), brickfit.CameraIntrinsics(), np.eye(4)),
     TypeError, "outline_px: expected an array of real numbers"),
    (lambda: brickfit.Brick("big", 1e30, 0.2, 0.2, 1.0, brickfit.Brick.mbzirc("red").hsv), ValueError,
     "Brick.length: expected a positive size in metres, at most 100"),
    (lambda: brickfit.sim.KinectNoise(baseline=-1.0), ValueError, "baseline: expected a positive finite number"),
    (lambda: brickfit.sim.RgbdCamera("camera"), TypeError, "intrinsics: expected a brickfit.CameraIntrinsics"),
])
def test_fuzzer_findings_are_named_errors(call, error, message):
    with pytest.raises(error, match=message):
        call()


@pytest.mark.parametrize("field, value", [("mask_erosion", 49974), ("max_points", 1124073472),
                                          ("frame_interval", float("inf")), ("roi_margin", float("inf"))])
def test_config_values_that_would_exhaust_memory_or_time_are_refused(camera, red, field, value):
    cfg = brickfit.TrackerConfig()
    setattr(cfg, field, value)
    with pytest.raises(ValueError, match=f"TrackerConfig.{field}"):
        brickfit.Tracker(camera, red, config=cfg)


def test_a_model_never_exceeds_its_hard_limit(red):
    cfg = brickfit.ModelConfig()
    cfg.max_points, cfg.base_interval = 0, 1e-6  # no soft limit, a micrometre grid: billions of points
    points, _ = brickfit.generate_model(red, np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1.0], [0, 0, 0, 1]]), cfg)
    assert 0 < len(points) <= 1_000_000
    cfg.max_points = 2_000_000
    with pytest.raises(ValueError, match="ModelConfig.max_points: expected 0"):
        brickfit.generate_model(red, np.eye(4), cfg)


def test_the_simulator_checks_its_poses():
    from brickfit.sim.camera import RgbdCamera
    from brickfit.sim.scene import BrickScene

    with BrickScene(renderer="tiny") as scene:
        with pytest.raises(ValueError, match="T_world_brick: expected a rigid transform"):
            scene.add_brick(brickfit.Brick.mbzirc("red"), np.diag([2.0, 1.0, 1.0, 1.0]))
        with pytest.raises(TypeError, match="brick: expected a brickfit.Brick"):
            scene.add_brick("red", np.eye(4))
        cam = RgbdCamera(brickfit.CameraIntrinsics(fx=50.0, fy=50.0, cx=31.5, cy=23.5, width=64, height=48))
        with pytest.raises(ValueError, match=r"T_world_camera: expected a \(4, 4\)"):
            cam.render(scene, np.eye(3))
        with pytest.raises(TypeError, match="scene: expected a BrickScene"):
            cam.render(None, np.eye(4))


@pytest.mark.parametrize("kwargs, message", [({"lateral": float("nan")}, "lateral: expected a finite number"),
                                             ({"distance": (3.0, 1.0)}, "distance: expected near <= far"),
                                             ({"width": "640"}, "width, height: expected integers"),
                                             ({"seed": -1}, "seed: expected an integer >= 0"),
                                             ({"fps": 0.0}, "fps: expected a finite number"),
                                             ({"renderer": "gpu"}, "renderer: expected")])
def test_a_trials_settings_are_checked(kwargs, message):
    from brickfit.trials import TrialConfig

    with pytest.raises(ValueError, match=message):
        TrialConfig(**kwargs)


def test_the_robot_and_the_scene_check_their_arguments():
    from brickfit.sim.robot import Robot
    from brickfit.sim.scene import BrickScene

    with pytest.raises(ValueError, match="gravity: expected a finite acceleration"):
        BrickScene(gravity=float("nan"), renderer="tiny")
    with BrickScene(renderer="tiny") as scene:
        with pytest.raises(ValueError, match="yaw: expected a finite number"):
            Robot(scene, yaw=float("inf"))
        with pytest.raises(TypeError, match="scene: expected a BrickScene"):
            Robot("scene")
