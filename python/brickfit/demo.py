"""The README's main job for now: track a brick over a rendered approach (thesis Figs. 13-14)."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Optional

import numpy as np

import brickfit
from brickfit.draw import draw_estimate, save_rgb
from brickfit.sim.protocols import approach_sequence
from brickfit.viewer import RerunView, open_view


def _log_frame(view: RerunView, k: int, frame, tracker: brickfit.Tracker, est, T_true: np.ndarray, rec: dict) -> None:
    """One frame of the demo in the rerun view (world frame: the simulator's)."""
    T_wc = frame.T_world_camera
    view.set_time(frame.stamp, k)
    view.camera(tracker.camera, T_wc, frame.rgb, frame.depth, tracker.mask())
    view.points(tracker.scene_points(), T_wc)
    view.brick("estimate", tracker.brick, T_wc @ est.pose if est.valid else None, est.status, colour=(0, 220, 0))
    view.brick("brick", tracker.brick, T_wc @ T_true, "truth", path="world/truth", colour=(60, 90, 255))
    view.scalar("error/centre_mm", 1e3 * rec["centre_error_m"] if est.valid else None)
    view.scalar("error/long_axis_deg", float(np.degrees(rec["long_axis_error_rad"])) if est.valid else None)
    view.scalar("distance_m", rec["distance_m"])
    view.scalar("update_ms", 1e3 * rec["update_s"])


def run_demo(out: str = "out/demo", mode: str = "kf", frames: Optional[int] = None, seed: int = 0,
             colour: str = "red", speed: float = 0.5, rerun: bool = False, rerun_save: Optional[str] = None) -> int:
    """Renders the approach from 2.0 m to 0.6 m at ``speed`` m/s and 30 frames/s (the first
    ``frames`` frames only, when given), tracks every frame, prints the error against ground
    truth and the rate, and writes ``overlay.png`` and ``track.json``. ``rerun`` spawns a rerun
    viewer, ``rerun_save`` writes an .rrd file (brickfit.viewer: the images, the mask, the
    points, the fitted and the true box, the errors over time)."""
    if frames is not None and frames < 1:
        raise ValueError(f"frames: expected at least 1, got {frames}")
    view = open_view("brickfit demo", rerun, rerun_save)
    try:
        return _run(out, mode, frames, seed, colour, speed, view, rerun_save)
    finally:
        if view is not None:
            view.close()


def _run(out: str, mode: str, frames: Optional[int], seed: int, colour: str, speed: float,
         view: Optional[RerunView], rerun_save: Optional[str]) -> int:
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    brick = brickfit.Brick.mbzirc(colour)
    start, end, fps = 2.0, 0.6, 30.0
    seq = approach_sequence(start=start, end=end, speed=speed, brick=brick, seed=seed, fps=fps)
    if frames is not None:
        del seq.T_world_cameras[frames:]
    camera = seq.camera.intrinsics
    tracker = brickfit.Tracker(camera, brick, mode=mode)
    print(f"brickfit {brickfit.__version__}: {mode} tracking of the {colour} brick, camera "
          f"approaching from {start} m to {end} m ({len(seq)} frames at {speed:.2f} m/s)")
    print(f"{'frame':>5} {'dist m':>7} {'valid':>5} {'centre mm':>9} {'axis deg':>8} {'rms mm':>7} "
          f"{'ms':>6} {'est/s':>6}  status")
    records, picture = [], None
    t_render = 0.0
    for k in range(len(seq)):
        t0 = time.perf_counter()
        frame = seq.camera.render(seq.scene, seq.T_world_cameras[k], stamp=k / fps)
        t_render += time.perf_counter() - t0
        T_true = seq.truth(frame)
        est = tracker.update(frame.rgb, frame.depth, frame.T_world_camera, frame.stamp)
        # Horizontal distance from the camera to the brick's centre, in the world.
        dist = float(np.linalg.norm((frame.T_world_camera @ T_true)[:2, 3] - frame.T_world_camera[:2, 3]))
        rec = {"frame": k, "stamp": frame.stamp, "distance_m": dist, "valid": est.valid,
               "status": est.status, "reinitialized": est.reinitialized,
               "update_s": est.times["total"], "stage_s": est.times, "rms_m": est.rms,
               "points": est.point_count, "icp_iterations": est.iterations,
               "T_camera_brick": est.pose.tolist(), "T_camera_brick_true": T_true.tolist()}
        if est.valid:
            rec["centre_error_m"] = brickfit.centre_error(est.pose, T_true)
            rec["long_axis_error_rad"] = brickfit.long_axis_error(est.pose, T_true)
        records.append(rec)
        if view is not None:
            _log_frame(view, k, frame, tracker, est, T_true, rec)
        c = f"{rec['centre_error_m'] * 1e3:9.2f}" if est.valid else f"{'-':>9}"
        a = f"{np.degrees(rec['long_axis_error_rad']):8.2f}" if est.valid else f"{'-':>8}"
        print(f"{k:5d} {dist:7.2f} {str(est.valid):>5} {c} {a} {est.rms * 1e3:7.2f} "
              f"{est.times['total'] * 1e3:6.2f} {1.0 / est.times['total']:6.0f}  {est.status}"
              f"{' (re-initialised)' if est.reinitialized else ''}", flush=True)
        if k == len(seq) // 2 or picture is None:
            picture = draw_estimate(
                frame.rgb, camera, brick, tracker.mask(), est.pose if est.valid else None,
                tracker.model_points() if est.valid else None, T_true,
                [f"frame {k}, {dist:.2f} m, {mode}",
                 f"centre error {rec.get('centre_error_m', float('nan')) * 1e3:.1f} mm, "
                 f"axis {np.degrees(rec.get('long_axis_error_rad', float('nan'))):.2f} deg",
                 "cyan: mask  yellow: model  green: estimate  blue: truth"])
    seq.close()

    valid = [r for r in records if r["valid"]]
    times = np.array([r["update_s"] for r in records])
    summary = {
        "mode": mode, "colour": colour, "frames": len(records), "valid": len(valid),
        "median_centre_error_m": float(np.median([r["centre_error_m"] for r in valid])) if valid else None,
        "median_long_axis_error_rad": float(np.median([r["long_axis_error_rad"] for r in valid])) if valid else None,
        "median_update_s": float(np.median(times)),
        "median_estimates_per_s": float(1.0 / np.median(times)),
        "render_s_per_frame": t_render / len(records),
    }
    (out_dir / "track.json").write_text(json.dumps({"summary": summary, "frames": records}, indent=1))
    save_rgb(str(out_dir / "overlay.png"), picture)
    med_c = summary["median_centre_error_m"]
    med_a = summary["median_long_axis_error_rad"]
    print(f"valid {len(valid)}/{len(records)} frames; median centre error "
          f"{(med_c or float('nan')) * 1e3:.2f} mm, long-axis error {np.degrees(med_a or float('nan')):.2f} deg; "
          f"median update {summary['median_update_s'] * 1e3:.2f} ms = {summary['median_estimates_per_s']:.0f} "
          f"estimates/s (rendering took {summary['render_s_per_frame'] * 1e3:.0f} ms/frame, not counted)")
    print(f"wrote {out_dir / 'overlay.png'} and {out_dir / 'track.json'}"
          + (f"; the rerun recording {rerun_save} (open it with: rerun {rerun_save})" if rerun_save else ""))
    return 0 if len(valid) == len(records) else 1
