"""Threads: trackers in threads give bit-identical results to running them one after another,
and one Tracker (or Segmenter) shared by threads is safe: its calls are serialised by its own
lock (taken with the GIL released), never interleaved. The throughput on 2 cores is in
bench/thread_scaling.py, not here."""

import threading

import numpy as np
import pytest

import brickfit


def run_sequence(tracker: brickfit.Tracker, frames, stamped: bool = True) -> list[tuple]:
    out = []
    for f in frames:
        est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp if stamped else None)
        out.append((est.valid, est.status, est.pose.tobytes(), est.state.tobytes(), est.covariance.tobytes(),
                    est.pose_covariance.tobytes(), est.rms, est.iterations))
    return out


def make_trackers(camera, red) -> list[brickfit.Tracker]:
    thesis = brickfit.TrackerConfig()
    thesis.refine.enabled = False
    return [brickfit.Tracker(camera, red), brickfit.Tracker(camera, red, config=thesis),
            brickfit.Tracker(camera, red, mode="init"), brickfit.Tracker(camera, red)]


def test_trackers_in_threads_match_them_run_one_after_another_bit_for_bit(camera, red, approach, thesis_frames):
    sequences = [approach.frames, approach.frames[::-1], approach.frames, thesis_frames[30.0].frames * 8]
    stamped = [True, False, True, False]
    alone = [run_sequence(t, seq, s) for t, seq, s in zip(make_trackers(camera, red), sequences, stamped)]
    threaded: list = [None] * len(sequences)
    start = threading.Barrier(len(sequences))

    def work(i: int, tracker: brickfit.Tracker) -> None:
        start.wait()
        threaded[i] = run_sequence(tracker, sequences[i], stamped[i])

    threads = [threading.Thread(target=work, args=(i, t)) for i, t in enumerate(make_trackers(camera, red))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i in range(len(sequences)):
        assert len(threaded[i]) == len(alone[i]) == len(sequences[i])
        assert threaded[i] == alone[i], f"tracker {i} differs when run in a thread"
    assert sum(valid for valid, *_ in alone[0]) > 0.9 * len(approach.frames)


def test_one_tracker_shared_by_threads_serialises_its_calls(camera, red, approach):
    tracker = brickfit.Tracker(camera, red)
    frames = approach.frames[:40]
    errors: list[BaseException] = []
    estimates: list = []
    stop = threading.Event()

    def updater() -> None:
        try:
            for f in frames:
                estimates.append(tracker.update(f.rgb, f.depth, f.T_world_camera))  # two streams: no stamps
        except BaseException as e:  # noqa: BLE001 - the test reports it
            errors.append(e)

    def reader() -> None:
        try:
            while not stop.is_set():
                mask = tracker.mask()
                pts = tracker.scene_points()
                model = tracker.model_points()
                rms = tracker.thesis_rms(frames[0].depth)
                assert mask.shape == (camera.height, camera.width) and mask.dtype == np.bool_
                assert pts.ndim == 2 and pts.shape[1] == 3 and np.isfinite(pts).all()
                assert model.ndim == 2 and model.shape[1] == 3 and np.isfinite(model).all()
                assert np.isnan(rms) or 0 <= rms < 10  # the depth is of another frame than the fit
        except BaseException as e:  # noqa: BLE001
            errors.append(e)

    threads = [threading.Thread(target=updater), threading.Thread(target=updater), threading.Thread(target=reader)]
    for t in threads:
        t.start()
    for t in threads[:2]:
        t.join()
    stop.set()
    threads[2].join()
    assert not errors, errors
    assert len(estimates) == 2 * len(frames)
    assert all(np.isfinite(e.pose).all() and (not e.valid or e.status == "ok") for e in estimates)


def test_one_segmenter_shared_by_threads_serialises_its_calls(camera, red, approach):
    seg = brickfit.Segmenter()
    frames = approach.frames[:30]
    errors: list[BaseException] = []

    def work(reverse: bool) -> None:
        try:
            for f in frames[::-1] if reverse else frames:
                seg.segment(f.rgb, red.hsv)
                pts = seg.back_project(f.depth, camera)
                mask = seg.mask(camera.height, camera.width)
                assert pts.shape[1] == 3 and np.isfinite(pts).all() and mask.shape == (camera.height, camera.width)
                seg.outline()
        except BaseException as e:  # noqa: BLE001
            errors.append(e)

    threads = [threading.Thread(target=work, args=(r,)) for r in (False, True, False)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors


@pytest.mark.parametrize("n", [2, 8])
def test_many_trackers_in_threads_all_finish_with_valid_poses(camera, red, one_frame, n):
    frame, truth = one_frame
    results: list = [None] * n

    def work(i: int) -> None:
        tracker = brickfit.Tracker(camera, red)
        results[i] = [tracker.update(frame.rgb, frame.depth).pose for _ in range(10)]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for poses in results:
        assert np.linalg.norm(poses[-1][:3, 3] - truth[:3, 3]) < 0.01
        assert all(np.array_equal(p, q) for p, q in zip(poses, results[0]))
