"""The public API: names, value types, configuration objects."""

import numpy as np
import pytest

import brickfit


def test_public_names_are_exported():
    for name in ("Tracker", "CameraIntrinsics", "Brick", "TrackerConfig", "Estimate", "segment",
                 "generate_model", "icp", "KalmanFilter", "initial_pose", "centre_error"):
        assert name in brickfit.__all__
        assert hasattr(brickfit, name)
    assert brickfit.__version__ == "0.1.0"


@pytest.mark.parametrize("colour, length, mass", [("red", 0.30, 1.0), ("green", 0.60, 1.0),
                                                   ("blue", 1.20, 1.5), ("orange", 1.80, 2.0)])
def test_mbzirc_bricks_have_the_organisers_sizes(colour, length, mass):
    b = brickfit.Brick.mbzirc(colour)
    assert (b.length, b.width, b.height, b.mass) == (length, 0.20, 0.20, mass)
    assert b.name == colour


def test_red_hue_window_wraps_around_zero():
    assert brickfit.Brick.mbzirc("red").hsv.wraps
    assert not brickfit.Brick.mbzirc("green").hsv.wraps


def test_camera_intrinsics_defaults_are_kinect_like():
    cam = brickfit.CameraIntrinsics()
    assert (cam.fx, cam.fy, cam.cx, cam.cy, cam.width, cam.height) == (525.0, 525.0, 319.5, 239.5, 640, 480)


def test_tracker_config_takes_keywords_and_nested_configs():
    cfg = brickfit.TrackerConfig(max_rms=0.02, icp=brickfit.IcpConfig(max_iterations=7))
    assert cfg.max_rms == 0.02
    assert cfg.icp.max_iterations == 7
    assert cfg.mode == "kf"
    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"), mode="init", config=cfg)
    assert tracker.mode == "init"
    assert tracker.config.icp.max_iterations == 7


def test_kalman_defaults_are_the_thesis_values_in_si_units():
    k = brickfit.KalmanConfig()
    assert k.r == pytest.approx([0.01, 0.01, 0.01, np.pi / 18, np.pi / 18, np.pi / 18])
    assert k.p0 == pytest.approx([0.1, 0.1, 0.1, 0, 0, 0, 0.3, 0.1, 0.3, 0, 0, 0])
    # eq. (5) per frame, velocities per second: divided by (1/30 s)^2.
    assert np.array(k.q) * k.reference_interval**2 == pytest.approx([0, 0, 0, .05, .05, .05, 0, 0, 0, .01, .1, .01])
    assert k.outlier_angle == pytest.approx(np.pi / 4)


def test_estimate_exposes_pose_state_and_timings(one_frame, camera, red):
    frame, truth = one_frame
    est = brickfit.Tracker(camera, red).update(frame.rgb, frame.depth, frame.T_world_camera)
    assert est.valid and est.status == "ok"
    assert est.pose.shape == (4, 4) and est.pose.dtype == np.float64
    assert est.state.shape == (12,) and est.covariance.shape == (12, 12)
    assert set(est.times) == {"segmentation", "back_projection", "model", "icp", "filter", "total"}
    assert est.times["total"] >= est.times["icp"] > 0
    assert est.point_count > 100 and est.pixel_count > est.point_count
    x, y, w, h = est.bbox
    assert 0 <= x < 640 and 0 <= y < 480 and w > 20 and h > 20


def test_the_typed_stub_matches_the_binding():
    import ast
    from pathlib import Path

    import brickfit._core as core

    stub = ast.parse((Path(brickfit.__file__).parent / "_core.pyi").read_text())
    names = {n.name for n in stub.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = {n for n in dir(core) if not n.startswith("_")}
    assert names == public
