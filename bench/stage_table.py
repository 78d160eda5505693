"""The tracker's cost per stage at every distance, 0.6 m to 3 m, and the approach's rate per
distance: what the fixed-budget segmentation changed (issue: cost independent of apparent size).

Static: the red brick (yaw 30 deg) at each distance ahead of a camera 0.70 m high, rendered
640x480 with Kinect-like noise, fresh noise every frame; kf mode, one thread, after the filter
has settled (the first 5 frames of each pass are left out). Two trackers side by side on every
frame, the first turn in rotation: the default (a fixed budget of samples per region) and
"dense" (every pixel of the region classified, as before). Approach: 2.4 m to 0.6 m at 0.5 m/s,
the rate's median per 0.2 m of distance for both. Saves bench/results/stage_table.json.

    python bench/stage_table.py [--frames 20] [--repeat 5]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.sim.protocols import approach_sequence, detection_sequence  # noqa: E402

DISTANCES_M = (0.6, 0.8, 1.0, 1.2, 1.6, 2.0, 2.4, 3.0)
STAGES = ("segmentation", "back_projection", "model", "icp", "refine", "filter", "total")
SETTLE = 5  # frames of each pass left out of the figures: the filter's start


def variants() -> dict[str, brickfit.TrackerConfig]:
    dense = brickfit.TrackerConfig()
    dense.segmentation_budget = 0
    return {"default": brickfit.TrackerConfig(), "dense": dense}


def make_trackers() -> dict[str, brickfit.Tracker]:
    return {name: brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"), config=c)
            for name, c in variants().items()}


def one_pass(trackers: dict[str, brickfit.Tracker], rendered: common.Rendered, rep: int,
             rows: dict[str, list[dict]]) -> None:
    """One pass over a sequence, every variant on every frame (the first turn in rotation),
    appending a row per frame after the settling frames: wall time, stages, errors."""
    names = list(trackers)
    for t in trackers.values():
        t.reset()
    for k, (f, T) in enumerate(zip(rendered.frames, rendered.truths)):
        for name in (names[(i + k + rep) % len(names)] for i in range(len(names))):
            t0 = time.perf_counter()
            est = trackers[name].update(f.rgb, f.depth, f.T_world_camera, rep * 1000.0 + f.stamp)
            wall = time.perf_counter() - t0
            if k < SETTLE:
                continue
            T_world_brick = f.T_world_camera @ T
            rows[name].append({
                "wall_s": wall, "valid": est.valid, "reinitialized": est.reinitialized,
                "distance_m": float(np.linalg.norm(T_world_brick[:2, 3] - f.T_world_camera[:2, 3])),
                "pixels": est.pixel_count, "points": est.point_count, "classified": est.classified_pixels,
                "times": {s: est.times[s] for s in STAGES},
                "centre_error_m": brickfit.centre_error(est.pose, T) if est.valid else None,
                "long_axis_error_rad": brickfit.long_axis_error(est.pose, T) if est.valid else None})


def track(rendered: list[common.Rendered], repeat: int) -> list[dict[str, list[dict]]]:
    """Per sequence, per variant, the rows of ``repeat`` passes. The passes are interleaved
    (pass 1 of every sequence, then pass 2, ...), so that a slow spell of this shared machine
    falls on every distance alike, not on one."""
    trackers = [make_trackers() for _ in rendered]
    rows: list[dict[str, list[dict]]] = [{name: [] for name in t} for t in trackers]
    for rep in range(repeat):
        for t, r, out in zip(trackers, rendered, rows):
            one_pass(t, r, rep, out)
    return rows


def summary(rows: list[dict]) -> dict:
    steady = [r for r in rows if not r["reinitialized"]] or rows
    wall = np.array([r["wall_s"] for r in steady])
    centre = [r["centre_error_m"] for r in rows if r["valid"]]
    axis = [r["long_axis_error_rad"] for r in rows if r["valid"]]
    return {
        "frames": len(rows), "valid": int(sum(r["valid"] for r in rows)),
        "estimates_per_s": float(1.0 / np.median(wall)),
        "stage_median_s": {s: float(np.median([r["times"][s] for r in steady])) for s in STAGES},
        # The binding's part: Python's wall time of update() less the C++ update's own total.
        "median_binding_s": float(np.median([r["wall_s"] - r["times"]["total"] for r in steady])),
        "median_pixels": float(np.median([r["pixels"] for r in rows])),
        "median_points": float(np.median([r["points"] for r in rows])),
        "median_classified": float(np.median([r["classified"] for r in rows])),
        "median_centre_error_m": float(np.median(centre)) if centre else None,
        "max_centre_error_m": float(np.max(centre)) if centre else None,
        "median_long_axis_error_rad": float(np.median(axis)) if axis else None,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=20, help="static frames per distance")
    ap.add_argument("--repeat", type=int, default=5, help="passes over each sequence")
    args = ap.parse_args()
    static = []
    rendered = [common.render(detection_sequence(np.radians(30.0), frames=args.frames + SETTLE, distance=d,
                                                 seed=300 + i)) for i, d in enumerate(DISTANCES_M)]
    for d, rows in zip(DISTANCES_M, track(rendered, args.repeat)):
        per = {name: summary(rs) for name, rs in rows.items()}
        static.append({"distance_m": d, **per})
        st = per["default"]["stage_median_s"]
        print(f"{d:4.1f} m: default {per['default']['estimates_per_s']:6.0f} est/s (seg {st['segmentation'] * 1e6:5.0f} "
              f"bp {st['back_projection'] * 1e6:4.0f} icp {st['icp'] * 1e6:4.0f} refine {st['refine'] * 1e6:4.0f} "
              f"kf {st['filter'] * 1e6:3.0f} us; {per['default']['median_pixels']:6.0f} px, "
              f"{per['default']['valid']}/{per['default']['frames']} valid, centre "
              f"{1e3 * (per['default']['median_centre_error_m'] or np.nan):.2f} mm) | dense "
              f"{per['dense']['estimates_per_s']:6.0f} est/s (seg "
              f"{per['dense']['stage_median_s']['segmentation'] * 1e6:5.0f} us)", flush=True)
    print("approach 2.4 m -> 0.6 m ...", flush=True)
    r = common.render(approach_sequence(start=2.4, end=0.6, seed=31), "approach")
    rows = track([r], args.repeat)[0]
    edges = np.arange(0.6, 2.41, 0.2)
    bins = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        b = {"from_m": float(lo), "to_m": float(hi)}
        for name, rs in rows.items():
            sel = [x for x in rs if lo <= x["distance_m"] < hi or (hi >= 2.4 and x["distance_m"] >= lo)]
            b[name] = summary(sel) if sel else None
        bins.append(b)
        print(f"  {lo:.1f}-{hi:.1f} m: default {b['default']['estimates_per_s']:6.0f} est/s, "
              f"dense {b['dense']['estimates_per_s']:6.0f} est/s, valid {b['default']['valid']}/{b['default']['frames']}",
              flush=True)
    approach = {name: summary(rs) for name, rs in rows.items()}
    slowest = min(b["default"]["estimates_per_s"] for b in bins)
    print(f"approach: default {approach['default']['estimates_per_s']:.0f} est/s overall, slowest bin {slowest:.0f}; "
          f"valid {approach['default']['valid']}/{approach['default']['frames']}")
    total = {row["distance_m"]: row["default"]["stage_median_s"]["total"] for row in static}
    near_over_2m = total[0.6] / total[2.0]
    print(f"the update's median cost at 0.6 m over that at 2.0 m: {near_over_2m:.2f}; the dearest distance "
          f"{max(total, key=total.get)} m, {max(total.values()) / min(total.values()):.2f}x the cheapest")
    common.write_json("stage_table.json", {
        "protocol": {"image": "640x480", "frames_per_distance": args.frames, "repeat": args.repeat,
                     "settle_frames_left_out": SETTLE, "static_seeds": [300 + i for i in range(len(DISTANCES_M))],
                     "approach_seed": 31, "threads": 1},
        "static": static, "approach": approach, "approach_bins": bins,
        "slowest_approach_bin_estimates_per_s": slowest,
        "cost_0.6m_over_2.0m": near_over_2m,
        "dearest_over_cheapest": max(total.values()) / min(total.values())})


if __name__ == "__main__":
    main()
