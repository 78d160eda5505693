"""``brickfit stockpile``: every brick of a rendered MBZIRC-like stockpile tracked as the camera
drives past (brickfit.MultiTracker), scored against the simulator's truth."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Optional

import cv2
import numpy as np

import brickfit
from brickfit.draw import draw_tracks, save_rgb
from brickfit.multi.scoring import Scorer
from brickfit.sim.stockpile import stockpile_sequence


def run_stockpile(out: str = "out/stockpile", seed: int = 0, duration: float = 6.0, video: bool = False,
                  frames: Optional[int] = None) -> int:
    """Renders the stockpile sequence of ``seed`` (``duration`` s at 30 Hz, 640x480, Kinect-like
    noise), tracks every frame, prints a line per second and the score, and writes
    ``tracks.jsonl`` (per frame: every track's id, colour, status, validity, T_world_brick,
    sigma), ``summary.json``, ``overlay.png`` (the middle frame with the boxes) and, with
    ``video``, ``tracks.avi``."""
    if not (isinstance(duration, (int, float)) and 1.0 / 30.0 <= duration <= 600.0):
        raise ValueError(f"duration: expected seconds in [1/30, 600] (one frame at least), got {duration!r}")
    if frames is not None and frames < 1:
        raise ValueError(f"frames: expected at least 1, got {frames}")
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    seq = stockpile_sequence(seed=seed, duration=duration)
    try:
        return _run(seq, out_dir, seed, video, frames)
    finally:
        seq.close()


def _run(seq, out_dir: Path, seed: int, video: bool, frames: Optional[int]) -> int:
    if frames is not None:
        del seq.T_world_cameras[frames:]
    cam = seq.camera.intrinsics
    mt = brickfit.MultiTracker(cam)
    scorer = Scorer(cam, seq.colours)
    bricks = {b.name: b for b in mt.bricks}
    writer = None
    times = []
    print(f"brickfit {brickfit.__version__}: {len(seq.colours)} bricks in a stockpile, the camera driving past "
          f"({len(seq)} frames at 30 Hz)")
    with open(out_dir / "tracks.jsonl", "w") as log:
        for k, frame in enumerate(seq):
            t0 = time.perf_counter()
            tracks = mt.update(frame.rgb, frame.depth, T_world_camera=frame.T_world_camera, stamp=frame.stamp)
            times.append(time.perf_counter() - t0)
            scorer.add(frame, tracks)
            log.write(json.dumps({"frame": k, "stamp": frame.stamp, "tracks": [
                {"id": t.id, "colour": t.colour, "status": t.status, "valid": t.valid,
                 "visible_fraction": t.visible_fraction, "T_world_brick": t.T_world_brick.tolist(),
                 "sigma": t.sigma.tolist()} for t in tracks]}) + "\n")
            lines = [f"frame {k}, {sum(t.valid for t in tracks)} valid of {len(tracks)} tracks, "
                     f"{1e3 * times[-1]:.1f} ms", "thick: valid  thin: not trusted"]
            if video or k == len(seq) // 2:
                picture = draw_tracks(frame.rgb, cam, tracks, bricks, lines)
                if k == len(seq) // 2:
                    save_rgb(str(out_dir / "overlay.png"), picture)
                if video:
                    if writer is None:
                        writer = cv2.VideoWriter(str(out_dir / "tracks.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 30.0,
                                                 (cam.width, cam.height))
                    writer.write(cv2.cvtColor(picture, cv2.COLOR_RGB2BGR))
            if k % 30 == 0:
                print(f"  t = {frame.stamp:4.1f} s: {len(tracks)} tracks ({sum(t.valid for t in tracks)} valid), "
                      f"{1e3 * times[-1]:.1f} ms", flush=True)
    if writer is not None:
        writer.release()
    summary = {"seed": seed, "frames": len(times), "bricks": len(seq.colours), **scorer.result.summary(),
               "median_update_s": float(np.median(times)), "frames_per_s": float(1.0 / np.median(times))}
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    share = summary["good_share"]
    print(f"{summary['good']}/{summary['half_visible']} half-visible bricks within 10 mm and 3 deg"
          f" ({100 * share:.1f} %)" if share is not None else "no brick was half visible", end="")
    print(f"; {summary['wrong_valid']} of {summary['valid_poses']} valid poses more than 3 cm off; "
          f"{summary['identity_switches']} identity switches; {summary['frames_per_s']:.0f} frames/s; "
          f"wrote {out_dir}/")
    return 0
