"""Estimates per second of the tracker on rendered 640x480 frames, per mode and stage.

Frames are rendered first (Kinect-like noise on, fresh noise every frame); only the
tracker's update() is timed. Two sequences: a static brick 1 m ahead of a camera 0.70 m
high (yaw 30 deg), and the approach from 2.0 m to 0.6 m at 0.5 m/s. One thread. kf runs
five times, side by side (the trackers take turns on every frame, the first turn in rotation):
the default (segmentation on a fixed budget of samples with colours classified by the lookup
table, brickfit's fused ICP loop, refined against the box and silhouette), the thesis's
registration alone (``variant`` "thesis": no refinement), every pixel of the region classified
("dense", the segmentation before the fixed budget), the region converted to HSV ("hsv", every
pixel, no lookup table) and PCL's own ICP loop ("pcl_icp"), so each change's effect is measured.

    python bench/tracking_rate.py [--frames 60] [--repeat 5] [--out bench/results/tracking_rate.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.sim.protocols import approach_sequence, detection_sequence  # noqa: E402

STAGES = ("segmentation", "back_projection", "model", "icp", "refine", "filter", "total")


def render(seq, label: str) -> list:
    r = common.render(seq, label)
    return list(zip(r.frames, r.truths))


def run(frames, mode: str, repeat: int, configs: list[brickfit.TrackerConfig]) -> list[dict]:
    """One result per configuration; the trackers take turns on every frame, so that they are
    timed side by side on the same machine state."""
    trackers = [brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"), mode=mode, config=c)
                for c in configs]
    logs = [{"times": {s: [] for s in STAGES}, "wall": [], "iters": [], "centre": [], "axis": [], "valid": 0,
             "reinit": 0, "steady": []} for _ in configs]
    n = 0
    for _ in range(repeat):
        for tracker in trackers:
            tracker.reset()
        stamp0 = n / 30.0
        for k, (f, T_true) in enumerate(frames):
            n += 1
            # The first tracker to read a frame finds it out of the cache, as a frame fresh from
            # the camera is: each takes that turn in rotation, so none is favoured.
            order = [(k + n) % len(trackers) for k in range(len(trackers))]
            for tracker, log in ((trackers[i], logs[i]) for i in order):
                t0 = time.perf_counter()
                est = tracker.update(f.rgb, f.depth, f.T_world_camera, stamp0 + k / 30.0)
                log["wall"].append(time.perf_counter() - t0)
                for s in STAGES:
                    log["times"][s].append(est.times[s])
                log["iters"].append(est.iterations)
                log["valid"] += est.valid
                log["reinit"] += est.reinitialized
                log["steady"].append(not est.reinitialized)
                if est.valid:
                    log["centre"].append(brickfit.centre_error(est.pose, T_true))
                    log["axis"].append(brickfit.long_axis_error(est.pose, T_true))
    return [summary(log, mode, n) for log in logs]


def summary(log: dict, mode: str, n: int) -> dict:
    steady_mask = np.array(log["steady"])
    wall = np.array(log["wall"])
    ss = wall[steady_mask] if steady_mask.any() else wall
    centre, axis = log["centre"], log["axis"]
    return {
        "mode": mode,
        "frames": n,
        "valid": int(log["valid"]),
        "reinitialized": int(log["reinit"]),
        "median_update_s": float(np.median(wall)),
        "median_steady_update_s": float(np.median(ss)),
        "estimates_per_s": float(1.0 / np.median(wall)),
        "steady_estimates_per_s": float(1.0 / np.median(ss)),
        "mean_estimates_per_s": float(n / wall.sum()),
        "stage_median_s": {s: float(np.median(np.array(v)[steady_mask] if steady_mask.any() else v))
                           for s, v in log["times"].items()},
        "median_icp_iterations": float(np.median(log["iters"])),
        "median_centre_error_m": float(np.median(centre)) if centre else None,
        "median_long_axis_error_rad": float(np.median(axis)) if axis else None,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results" / "tracking_rate.json"))
    args = ap.parse_args()

    print(f"rendering {args.frames} static frames and the approach sequence...", flush=True)
    sequences = {
        "static_1m": render(detection_sequence(np.radians(30.0), frames=args.frames, seed=1), "static"),
        "approach_2m_to_0.6m": render(approach_sequence(seed=2), "approach"),
    }
    results = []
    for name, frames in sequences.items():
        thesis = brickfit.TrackerConfig()
        thesis.refine.enabled = False
        hsv = brickfit.TrackerConfig()
        hsv.colour_table = False  # the region converted to HSV each frame instead of the lookup table
        dense = brickfit.TrackerConfig()
        dense.segmentation_budget = 0  # every pixel of the region classified, no sampling grid
        pcl_icp = brickfit.TrackerConfig()
        pcl_icp.icp.fused = False  # PCL's IterativeClosestPoint instead of the fused loop
        runs = list(zip(("default", "thesis", "hsv", "dense", "pcl_icp"),
                        run(frames, "kf", args.repeat, [brickfit.TrackerConfig(), thesis, hsv, dense, pcl_icp])))
        runs += [("default", run(frames, mode, 1, [brickfit.TrackerConfig()])[0]) for mode in ("init", "single")]
        for variant, r in runs:
            r["sequence"] = name
            r["variant"] = variant
            results.append(r)
            mode = r["mode"]
            st = r["stage_median_s"]
            print(f"{name:22s} {mode:6s} {variant:7s} {r['steady_estimates_per_s']:7.0f} est/s (steady), "
                  f"{r['estimates_per_s']:6.0f} overall | valid {r['valid']}/{r['frames']} | "
                  f"seg {st['segmentation']*1e3:.2f} model {st['model']*1e3:.2f} icp {st['icp']*1e3:.2f} "
                  f"refine {st['refine']*1e3:.2f} "
                  f"kf {st['filter']*1e3:.3f} ms | iters {r['median_icp_iterations']:.0f} | "
                  f"centre {1e3 * (r['median_centre_error_m'] or np.nan):.2f} mm", flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"meta": {**common.metadata(), "image": "640x480"}, "results": results}, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
