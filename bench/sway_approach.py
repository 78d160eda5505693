"""The swaying approach (beyond the thesis): a camera on a robot driving at the brick over
rough ground, swaying sideways, rolling and pitching, while it aims at the brick
(``brickfit.sim.protocols.sway_sequence``: 2.4 m to 0.9 m at 0.4 m/s, sway +-8 cm at
0.7 Hz, roll and pitch up to +-2.5 deg, 640x480 at 30 frames/s, Kinect-like noise).

Bricks at yaws across -90..90 deg (0 = end-on, 90 = broadside), all four colours, each
approach ending where the brick still fits the view. Every rendered sequence is tracked
(kf) with four configurations, side by side on the same frames:

- ``thesis``: the thesis's registration, filter in the camera frame (brickfit before);
- ``refined``: ICP refined against the box and the silhouette, filter in the camera frame;
- ``refined_world``: the default: refined, filter in the world frame (``T_world_camera``);
- ``refined_world_drift``: the default given odometry with 2 cm/m drift and 3 mm / 0.3 deg
  jitter per frame instead of the true ``T_world_camera``.

Frames count where the true brick lies wholly inside the image (2 px margin); a frame is good
when it is valid and within 10 mm (centre) and 3 deg (rotation, modulo the brick's half-turn
symmetry) of the truth. Writes bench/results/sway_approach.json (summaries),
sway_approach_frames.json.gz (every frame's record) and sway_approach.png.

    python bench/sway_approach.py [--quick] [--workers 2]
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402

import brickfit  # noqa: E402
from brickfit.sim.protocols import sway_sequence  # noqa: E402

# (colour, approach's end in metres, yaws in degrees): the longer bricks end further away,
# where they still fit the 58-degree view broadside.
RUNS = [("red", 2.4, 0.9, (-90, -60, -30, 0, 30, 60, 90)),
        ("green", 2.4, 1.1, (-90, -60, -30, 0, 30, 60, 90)),
        ("blue", 2.8, 1.6, (-90, -45, 0, 45, 90)),
        ("orange", 3.2, 2.2, (-90, -45, 0, 45, 90))]
QUICK = [("red", 2.4, 0.9, (0, 90)), ("green", 2.4, 1.1, (90,))]
CONFIGS = ("thesis", "refined", "refined_world", "refined_world_drift")
DRIFT_PER_M = 0.02          # odometry drift, m per m travelled
JITTER_M, JITTER_RAD = 0.003, np.radians(0.3)
GOOD_CENTRE_M, GOOD_ANGLE_RAD = 0.010, np.radians(3.0)


def rotation_error(R_est: np.ndarray, R_true: np.ndarray) -> float:
    """Angle of R_true^T R_est, the smaller of the two readings of the symmetric brick."""
    flip = np.diag([-1.0, -1.0, 1.0])  # a half-turn about the brick's z
    best = np.inf
    for R in (R_true, R_true @ flip):
        c = (np.trace(R.T @ R_est) - 1.0) / 2.0
        best = min(best, float(np.arccos(np.clip(c, -1.0, 1.0))))
    return best


def in_view(cam: brickfit.CameraIntrinsics, brick: brickfit.Brick, T_camera_brick: np.ndarray,
            margin: float = 2.0) -> bool:
    u, v, z = common.box_corners_px(cam, brick, T_camera_brick)
    if np.any(z <= 0.05):
        return False
    return bool(u.min() >= margin and v.min() >= margin and u.max() <= cam.width - 1 - margin
                and v.max() <= cam.height - 1 - margin)


def odometry(T_world_cameras: list[np.ndarray], seed: int) -> list[np.ndarray]:
    """The camera poses as drifting, jittery odometry would give them."""
    rng = np.random.default_rng(seed + 7919)
    heading = rng.uniform(0.0, 2.0 * np.pi)
    direction = np.array([np.cos(heading), np.sin(heading), 0.0])
    out, travelled = [], 0.0
    for k, T in enumerate(T_world_cameras):
        if k:
            travelled += float(np.linalg.norm(T[:3, 3] - T_world_cameras[k - 1][:3, 3]))
        axis = rng.standard_normal(3)
        angle = abs(rng.standard_normal()) * JITTER_RAD
        D = np.eye(4)
        D[:3, :3] = common.rotation(axis, angle)
        D[:3, 3] = DRIFT_PER_M * travelled * direction + rng.standard_normal(3) * JITTER_M
        out.append(D @ T)
    return out


def config_for(name: str) -> brickfit.TrackerConfig:
    cfg = brickfit.TrackerConfig()
    cfg.refine.enabled = name != "thesis"
    cfg.world_frame_filter = name.startswith("refined_world")
    return cfg


def one_run(job: tuple[str, float, float, float, int]) -> dict[str, Any]:
    colour, start, end, yaw_deg, seed = job
    brick = brickfit.Brick.mbzirc(colour)
    cam = brickfit.CameraIntrinsics()
    t0 = time.perf_counter()
    seq = sway_sequence(np.radians(yaw_deg), brick=brick, start=start, end=end, seed=seed)
    rendered = common.render(seq)
    render_s = time.perf_counter() - t0
    odo = odometry([f.T_world_camera for f in rendered.frames], seed)
    run: dict[str, Any] = {"colour": colour, "yaw_deg": yaw_deg, "seed": seed, "start_m": start, "end_m": end,
                           "frames": len(rendered.frames), "render_s": render_s, "configs": {}}
    view = [in_view(cam, brick, T) for T in rendered.truths]
    run["frames_in_view"] = int(sum(view))
    for name in CONFIGS:
        tracker = brickfit.Tracker(cam, brick, mode="kf", config=config_for(name))
        rows = []
        for k, (f, T) in enumerate(zip(rendered.frames, rendered.truths)):
            T_wc = odo[k] if name.endswith("drift") else f.T_world_camera
            t1 = time.perf_counter()
            est = tracker.update(f.rgb, f.depth, T_wc, f.stamp)
            wall = time.perf_counter() - t1
            row = {"t_s": f.stamp, "in_view": view[k], "valid": est.valid, "status": est.status, "wall_s": wall}
            if est.valid:
                d_brick = T[:3, :3].T @ (est.pose[:3, 3] - T[:3, 3])  # the error in the brick's frame
                row.update(centre_error_m=float(np.linalg.norm(d_brick)), error_brick_m=d_brick.tolist(),
                           rotation_error_rad=rotation_error(est.pose[:3, :3], T[:3, :3]))
                if est.refined:
                    row["sigma_brick_m"] = np.sqrt(np.diag(est.pose_covariance)[:3]).tolist()
            rows.append(row)
        run["configs"][name] = {"frames": rows, **summarise_rows(rows)}
    return run


def summarise_rows(rows: list[dict[str, Any]]) -> dict[str, Any]:
    seen = [r for r in rows if r["in_view"]]
    valid = [r for r in seen if r["valid"]]
    good = [r for r in valid if r["centre_error_m"] <= GOOD_CENTRE_M and r["rotation_error_rad"] <= GOOD_ANGLE_RAD]
    err = np.array([r["centre_error_m"] for r in valid]) if valid else np.array([np.nan])
    along = np.array([abs(r["error_brick_m"][0]) for r in valid]) if valid else np.array([np.nan])
    return {"valid_share": len(valid) / max(1, len(seen)), "good_share": len(good) / max(1, len(seen)),
            "median_centre_error_m": float(np.median(err)), "p95_centre_error_m": float(np.percentile(err, 95)),
            "max_centre_error_m": float(np.max(err)), "max_error_along_length_m": float(np.max(along)),
            "median_rotation_error_rad": float(np.median([r["rotation_error_rad"] for r in valid])) if valid else None,
            "median_wall_s": float(np.median([r["wall_s"] for r in rows]))}


def aggregate(runs: list[dict[str, Any]]) -> dict[str, Any]:
    out = {}
    for name in CONFIGS:
        valid = [r for run in runs for r in run["configs"][name]["frames"] if r["in_view"] and r["valid"]]
        err = np.array([r["centre_error_m"] for r in valid])
        out[name] = {
            "runs": len(runs),
            "worst_run_good_share": min(run["configs"][name]["good_share"] for run in runs),
            "worst_run_valid_share": min(run["configs"][name]["valid_share"] for run in runs),
            "median_centre_error_m": float(np.median(err)),
            "p95_centre_error_m": float(np.percentile(err, 95)),
            "max_centre_error_m": float(err.max()),
            "max_error_along_length_m": max(run["configs"][name]["max_error_along_length_m"] for run in runs),
            "median_rotation_error_rad": float(np.median([r["rotation_error_rad"] for r in valid])),
            "median_wall_s": float(np.median([r["wall_s"] for run in runs for r in run["configs"][name]["frames"]])),
        }
    a = out["refined_world"]
    out["targets"] = {
        "every_run_98pct_good": a["worst_run_good_share"] >= 0.98,
        "p95_centre_error_le_6mm": a["p95_centre_error_m"] <= 0.006,
        "no_frame_over_15mm": a["max_centre_error_m"] <= 0.015,
        "drift_within_2mm_of_drift_free_p95": abs(out["refined_world_drift"]["p95_centre_error_m"]
                                                  - a["p95_centre_error_m"]) <= 0.002,
    }
    return out


def plot(runs: list[dict[str, Any]]) -> None:
    plt = common.pyplot()
    picks = [r for r in runs if r["colour"] == "red" and abs(r["yaw_deg"]) in (0, 90)][:2] or runs[:1]
    fig, axes = plt.subplots(len(picks), 1, figsize=(9, 3.2 * len(picks)), squeeze=False)
    for ax, run in zip(axes[:, 0], picks):
        axis = 0 if abs(run["yaw_deg"]) == 90 else 1  # broadside: the length; end-on: the width
        for name, style in (("thesis", "r-"), ("refined_world", "b-")):
            rows = [r for r in run["configs"][name]["frames"] if r["valid"]]
            ax.plot([r["t_s"] for r in rows], [r["error_brick_m"][axis] * 1e3 for r in rows], style,
                    label=f"{name}: error along the brick's {'x (length)' if axis == 0 else 'y (width)'}")
        rows = [r for r in run["configs"]["refined_world"]["frames"] if r["valid"] and "sigma_brick_m" in r]
        ax.fill_between([r["t_s"] for r in rows], [-2e3 * r["sigma_brick_m"][axis] for r in rows],
                        [2e3 * r["sigma_brick_m"][axis] for r in rows], color="b", alpha=0.15,
                        label="refined: +-2 sigma of the fit (pose_covariance)")
        ax.axhline(0, color="gray", lw=0.8)
        ax.set_title(f"{run['colour']} brick, yaw {run['yaw_deg']} deg "
                     f"({'broadside' if axis == 0 else 'end-on'}), {run['start_m']} -> {run['end_m']} m", fontsize=9)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("[mm]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    common.save_figure(fig, "sway_approach.png", "Swaying approach: the estimate's error along the weak axis, "
                       "before (thesis) and after (refined, world-frame filter)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="3 runs instead of 24")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    jobs = [(c, s, e, float(y), 100 + i) for i, (c, s, e, y) in
            enumerate((c, s, e, y) for c, s, e, ys in (QUICK if args.quick else RUNS) for y in ys)]
    print(f"swaying approach: {len(jobs)} runs on {args.workers} workers", flush=True)
    runs = []
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for run in pool.map(one_run, jobs):
            runs.append(run)
            c = run["configs"]
            print(f"  [{len(runs)}/{len(jobs)}] {run['colour']:6s} yaw {run['yaw_deg']:+4.0f}: in view "
                  f"{run['frames_in_view']}/{run['frames']}; p95 / max centre error [mm] "
                  + "  ".join(f"{n} {c[n]['p95_centre_error_m']*1e3:.1f}/{c[n]['max_centre_error_m']*1e3:.1f}"
                              f" ({c[n]['good_share']:.0%} good)" for n in CONFIGS)
                  + f"  ({time.perf_counter() - t0:.0f} s)", flush=True)
    summary = aggregate(runs)
    for name in CONFIGS:
        s = summary[name]
        print(f"{name:20s} worst run good {s['worst_run_good_share']:.1%}  p95 {s['p95_centre_error_m']*1e3:.1f} mm  "
              f"max {s['max_centre_error_m']*1e3:.1f} mm  along-length max {s['max_error_along_length_m']*1e3:.1f} mm  "
              f"{1.0 / s['median_wall_s']:.0f} est/s")
    print("targets:", summary["targets"])
    brief = [{**{k: v for k, v in run.items() if k != "configs"},
              "configs": {n: {k: v for k, v in c.items() if k != "frames"} for n, c in run["configs"].items()}}
             for run in runs]
    common.write_json("sway_approach.json", {"summary": summary, "runs": brief, "quick": args.quick,
                                             "resolution": [640, 480]})
    common.write_json("sway_approach_frames.json.gz", {"runs": runs}, indent=None)
    plot(runs)


if __name__ == "__main__":
    main()
