"""Many bricks at once (issue: every brick of every colour, with identities): brickfit.MultiTracker
on rendered MBZIRC-like stockpiles and on a brick hidden for a second, scored against the
simulator's truth, and its one-pass labelling timed against today's per-colour segmentation.

Stockpile sequences (brickfit.sim.stockpile.stockpile_sequence, and stockpile_approach_sequence
driving towards the pile from 4.5 m to 1.6 m): 14 bricks in the four colours
(rows of 4 red, 3 green, 2 blue, 2 orange side by side, touching; 2 red and 1 green on top), a
camera 0.9 m high driving past at 0.5 m/s and turning to keep aiming at the pile, 6 s at 30 Hz,
640x480, Kinect-like noise, seeded. Occlusion sequences (occlusion_sequence): a red brick 2 m
ahead, a pillar (or a stack of four other red bricks: occlusion_by_bricks) hiding it wholly
for 1 s. Targets (the issue): >= 95 % of the bricks at least
half visible tracked valid within 10 mm and 3 deg; no valid pose more than 3 cm off; 0 identity
switches; back within 3 frames of being half visible again, with the old identity; >= 150 frames/s
for MultiTracker.update with 12 bricks in view.

    python bench/multi_tracking.py [--seeds 0 1 2 3 4 5] [--occlusion-seeds 0 1]

Frames are rendered first and then tracked back to back (only update() is timed), in
``--timing-passes`` passes (default 3) with a fresh tracker each (the tracks are the same every
pass; the first is scored): a frame's time is its fastest pass's, as this shared machine's
speed drifts by up to 1.6x over minutes (each pass's median is saved too). Seeds 0-2 are those
whose failures the detector was debugged on; 3-5 were held out (figures per seed).

Saves bench/results/multi_tracking.json.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.multi.scoring import Scorer  # noqa: E402
from brickfit.sim.stockpile import occlusion_sequence, stockpile_approach_sequence, stockpile_sequence  # noqa: E402


def run_sequence(seq, label: str, timing_passes: int = 3) -> tuple[dict[str, Any], list]:
    cam = seq.camera.intrinsics
    mt = brickfit.MultiTracker(cam)
    scorer = Scorer(cam, seq.colours)
    times, stages, frames, in_view = [], [], [], []
    body = next(iter(seq.colours))
    hidden_seen, back_at, half_again, ids_before = False, None, None, set()
    # rendered first, then tracked back to back (as bench/tracking_rate.py): the renderer
    # between two updates would time its own cache traffic into the tracker's
    rendered = []
    for k, frame in enumerate(seq):
        rendered.append(frame)
        print(f"\r  {label}: rendered {k + 1}/{len(seq)}", end="", file=sys.stderr)
    seq.close()
    for k, frame in enumerate(rendered):
        t0 = time.perf_counter()
        tracks = mt.update(frame.rgb, frame.depth, T_world_camera=frame.T_world_camera, stamp=frame.stamp)
        times.append(time.perf_counter() - t0)
        stages.append(dict(mt.times))
        vis = scorer.add(frame, tracks)
        in_view.append(sum(v > 0.0 for v in vis.values()))
        if k % 10 == 0:
            frames.append(frame)
        # reacquisition of the first brick after it was wholly hidden (occlusion sequences):
        # the id of the (not coasting) track the scorer matched to it
        seen_ids = {scorer.matches[-1][body]} - {None}
        if vis[body] == 0.0:
            hidden_seen = True
        elif not hidden_seen:
            ids_before |= seen_ids
        elif vis[body] >= 0.5:
            half_again = k if half_again is None else half_again
        if hidden_seen and vis[body] > 0.0 and back_at is None and seen_ids & ids_before:
            back_at = k
        print(f"\r  {label}: frame {k + 1}/{len(seq)}, {len(tracks)} tracks", end="", file=sys.stderr)
    print(file=sys.stderr)
    passes, pass_stages = [times], [stages]
    for _ in range(timing_passes - 1):  # the same frames again, a fresh tracker: the timing only
        mt = brickfit.MultiTracker(cam)
        again, again_stages = [], []
        for frame in rendered:
            t0 = time.perf_counter()
            mt.update(frame.rgb, frame.depth, T_world_camera=frame.T_world_camera, stamp=frame.stamp)
            again.append(time.perf_counter() - t0)
            again_stages.append(dict(mt.times))
        passes.append(again)
        pass_stages.append(again_stages)
    t = np.min(np.asarray(passes), axis=0)  # each frame's fastest pass
    stages = pass_stages[int(np.argmin([np.median(p) for p in passes]))]  # the stages of the fastest pass
    out = scorer.result.summary()
    out.update({
        "median_update_s": float(np.median(t)), "p95_update_s": float(np.percentile(t, 95)),
        "frames_per_s": float(1.0 / np.median(t)),
        "pass_median_update_s": [float(np.median(p)) for p in passes],
        "median_bricks_in_view": float(np.median(in_view)), "max_bricks_in_view": int(max(in_view)),
        "stage_median_s": {k: float(np.median([s[k] for s in stages])) for k in stages[0]},
    })
    if hidden_seen:
        out["hidden_then"] = {"back_at_frame": back_at, "half_visible_again_at_frame": half_again,
                              "frames_late": None if back_at is None or half_again is None else back_at - half_again,
                              "same_identity": back_at is not None}
    return out, frames


def labelling(frames: list, repeat: int = 5) -> dict[str, Any]:
    """Classification and components of all four colours: one pass (ColourLabeller) against
    today's per-colour segmentation of the whole frame, four times (Segmenter, every pixel, and
    with the tracker's budget: the largest component only, as the single tracker needs)."""
    bricks = [brickfit.Brick.mbzirc(c) for c in brickfit.COLOURS]
    lab = brickfit.ColourLabeller([b.hsv for b in bricks])
    dense, budget = brickfit.Segmenter(budget=0), brickfit.Segmenter(budget=brickfit.TrackerConfig().segmentation_budget)
    cases = {
        "one_pass_step2": lambda f: lab.label(f.rgb, 2, 30),
        "one_pass_step1": lambda f: lab.label(f.rgb, 1, 120),
        "per_colour_dense_x4": lambda f: [dense.segment(f.rgb, b.hsv, None, 120, 0) for b in bricks],
        "per_colour_budget_x4": lambda f: [budget.segment(f.rgb, b.hsv, None, 120, 0) for b in bricks],
    }
    times: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(repeat):
        for f in frames:
            for name, fn in cases.items():  # same frame, one after another
                t0 = time.perf_counter()
                fn(f)
                times[name].append(time.perf_counter() - t0)
    med = {k: float(np.median(v)) for k, v in times.items()}
    return {"median_s": med, "frames": len(frames), "repeat": repeat,
            "speedup_vs_dense_x4": med["per_colour_dense_x4"] / med["one_pass_step2"],
            "speedup_step1_vs_dense_x4": med["per_colour_dense_x4"] / med["one_pass_step1"],
            "note": "one pass finds every component of every colour; the per-colour runs the largest of each"}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    # seeds 0-2 are the ones the detector's failures were studied on; 3-5 were held out
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4, 5])
    parser.add_argument("--occlusion-seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--approach-seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--timing-passes", type=int, default=3,
                        help="passes over each sequence's frames, a frame's time its fastest (default 3)")
    args = parser.parse_args(argv)
    if args.timing_passes < 1:
        parser.error(f"--timing-passes: expected >= 1, got {args.timing_passes}")
    result: dict[str, Any] = {"stockpile": {}, "approach": {}, "occlusion": {}}
    sample_frames: list = []
    for seed in args.seeds:
        r, frames = run_sequence(stockpile_sequence(seed=seed), f"stockpile seed {seed}", args.timing_passes)
        result["stockpile"][str(seed)] = r
        sample_frames += frames
    for seed in args.approach_seeds:
        r, _ = run_sequence(stockpile_approach_sequence(seed=seed), f"approach seed {seed}", args.timing_passes)
        result["approach"][str(seed)] = r
    for seed in args.occlusion_seeds:
        r, _ = run_sequence(occlusion_sequence(seed=seed), f"occlusion seed {seed}", args.timing_passes)
        result["occlusion"][str(seed)] = r
    result["occlusion_by_bricks"] = {}
    for seed in args.occlusion_seeds:  # behind a stack of four other red bricks, not a pillar
        r, _ = run_sequence(occlusion_sequence(seed=seed, occluder="red"), f"occlusion by bricks seed {seed}",
                            args.timing_passes)
        result["occlusion_by_bricks"][str(seed)] = r
    result["labelling"] = labelling(sample_frames)
    piles = list(result["stockpile"].values())
    result["totals"] = {
        "stockpile_half_visible": sum(p["half_visible"] for p in piles),
        "stockpile_good": sum(p["good"] for p in piles),
        "stockpile_good_share": sum(p["good"] for p in piles) / max(1, sum(p["half_visible"] for p in piles)),
        "stockpile_wrong_valid": sum(p["wrong_valid"] for p in piles),
        "stockpile_valid_poses": sum(p["valid_poses"] for p in piles),
        "identity_switches": sum(p["identity_switches"] for p in piles + list(result["occlusion"].values())
                                 + list(result["occlusion_by_bricks"].values()) + list(result["approach"].values())),
        "colour_swaps": sum(p["colour_swaps"] for p in piles),
        "stockpile_median_frames_per_s": float(np.median([p["frames_per_s"] for p in piles])),
    }
    held = [r for seed, r in result["stockpile"].items() if int(seed) not in (0, 1, 2)]
    if held:  # the seeds the detector was not debugged on
        result["totals"]["held_out_good_share"] = (sum(p["good"] for p in held)
                                                   / max(1, sum(p["half_visible"] for p in held)))
        result["totals"]["held_out_wrong_valid"] = sum(p["wrong_valid"] for p in held)
    result["config"] = {"resolution": "640x480", "noise": "KinectNoise()", "fps": 30, "speed_m_s": 0.5,
                        "bricks": 14, "seeds": args.seeds, "studied_seeds": [0, 1, 2],
                        "timing": "frames rendered first, update() timed back to back, one thread; a frame's "
                                  "time its fastest of timing_passes passes (a fresh tracker each)",
                        "timing_passes": args.timing_passes,
                        "occlusion_seeds": args.occlusion_seeds,
                        "approach_seeds": args.approach_seeds, "approach": "4.5 m to 1.6 m at 0.5 m/s, 0.9 m high",
                        "multi_config": {k: v for k, v in vars(brickfit.MultiConfig()).items() if k != "refine"}}
    path = common.write_json("multi_tracking.json", result)
    tot = result["totals"]
    print(f"stockpile: {tot['stockpile_good']}/{tot['stockpile_half_visible']} half-visible bricks tracked within "
          f"10 mm and 3 deg ({100 * tot['stockpile_good_share']:.1f} %), {tot['stockpile_wrong_valid']} of "
          f"{tot['stockpile_valid_poses']} valid poses more than 3 cm off, {tot['identity_switches']} identity "
          f"switches, {tot['colour_swaps']} colour swaps, {tot['stockpile_median_frames_per_s']:.0f} frames/s")
    for kind in ("occlusion", "occlusion_by_bricks"):
        for seed, r in result[kind].items():
            print(f"{kind} seed {seed}: {r['good']}/{r['half_visible']} good, {r['wrong_valid']} wrong, "
                  f"hidden then: {r.get('hidden_then')}")
    lab = result["labelling"]["median_s"]
    print("labelling (ms): " + ", ".join(f"{k} {1e3 * v:.2f}" for k, v in lab.items()))
    print(f"saved {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
