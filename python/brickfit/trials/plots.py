"""Pictures of a batch of trials: the approach over time (thesis Fig. 16), the magnet's final
position on the plate (Fig. 17), and a trial seen from the robot's camera."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import numpy as np

import brickfit
from brickfit.sim.scene import PLATE_SHARE
from brickfit.strategy import StrategyConfig
from brickfit.strategy.controller import planned_distance
from brickfit.trials.scenario import TrialConfig, scaled_intrinsics


def _canvas(w: int = 640, h: int = 420) -> np.ndarray:
    return np.full((h, w, 3), 255, np.uint8)


def write_video(record: dict[str, Any], path: Path, cfg: TrialConfig, fps: float = 10.0) -> Optional[Path]:
    """The trial seen from the robot's camera, with the segmented pixels and the estimated brick
    drawn over it, as an MJPG AVI (OpenCV). Returns the path, or None if OpenCV cannot write it."""
    import cv2

    from brickfit.draw import draw_estimate

    frames = record.get("_frames") or []
    if not frames:
        return None
    h, w = frames[0][1].shape[:2]
    intr = scaled_intrinsics(w, h)
    brick = brickfit.Brick.mbzirc(cfg.colour)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (w, h))
    if not writer.isOpened():
        return None
    for t, rgb, mask, T_camera_brick in frames:
        img = draw_estimate(rgb, intr, brick, mask, T_camera_brick, None, None, [f"t = {t:.1f} s, seed {record['seed']}"])
        writer.write(cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
    writer.release()
    return path


def draw_distance(records: list[dict[str, Any]], path: Path, config: Optional[StrategyConfig] = None) -> None:
    """Fig. 16: estimated distance from the base to the brick over time, every trial, and the
    strategy's planned profile from the median start."""
    import cv2

    img = _canvas()
    x0, y0, x1, y1 = 60, 20, 620, 380
    traced = [r for r in records if r["trace"]["t"]]
    t_max = max((max(r["trace"]["t"]) for r in traced), default=1.0)
    d_max = max((max(r["trace"]["distance_est_m"]) for r in traced), default=1.0)
    cv2.rectangle(img, (x0, y0), (x1, y1), (0, 0, 0), 1)

    def points(t: np.ndarray, d: np.ndarray) -> np.ndarray:
        return np.stack([x0 + (x1 - x0) * t / t_max, y1 - (y1 - y0) * d / d_max], axis=1).astype(np.int32)

    for r in traced:
        t, d = np.array(r["trace"]["t"]), np.array(r["trace"]["distance_est_m"])
        if len(t) >= 2:
            cv2.polylines(img, [points(t, d)], False, (40, 120, 220) if r["success"] else (30, 30, 200), 1,
                          cv2.LINE_AA)
    if traced:
        start = float(np.median([r["trace"]["distance_est_m"][0] for r in traced]))
        t, d = planned_distance(start, config or StrategyConfig(), t_max)
        cv2.polylines(img, [points(t, d)], False, (60, 60, 60), 2, cv2.LINE_AA)
    cv2.putText(img, "grey: planned profile (median start); orange: trials (red: failed)", (x0 + 8, y0 + 18),
                cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, f"distance base-brick (estimated), 0..{d_max:.1f} m  vs  time 0..{t_max:.1f} s",
                (x0, y1 + 25), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.imwrite(str(path), img)


def draw_offsets(records: list[dict[str, Any]], path: Path, colour: str = "red") -> None:
    """Fig. 17: the magnet's final position relative to the plate's centre, from above (brick
    frame), with the brick's top face and the plate (``PLATE_SHARE`` of it) drawn to scale."""
    import cv2

    brick = brickfit.Brick.mbzirc(colour)
    img = _canvas(520, 420)
    c = (260, 200)
    scale = min(1200.0, 440.0 / brick.length)  # px per metre
    for share, colour_bgr in ((1.0, (60, 60, 200)), (PLATE_SHARE, (160, 160, 160))):
        hx, hy = share * brick.length / 2 * scale, share * brick.width / 2 * scale
        cv2.rectangle(img, (int(c[0] - hx), int(c[1] - hy)), (int(c[0] + hx), int(c[1] + hy)), colour_bgr, 2)
    cv2.drawMarker(img, c, (0, 0, 255), cv2.MARKER_CROSS, 16, 2)
    for r in records:
        if r["final_offset_m"] is None:
            continue
        x, y = r["final_offset_m"][:2]
        cv2.drawMarker(img, (int(c[0] + x * scale), int(c[1] - y * scale)), (200, 80, 0), cv2.MARKER_CROSS, 10, 1)
    cv2.putText(img, f"magnet at grip vs plate centre (brick frame, from above); {brick.length:.2f} x "
                f"{brick.width:.2f} m top, grey: the plate", (10, 400), cv2.FONT_HERSHEY_SIMPLEX, 0.36, (0, 0, 0), 1,
                cv2.LINE_AA)
    cv2.imwrite(str(path), img)
