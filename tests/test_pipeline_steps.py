"""Each step of the pipeline alone, against ground truth."""

import numpy as np
import pytest

import brickfit


def to_brick(points, T_camera_brick):
    T = np.linalg.inv(T_camera_brick)
    return points @ T[:3, :3].T + T[:3, 3]


def test_segmentation_finds_the_brick_and_its_surface_points(one_frame, camera, red):
    frame, truth = one_frame
    seg = brickfit.segment(frame.rgb, red, frame.depth, camera)
    assert seg.found
    assert seg.mask.dtype == bool and seg.mask.sum() == seg.pixel_count
    x, y, w, h = seg.bbox
    assert seg.mask[y:y + h, x:x + w].sum() == seg.pixel_count
    p = to_brick(seg.points, truth)
    half = np.array([red.length, red.width, red.height]) / 2
    # Surface points: inside the box grown by the noise, and on its faces.
    assert np.all(np.abs(p) < half + 0.03)
    # Without the erosion, silhouette pixels carry the depth of the ground behind the brick.
    raw = to_brick(brickfit.segment(frame.rgb, red, frame.depth, camera, erosion=0).points, truth)
    assert np.any(np.abs(raw) > half + 0.1)
    dist_to_surface = np.min(np.abs(np.abs(p) - half), axis=1)
    assert np.median(dist_to_surface) < 0.004


def test_roi_and_point_budget(one_frame, camera, red):
    frame, _ = one_frame
    full = brickfit.segment(frame.rgb, red, frame.depth, camera, max_points=0)  # 0: every pixel with depth
    assert len(brickfit.segment(frame.rgb, red, frame.depth, camera).points) <= brickfit.TrackerConfig().max_points
    x, y, w, h = full.bbox
    inside = brickfit.segment(frame.rgb, red, roi=(x - 5, y - 5, w + 10, h + 10))
    assert inside.pixel_count == full.pixel_count
    outside = brickfit.segment(frame.rgb, red, roi=(0, 0, 40, 40))
    assert not outside.found
    few = brickfit.segment(frame.rgb, red, frame.depth, camera, max_points=200)
    assert 50 < len(few.points) <= 200 < len(full.points)


def test_model_face_sampling_follows_equation_two(red):
    T = brickfit.pose_to_transform([0.0, 0.3, 1.0, 0.6, np.radians(20.0), 0.0])
    pts, info = brickfit.generate_model(red, T, brickfit.ModelConfig(base_interval=0.02, max_points=0))
    k = 4 * abs(info["view_angle"]) / np.pi
    assert info["intervals"] == pytest.approx([0.02 / (3 - k), 0.02, 0.02 / (1 + k)])
    assert sorted(f for f in info["faces"] if f) in ([1, 2, 3], [1, 3, 4])
    assert pts.dtype == np.float32 and pts.shape[1] == 3
    half = np.array([red.length, red.width, red.height]) / 2
    assert np.all(np.abs(pts) <= half + 1e-6)
    # Every model point is on one of the brick's faces.
    assert np.all(np.min(np.abs(np.abs(pts) - half), axis=1) < 1e-6)


def test_icp_recovers_a_perturbed_pose(one_frame, camera, red):
    frame, truth = one_frame
    scene = brickfit.segment(frame.rgb, red, frame.depth, camera, max_points=800).points
    pose = brickfit.transform_to_pose(truth)
    start = brickfit.pose_to_transform(pose + [0.02, 0.0, 0.0, 0.0, np.radians(10.0), 0.0])
    model, _ = brickfit.generate_model(red, start)
    r = brickfit.icp(scene, model, start)
    assert r.converged and r.iterations > 1
    assert brickfit.centre_error(r.T_camera_brick, truth) < 0.003
    assert brickfit.long_axis_error(r.T_camera_brick, truth) < np.radians(1.0)
    assert 0.002 < r.rms < 0.008 and r.inlier_ratio > 0.95


def test_the_trackers_registration_step_and_the_refinement(one_frame, camera, red):
    frame, truth = one_frame
    seg = brickfit.segment(frame.rgb, red, frame.depth, camera)
    start = brickfit.pose_to_transform(brickfit.transform_to_pose(truth) + [0.02, 0.0, 0.0, 0.0, np.radians(10.0), 0.0])
    model, _ = brickfit.generate_model(red, start)
    grids = brickfit.icp_to_brick(seg.points, red, start)
    tree = brickfit.icp(seg.points, model, start)
    # The face grids find the same closest points as the kd-tree: the same registration.
    np.testing.assert_allclose(grids.T_camera_brick, tree.T_camera_brick, atol=1e-4)
    assert grids.iterations == tree.iterations
    assert len(seg.outline) > 100 and seg.outline.shape[1] == 2
    refined = brickfit.refine_pose(seg.points, seg.outline, red, camera, grids.T_camera_brick)
    assert refined.ok and refined.converged and refined.edge_points > 100
    assert brickfit.centre_error(refined.T_camera_brick, truth) < 0.002
    assert refined.covariance.shape == (6, 6) and np.all(np.linalg.eigvalsh(refined.covariance) > 0)
    with pytest.raises(ValueError, match="outline_px"):
        brickfit.refine_pose(seg.points, np.zeros((4, 3)), red, camera, start)


def test_initialisation_gives_a_rough_pose(thesis_frames, camera, red):
    errs = []
    for yaw in (-60.0, -30.0, 15.0, 45.0):
        frame, truth = thesis_frames[yaw].frames[0], thesis_frames[yaw].truths[0]
        pts = brickfit.segment(frame.rgb, red, frame.depth, camera).points
        R = frame.T_world_camera[:3, :3]
        yaw_est = brickfit.initial_yaw(pts, R)
        T0 = brickfit.initial_pose(pts, R, yaw_est, red)
        # The brick lies flat: its z is the world's up.
        assert (R @ T0[:3, :3])[:, 2] == pytest.approx([0, 0, 1], abs=1e-9)
        errs.append((brickfit.centre_error(T0, truth), brickfit.long_axis_error(T0, truth)))
    errs = np.array(errs)
    # Rough by design (3.2-4.0 cm measured: the centroid of the faces seen is not the box's
    # centre): ICP's 5 cm correspondence distance covers it.
    assert errs[:, 0].max() < 0.045
    # The SVD of the footprint finds the long axis or the width: within 20 degrees of one.
    assert np.all(np.minimum(errs[:, 1], np.pi / 2 - errs[:, 1]) < np.radians(20.0))


def test_kalman_filter_tracks_constant_velocity_and_gates_outliers():
    kf = brickfit.KalmanFilter()
    kf.reset([0.0, 0.3, 2.0, 0.6, 0.2, 0.0])
    dt = 1 / 30
    for k in range(1, 31):
        kf.predict(dt)
        assert kf.update([0.0, 0.3, 2.0 - 0.5 * dt * k, 0.6, 0.2 + 0.3 * dt * k, 0.0])
    assert kf.state[5] == pytest.approx(-0.5, abs=0.05)
    assert kf.state[10] == pytest.approx(0.3, abs=0.05)
    kf.predict(dt)
    before = kf.state.copy()
    assert not kf.update([0.0, 0.3, 1.5, 0.6 + np.radians(60), 0.2, 0.0])
    assert np.array_equal(kf.state, before)
    # The brick's half-turn symmetry: beta + pi is the same brick, not an outlier.
    assert kf.innovation([0.0, 0.3, 1.5, 0.6, kf.pose[4] + np.pi, 0.0])[4] == pytest.approx(0.0, abs=1e-9)


def test_pose_parametrisation_and_errors():
    p = np.array([0.1, 0.2, 1.5, 0.5, 1.4, -0.1])
    T = brickfit.pose_to_transform(p)
    assert brickfit.transform_to_pose(T) == pytest.approx(p)
    flipped = T.copy()
    flipped[:3, :3] = T[:3, :3] @ np.diag([-1.0, -1.0, 1.0])  # half-turn about the brick's z
    assert brickfit.long_axis_error(flipped, T) == pytest.approx(0.0, abs=1e-7)
    assert brickfit.centre_error(flipped, T) == 0.0
    R = brickfit.default_T_world_camera()[:3, :3]
    assert np.degrees(np.arcsin(-R[2, 2])) == pytest.approx(45.0)
