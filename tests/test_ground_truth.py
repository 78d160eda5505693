"""Pose accuracy against simulator ground truth, on the thesis's protocols (sec. 5.1).

Tolerances: on these frames the kf and init modes leave a median centre error below 1 mm and
a median long-axis error below 0.3 degrees (bench/ reports the exact figures). The issue's
targets are 5 mm and 2 degrees; the tests assert 3 mm and 1 degree, a margin of about 3x on
what is measured. Per yaw, the worst cases are the views where one face is seen nearly
edge-on (yaw +-7.5 and +-82.5 degrees): the position along that face's normal is then only
weakly observed by point-to-point ICP and errors of about 1 cm were measured; the per-yaw
bound is 2 cm and 2 degrees.
"""

import numpy as np
import pytest

import brickfit

MEDIAN_CENTRE_M = 0.003
MEDIAN_AXIS_RAD = np.radians(1.0)
WORST_CENTRE_M = 0.020
WORST_AXIS_RAD = np.radians(2.0)


def errors(est, truth):
    return brickfit.centre_error(est.pose, truth), brickfit.long_axis_error(est.pose, truth)


def run_static(rendered, camera, brick, mode, frames, **update_kw):
    tracker = brickfit.Tracker(camera, brick, mode=mode)
    for f in rendered.frames[:frames]:
        kw = {"T_world_camera": f.T_world_camera} if update_kw.get("attitude", True) else {}
        est = tracker.update(f.rgb, f.depth, stamp=f.stamp, **kw)
    return est, rendered.truths[frames - 1]


@pytest.mark.parametrize("mode, frames", [("kf", 5), ("init", 1)])
def test_thesis_detection_protocol(thesis_frames, camera, red, mode, frames):
    results = {yaw: run_static(r, camera, red, mode, frames) for yaw, r in thesis_frames.items()}
    invalid = [yaw for yaw, (est, _) in results.items() if not est.valid]
    assert invalid == [], f"{mode}: no valid estimate at yaws {invalid}"
    err = np.array([errors(est, truth) for est, truth in results.values()])
    assert np.median(err[:, 0]) < MEDIAN_CENTRE_M
    assert np.median(err[:, 1]) < MEDIAN_AXIS_RAD
    worst = {yaw: (round(e[0] * 1e3, 1), round(np.degrees(e[1]), 2))
             for yaw, e in zip(results, err) if e[0] > WORST_CENTRE_M or e[1] > WORST_AXIS_RAD}
    assert worst == {}, f"{mode}: (centre mm, axis deg) beyond bounds at {worst}"
    # The thesis's RMS (eq. 12) is the sensor noise's size: a few millimetres.
    rms = [est.rms for est, _ in results.values()]
    assert 0.002 < np.median(rms) < 0.008


def test_kf_stays_on_the_brick_without_reinitialising(thesis_frames, camera, red):
    for yaw in (-90.0, -45.0, 0.0, 45.0, 90.0):
        tracker = brickfit.Tracker(camera, red, mode="kf")
        flags = []
        for f in thesis_frames[yaw].frames:
            est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
            flags.append((est.valid, est.reinitialized, est.used_roi))
        assert flags[0] == (True, True, False)  # first frame: initialisation, full image
        assert all(f == (True, False, True) for f in flags[1:]), (yaw, flags)


def test_single_shot_baseline_works_near_its_fixed_guess_only(thesis_frames, camera, red):
    near = [run_static(thesis_frames[y], camera, red, "single", 1) for y in (-7.5, 0.0, 7.5)]
    for est, truth in near:
        assert est.valid
        c, a = errors(est, truth)
        assert c < 0.01 and a < np.radians(3.0)
    # Far from yaw 0 the single-shot fit lands in a wrong minimum: the thesis's case for
    # initialising. The tracker must flag it (invalid) rather than return a wrong pose.
    far = [run_static(thesis_frames[y], camera, red, "single", 1) for y in (-90.0, -60.0, 60.0, 90.0)]
    assert sum(est.valid for est, _ in far) <= 1


def test_no_valid_estimate_is_a_wrong_pose(thesis_frames, camera, red):
    """Whatever the mode, a pose reported valid is near the truth (never a silent wrong pose)."""
    for mode in ("single", "init", "kf"):
        for yaw, r in thesis_frames.items():
            est, truth = run_static(r, camera, red, mode, 2 if mode == "kf" else 1)
            if est.valid:
                c, a = errors(est, truth)
                assert c < 0.03 and a < np.radians(10.0), (mode, yaw, c, np.degrees(a))


def test_default_attitude_without_T_world_camera(thesis_frames, camera, red):
    """Without T_world_camera the initialisation assumes the thesis's camera (pitched down
    pi/4); the protocol's camera is pitched 35 degrees, and ICP absorbs the difference."""
    err = []
    for yaw in (-60.0, -22.5, 0.0, 37.5, 75.0):
        est, truth = run_static(thesis_frames[yaw], camera, red, "kf", 5, attitude=False)
        assert est.valid, yaw
        err.append(errors(est, truth))
    err = np.array(err)
    assert np.median(err[:, 0]) < MEDIAN_CENTRE_M
    assert err[:, 1].max() < WORST_AXIS_RAD


def test_kf_tracks_every_frame_of_the_approach(approach, camera, red):
    tracker = brickfit.Tracker(camera, red, mode="kf")
    err, reinit = [], 0
    for f, truth in zip(approach.frames, approach.truths):
        est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
        assert est.valid, f"lost at t={f.stamp:.2f} s: {est.status}"
        reinit += est.reinitialized
        err.append(errors(est, truth))
    err = np.array(err)
    assert len(err) > 80
    assert reinit == 1  # only the first frame
    assert np.median(err[:, 0]) < MEDIAN_CENTRE_M
    assert err[:, 0].max() < WORST_CENTRE_M
    assert err[:, 1].max() < WORST_AXIS_RAD


def test_kf_copes_with_a_fast_approach(approach, camera, red):
    """Every third frame only: the brick moves 5 cm between frames (1.5 m/s)."""
    tracker = brickfit.Tracker(camera, red, mode="kf")
    for f, truth in list(zip(approach.frames, approach.truths))[::3]:
        est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
        assert est.valid
        assert brickfit.centre_error(est.pose, truth) < WORST_CENTRE_M


def test_long_bricks(camera):
    """Beyond the thesis (E3): the 1.2 m brick at 2 m is tracked; the 1.8 m brick at 1 m does
    not fit the view and is reported truncated, not fitted to a wrong pose."""
    from brickfit.sim.protocols import detection_sequence

    blue = brickfit.Brick.mbzirc("blue")
    seq = detection_sequence(np.radians(45.0), frames=3, brick=blue, distance=2.0, seed=5)
    tracker = brickfit.Tracker(camera, blue)
    for f in seq:
        est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
        assert est.valid, est.status
        assert brickfit.centre_error(est.pose, seq.truth(f)) < WORST_CENTRE_M
    seq.close()

    orange = brickfit.Brick.mbzirc("orange")
    seq = detection_sequence(np.radians(45.0), frames=1, brick=orange, distance=1.0, seed=6)
    f = next(iter(seq))
    seq.close()
    est = brickfit.Tracker(camera, orange).update(f.rgb, f.depth, f.T_world_camera)
    assert not est.valid and est.truncated and est.status == "truncated"
    lenient = brickfit.Tracker(camera, orange, config=brickfit.TrackerConfig(reject_truncated=False))
    est = lenient.update(f.rgb, f.depth, f.T_world_camera)
    assert est.truncated and est.status != "truncated"
