"""Sensor, scene and lighting faults (brickfit.sim.faults): each model does what it says, and
the tracker holds under each against the truth: good (valid, within 10 mm and 3 deg) on at
least 95 % of the frames, never a valid pose more than 3 cm off, back within 3 frames after a
1 s occlusion or 10 frames of no depth. The full sweep with its table: bench/faults.py."""

import numpy as np
import pytest

import brickfit
from brickfit.sim import faults

FRAMES = 30  # of the approach (2.0 m to 1.5 m): enough for the filter to settle and be tested


@pytest.fixture(scope="module")
def seq(approach):
    return approach.frames[:FRAMES], approach.truths[:FRAMES]


def track(frames, truths, config=None):
    cam, red = brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red")
    tracker = brickfit.Tracker(cam, red, config=config)
    out = []
    for f, T in zip(frames, truths):
        est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
        err = brickfit.centre_error(est.pose, T) if est.valid and T is not None else None
        ang = brickfit.long_axis_error(est.pose, T) if est.valid and T is not None else None
        out.append((est.valid, err, ang))
    return out


def good(row) -> bool:
    valid, err, ang = row
    return valid and err is not None and err <= 0.010 and ang <= np.radians(3.0)


def apply(seq, fault, seed=1):
    frames, truths = seq
    return faults.apply_to_frames(frames, truths, fault, brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"),
                                  seed)


# Flying pixels 3 px deep at 2 m reach into the eroded component's points: the first frames'
# fits are rejected (invalid, never wrong) until the filter holds the track; later all good.
MIN_GOOD = {"flying pixels 3 px": 0.85}


@pytest.mark.parametrize("name, fault", [
    ("depth dropout 60 %", faults.depth_dropout(0.6)),
    ("IR shadow 10 px", faults.ir_shadow(10)),
    ("flying pixels 3 px", faults.flying_pixels(3)),
    ("misregistration 3 px", faults.misregistration(3, 0)),
    ("motion blur 15 px", faults.motion_blur(15, 0.3)),
    ("brightness x0.35", faults.brightness(0.35)),
    ("brightness x2.0", faults.brightness(2.0)),
    ("colour cast -1500 K", faults.colour_cast(-1500.0)),
    ("colour cast +1500 K", faults.colour_cast(1500.0)),
    ("hard shadow", faults.hard_shadow(0.35)),
    ("specular highlight", faults.specular_highlight(0.15)),
    ("painted foam at x0.4", faults.chain(faults.painted_foam(), faults.brightness(0.4))),
    ("painted foam in hard shadow", faults.chain(faults.painted_foam(), faults.hard_shadow(0.35))),
])
def test_the_tracker_holds_under_each_fault(seq, name, fault):
    rows = track(apply(seq, fault), seq[1])
    assert np.mean([good(r) for r in rows]) >= MIN_GOOD.get(name, 0.95), name
    assert all(r[1] <= 0.03 for r in rows if r[0]), f"{name}: a valid pose more than 3 cm off"
    assert all(good(r) for r in rows[10:]), f"{name}: not all good once the track is held"


def test_the_thesis_thresholds_lose_the_brick_under_exposed_and_in_shadow(seq):
    """Why the default keeps only a noise floor on value: value >= 50 fails here."""
    cfg = brickfit.TrackerConfig()
    cfg.thesis_thresholds = True
    dark = track(apply(seq, faults.chain(faults.painted_foam(), faults.brightness(0.4))), seq[1], cfg)
    assert np.mean([r[0] for r in dark]) < 0.1
    shadow = track(apply(seq, faults.chain(faults.painted_foam(), faults.hard_shadow(0.35))), seq[1], cfg)
    assert np.mean([good(r) for r in shadow]) < 0.8


@pytest.mark.parametrize("event", ["occlusion", "zero depth"])
def test_the_track_comes_back_within_three_frames(approach, event):
    cam, red = brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red")
    frames, truths = approach.frames[:60], approach.truths[:60]
    start, count = 15, (30 if event == "occlusion" else 10)
    hit = (faults.occlude(frames, start, count, cam, red, truths) if event == "occlusion"
           else faults.zero_depth_run(frames, start, count))
    rows = track(hit, truths)
    assert not any(valid and err > 0.03 for valid, err, _ in rows[start:start + count])  # nothing wrong meanwhile
    assert any(good(r) for r in rows[start + count:start + count + 4]), "not back within 3 frames"
    assert all(good(r) for r in rows[start + count + 4:])


def test_dropped_frames_with_their_true_stamps_are_tracked(approach):
    kept = faults.kept_after_drops(len(approach.frames), seed=3)
    assert len(kept) < 0.8 * len(approach.frames) and kept == sorted(set(kept))
    rows = track([approach.frames[k] for k in kept], [approach.truths[k] for k in kept])
    assert np.mean([good(r) for r in rows]) >= 0.95


def test_the_fault_models_do_what_they_say(seq):
    frames, truths = seq
    cam, red = brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red")
    f, T = frames[0], truths[0]
    mask = faults.brick_mask(cam, red, T)
    seen = (f.rgb[..., 0] > 120) & (f.rgb[..., 1] < 80)  # the rendered red pixels
    assert (mask & seen).sum() / (mask | seen).sum() > 0.85  # the truth's silhouette is the brick's
    rng = np.random.default_rng(0)
    with_depth = mask & (f.depth > 0)
    _, d = faults.depth_dropout(0.3)(f.rgb, f.depth, mask, rng)
    lost = 1 - (with_depth & (d > 0)).sum() / with_depth.sum()
    assert 0.3 <= lost < 0.4
    _, d = faults.misregistration(3, 0)(f.rgb, f.depth, mask, rng)
    assert np.array_equal(d[:, 3:], f.depth[:, :-3]) and not d[:, :3].any()
    grey = np.full((4, 4, 3), 128, np.uint8)
    low = faults.colour_cast(-1500.0)(grey, f.depth, mask, rng)[0][0, 0].astype(float)
    high = faults.colour_cast(1500.0)(grey, f.depth, mask, rng)[0][0, 0].astype(float)
    assert low[2] > low[0] and high[0] > high[2]  # balanced for 4000 K in 5500 K light: blue; for 7000 K: orange
    bright = faults.brightness(2.0)(f.rgb, f.depth, mask, rng)[0]
    assert bright.max() == 255 and np.array_equal(bright[f.rgb >= 128], np.full((f.rgb >= 128).sum(), 255))
    _, d = faults.ir_shadow(6)(f.rgb, f.depth, mask, rng)
    assert (d == 0).sum() > (f.depth == 0).sum() and np.array_equal(d[mask], f.depth[mask])
