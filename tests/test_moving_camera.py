"""A camera that sways and rolls (the moving-robot issue), against the simulator's truth.

The broadside brick's length is the direction depth alone leaves weak; the refinement
against the colour silhouette must hold it. Tolerances: 4 mm along the length (about one
pixel at 2 m), where the thesis's registration alone slides by 1-2 cm.
"""

from __future__ import annotations

import numpy as np
import pytest

import brickfit
from brickfit.sim.protocols import detection_sequence, sway_sequence

ALONG_LENGTH_M = 0.004


@pytest.fixture(scope="module")
def broadside_sway():
    seq = sway_sequence(np.radians(90.0), start=2.2, end=1.8, seed=3)  # 31 frames
    frames = list(seq)
    truths = [seq.truth(f) for f in frames]
    seq.close()
    return frames, truths


def _track(frames, truths, config=None):
    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"), config=config)
    out = []
    for f, T in zip(frames, truths):
        est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
        out.append((est, T[:3, :3].T @ (est.pose[:3, 3] - T[:3, 3])))  # the error in the brick frame
    return out


def test_a_swaying_broadside_brick_stays_put_along_its_length(broadside_sway):
    runs = _track(*broadside_sway)
    assert all(est.valid for est, _ in runs), [est.status for est, _ in runs]
    along = np.array([abs(d[0]) for _, d in runs])
    assert along.max() < ALONG_LENGTH_M, along.max()
    assert all(est.world_filter and est.refined for est, _ in runs)


def test_the_thesis_registration_is_still_there_and_slides(broadside_sway):
    thesis = brickfit.TrackerConfig()
    thesis.refine.enabled = False
    thesis.world_frame_filter = False
    runs = _track(*broadside_sway, config=thesis)
    valid = [(est, d) for est, d in runs if est.valid]
    assert len(valid) > 25
    assert not any(est.refined for est, _ in valid)
    assert all(np.all(est.pose_covariance == 0) for est, _ in valid)
    # What the issue reported: the broadside brick slides along its length by 1-2 cm.
    assert max(abs(d[0]) for _, d in valid) > 2 * ALONG_LENGTH_M


def test_the_pose_covariance_is_largest_along_the_length_seen_broadside(broadside_sway):
    for est, _ in _track(*broadside_sway)[5:]:
        sigma = np.sqrt(np.diag(est.pose_covariance)[:3])
        assert sigma[0] > sigma[1] and sigma[0] > sigma[2], sigma
        assert est.depth_only_sigma[0] > 3 * max(est.depth_only_sigma[1], est.depth_only_sigma[2])
        assert sigma[0] < 0.01  # the silhouette bounds it


def test_thesis_rms_runs_from_the_model_to_the_points():
    seq = detection_sequence(np.radians(30.0), frames=1, seed=5)
    frame = next(iter(seq))
    seq.close()
    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"))
    assert np.isnan(tracker.thesis_rms(frame.depth))  # no fit yet
    est = tracker.update(frame.rgb, frame.depth, frame.T_world_camera)
    assert est.valid
    rms = tracker.thesis_rms(frame.depth)
    # At 1 m the Kinect-like noise is about 2 mm: the fit matches it, in either direction.
    assert 0.001 < rms < 0.006
    assert rms != est.rms
    with pytest.raises(ValueError, match="depth"):
        tracker.thesis_rms(np.zeros((10, 10), np.float32))


def test_a_long_brick_seen_from_afar_is_kept_upright():
    # The 1.8 m orange brick broadside at 3.2 m: with 320 points ICP rolled the upright guess
    # by a quarter turn onto a side face (the same box, its plate's face no longer +z). The
    # tracker keeps the equivalent pose whose z is the world's up, within the angle's noise.
    brick = brickfit.Brick.mbzirc("orange")
    seq = sway_sequence(np.radians(90.0), brick=brick, start=3.2, end=3.0, seed=123)
    frames = list(seq)
    truths = [seq.truth(f) for f in frames]
    seq.close()
    config = brickfit.TrackerConfig()
    config.max_points = 320
    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), brick, config=config)
    for f, T in zip(frames, truths):
        est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
        assert est.valid
        z_world = f.T_world_camera[:3, :3] @ est.pose[:3, :3] @ [0.0, 0.0, 1.0]
        assert z_world[2] > np.cos(np.radians(3.0)), z_world
        assert brickfit.centre_error(est.pose, T) < 0.01
