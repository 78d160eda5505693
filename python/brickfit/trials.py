"""The grasp-trial runner behind ``brickfit trials``: many randomised trials, in parallel,
one JSON line each, a summary, a table and pictures (thesis Figs. 16-17)."""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any, Optional

import numpy as np

from brickfit.sim.robot import BaseLimits
from brickfit.sim.trial import TrialConfig, run_trial, scaled_intrinsics
from brickfit.strategy.grasp import StrategyConfig


def _run(cfg: TrialConfig) -> dict[str, Any]:
    return run_trial(cfg)


def write_video(record: dict[str, Any], path: Path, brick_colour: str, fps: float = 10.0) -> Optional[Path]:
    """The trial seen from the robot's camera, with the segmented pixels and the estimated brick
    drawn over it, as an MJPG AVI (OpenCV). Returns the path, or None if OpenCV cannot write it."""
    import cv2

    from brickfit import Brick
    from brickfit.draw import draw_estimate

    frames = record.get("_frames") or []
    if not frames:
        return None
    h, w = frames[0][1].shape[:2]
    intr = scaled_intrinsics(w, h)
    brick = Brick.mbzirc(brick_colour)
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (w, h))
    if not writer.isOpened():
        return None
    for t, rgb, mask, T_world_brick, T_world_camera in frames:
        T = None if T_world_brick is None else np.linalg.inv(T_world_camera) @ T_world_brick
        img = draw_estimate(rgb, intr, brick, mask, T, None, None, [f"t = {t:.1f} s, seed {record['seed']}"])
        writer.write(cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
    writer.release()
    return path


def summarise(records: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in records if r["success"]]
    times = [r["time_to_grasp_s"] for r in ok]
    offsets = [r["final_offset_norm_m"] for r in ok if r["final_offset_norm_m"] is not None]
    rates = [r["tracker_estimates_per_s"] for r in records if r["tracker_estimates_per_s"]]
    return {
        "n": len(records), "successes": len(ok),
        "success_rate": len(ok) / len(records) if records else 0.0,
        "median_time_to_grasp_s": float(np.median(times)) if times else None,
        "p90_time_to_grasp_s": float(np.percentile(times, 90)) if times else None,
        "median_time_base_stopped_s": float(np.median([r["time_base_stopped_s"] for r in ok])) if ok else None,
        "median_offset_m": float(np.median(offsets)) if offsets else None,
        "median_tracker_estimates_per_s": float(np.median(rates)) if rates else None,
        "failures": {r["seed"]: r["final_stage"] for r in records if not r["success"]},
    }


def run_trials(n: int, strategy: str, seed: int = 0, out: Optional[str] = None, workers: int = 1,
               base: TrialConfig = TrialConfig(), progress: bool = True, video: bool = False) -> dict[str, Any]:
    """Runs ``n`` trials with seeds seed .. seed + n - 1; writes ``trials.jsonl``,
    ``summary.json`` and pictures into ``out`` when given, and with ``video`` a video of the
    first trial from the robot's camera. Returns the summary."""
    if n < 1:
        raise ValueError(f"n: expected at least 1 trial, got {n}")
    if workers < 1:
        raise ValueError(f"workers: expected at least 1, got {workers}")
    configs = [replace(base, seed=seed + i, strategy=strategy) for i in range(n)]
    out_dir = Path(out) if out else None
    if out_dir:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "trials.jsonl").write_text("")
    records: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    first = None
    if video and out_dir:
        first = run_trial(configs[0], record_frames=True)
        write_video(first, out_dir / f"trial_{configs[0].seed}.avi", base.colour)
        first.pop("_frames", None)
        configs = configs[1:]
    with ProcessPoolExecutor(max_workers=workers) if workers > 1 else _Serial() as pool:
        for rec in _chain(first, pool.map(_run, configs)):
            records.append(rec)
            if out_dir:
                with open(out_dir / "trials.jsonl", "a") as f:
                    f.write(json.dumps(rec) + "\n")
            if progress:
                done = len(records)
                bar = "#" * int(30 * done / n)
                ok = sum(r["success"] for r in records)
                eta = (time.perf_counter() - t0) / done * (n - done)
                sys.stderr.write(f"\r[{bar:<30}] {done}/{n} trials, {ok} grasped, eta {eta:4.0f} s")
                sys.stderr.flush()
    if progress:
        sys.stderr.write("\n")
    summary = summarise(records)
    summary.update(strategy=strategy, seed=seed, wall_s=time.perf_counter() - t0,
                   config=asdict(base) | {"strategy": strategy})
    if out_dir:
        (out_dir / "summary.json").write_text(json.dumps(summary, indent=1))
        draw_distance(records, out_dir / "distance.png")
        draw_offsets(records, out_dir / "offsets.png")
    print_table(records, summary)
    return summary


def print_table(records: list[dict[str, Any]], summary: dict[str, Any]) -> None:
    print(f"{'seed':>5} {'ok':>3} {'grasp s':>8} {'stopped s':>9} {'offset cm':>9} {'est/s':>6} {'reinit':>6}  final stage")
    for r in records:
        g = f"{r['time_to_grasp_s']:8.2f}" if r["time_to_grasp_s"] is not None else f"{'-':>8}"
        o = f"{100 * r['final_offset_norm_m']:9.1f}" if r["final_offset_norm_m"] is not None else f"{'-':>9}"
        e = f"{r['tracker_estimates_per_s']:6.0f}" if r["tracker_estimates_per_s"] else f"{'-':>6}"
        print(f"{r['seed']:5d} {'yes' if r['success'] else 'no':>3} {g} {r['time_base_stopped_s']:9.2f} {o} {e} "
              f"{r['reinitialisations']:6d}  {r['final_stage']}")
    s = summary
    fmt = lambda v, k=1.0, f="{:.2f}": "-" if v is None else f.format(v * k)  # noqa: E731
    print(f"{s['strategy'] if 'strategy' in s else ''}: {s['successes']}/{s['n']} grasped "
          f"({100 * s['success_rate']:.0f} %), time to grasp median {fmt(s['median_time_to_grasp_s'])} s, "
          f"p90 {fmt(s['p90_time_to_grasp_s'])} s, median offset {fmt(s['median_offset_m'], 100, '{:.1f}')} cm")


def _chain(first, rest):
    if first is not None:
        yield first
    yield from rest


class _Serial:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def map(self, fn, items):
        return map(fn, items)


def _canvas(w: int = 640, h: int = 420) -> np.ndarray:
    return np.full((h, w, 3), 255, np.uint8)


def draw_distance(records: list[dict[str, Any]], path: Path) -> None:
    """Fig. 16: estimated distance from the base to the brick over time, every trial."""
    import cv2

    img = _canvas()
    x0, y0, x1, y1 = 60, 20, 620, 380
    t_max = max((max(r["trace"]["t"]) for r in records if r["trace"]["t"]), default=1.0)
    d_max = max((max(r["trace"]["distance_est_m"]) for r in records if r["trace"]["t"]), default=1.0)
    cv2.rectangle(img, (x0, y0), (x1, y1), (0, 0, 0), 1)
    for r in records:
        t = np.array(r["trace"]["t"])
        d = np.array(r["trace"]["distance_est_m"])
        if len(t) < 2:
            continue
        pts = np.stack([x0 + (x1 - x0) * t / t_max, y1 - (y1 - y0) * d / d_max], axis=1).astype(np.int32)
        cv2.polylines(img, [pts], False, (40, 120, 220) if r["success"] else (30, 30, 200), 1, cv2.LINE_AA)
    # The planned profile from the median start: accelerate at the base's limit, cruise, brake
    # at 0.8 m/s^2 to the stand-off (the strategy's own numbers).
    starts = [r["trace"]["distance_est_m"][0] for r in records if r["trace"]["t"]]
    if starts:
        cfg, limits = StrategyConfig(), BaseLimits()
        d, v, t, dt, plan = float(np.median(starts)), 0.0, 0.0, 1.0 / 30.0, []
        while t < t_max:
            remaining = max(0.0, d - cfg.standoff)
            v = min(v + limits.max_accel * dt, cfg.cruise_speed, np.sqrt(2 * 0.8 * remaining))
            d -= v * dt
            t += dt
            plan.append((x0 + (x1 - x0) * t / t_max, y1 - (y1 - y0) * d / d_max))
        cv2.polylines(img, [np.array(plan, np.int32)], False, (60, 60, 60), 2, cv2.LINE_AA)
    cv2.putText(img, "grey: planned profile (median start); orange: trials (red: failed)", (x0 + 8, y0 + 18),
                cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, f"distance base-brick (estimated), 0..{d_max:.1f} m  vs  time 0..{t_max:.1f} s",
                (x0, y1 + 25), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.imwrite(str(path), img)


def draw_offsets(records: list[dict[str, Any]], path: Path) -> None:
    """Fig. 17: the magnet's final position relative to the plate's centre, from above (brick frame)."""
    import cv2

    img = _canvas(520, 420)
    c, scale = (260, 200), 1200.0  # px per metre
    cv2.rectangle(img, (int(c[0] - 0.15 * scale), int(c[1] - 0.10 * scale)),
                  (int(c[0] + 0.15 * scale), int(c[1] + 0.10 * scale)), (60, 60, 200), 2)
    cv2.drawMarker(img, c, (0, 0, 255), cv2.MARKER_CROSS, 16, 2)
    for r in records:
        if r["final_offset_m"] is None:
            continue
        x, y = r["final_offset_m"][:2]
        cv2.drawMarker(img, (int(c[0] + x * scale), int(c[1] - y * scale)), (200, 80, 0), cv2.MARKER_CROSS, 10, 1)
    cv2.putText(img, "magnet at grip vs plate centre (brick frame, from above); box: the 0.30 x 0.20 m top",
                (10, 400), cv2.FONT_HERSHEY_SIMPLEX, 0.38, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.imwrite(str(path), img)
