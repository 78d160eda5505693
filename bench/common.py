"""Shared pieces of the benchmark scripts: rendering, timing, metadata, JSON output."""

from __future__ import annotations

import importlib.metadata
import json
import platform
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

import numpy as np

import brickfit

RESULTS = Path(__file__).resolve().parent / "results"


@dataclass
class Rendered:
    frames: list
    truths: list  # T_camera_brick per frame


def render(seq, label: str = "") -> Rendered:
    """Renders a brickfit.sim.protocols sequence with progress dots, then closes its scene."""
    frames, truths = [], []
    t0 = time.perf_counter()
    for k, f in enumerate(seq):
        frames.append(f)
        truths.append(seq.truth(f))
        if label and (k + 1) % 20 == 0:
            print(f"  rendering {label}: {k + 1}/{len(seq)} frames", flush=True)
    seq.close()
    if label:
        print(f"  rendered {label}: {len(frames)} frames in {time.perf_counter() - t0:.1f} s", flush=True)
    return Rendered(frames, truths)


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """The rotation matrix of ``angle`` radians about ``axis`` (any length; Rodrigues)."""
    a = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def box_corners_px(cam: brickfit.CameraIntrinsics, brick: brickfit.Brick,
                   T_camera_brick: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """u, v (pixels) and z (metres, camera frame) of the brick's 8 corners."""
    half = np.array([brick.length, brick.width, brick.height]) / 2
    corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * half
    p = corners @ T_camera_brick[:3, :3].T + T_camera_brick[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        return cam.fx * p[:, 0] / p[:, 2] + cam.cx, cam.fy * p[:, 1] / p[:, 2] + cam.cy, p[:, 2]


def pose_errors(T_est: np.ndarray, T_true: np.ndarray) -> tuple[float, float]:
    return brickfit.centre_error(T_est, T_true), brickfit.long_axis_error(T_est, T_true)


def track(rendered: Rendered, mode: str, config: brickfit.TrackerConfig | None = None,
          frames: Iterable[int] | None = None, thesis_rms: bool = False) -> list[dict[str, Any]]:
    """Runs a fresh tracker over the frames; one record per frame."""
    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"), mode=mode,
                               config=config)
    return run_tracker(tracker, rendered, frames, thesis_rms)


def run_tracker(tracker: brickfit.Tracker, rendered: Rendered, frames: Iterable[int] | None = None,
                thesis_rms: bool = False) -> list[dict]:
    """One record per frame; with thesis_rms, eq. (12) in the thesis's direction too
    (Tracker.thesis_rms, computed after the timed update)."""
    out = []
    for k in (frames if frames is not None else range(len(rendered.frames))):
        f, T_true = rendered.frames[k], rendered.truths[k]
        t0 = time.perf_counter()
        est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
        wall = time.perf_counter() - t0
        rec = {"frame": k, "valid": est.valid, "status": est.status, "reinitialized": est.reinitialized,
               "wall_s": wall, "times_s": est.times, "rms_m": est.rms, "iterations": est.iterations,
               "points": est.point_count}
        if est.valid:
            c, a = pose_errors(est.pose, T_true)
            rec.update(centre_error_m=c, long_axis_error_rad=a, position_camera_m=est.pose[:3, 3].tolist())
            if thesis_rms:
                rec["thesis_rms_m"] = tracker.thesis_rms(f.depth)
        out.append(rec)
    return out


def summarise(records: list[dict], steady_only: bool = True) -> dict[str, Any]:
    valid = [r for r in records if r["valid"]]
    timed = [r for r in records if not (steady_only and r["reinitialized"])] or records
    wall = np.array([r["wall_s"] for r in timed])
    return {
        "frames": len(records),
        "valid": len(valid),
        "median_wall_s": float(np.median(wall)),
        "estimates_per_s": float(1.0 / np.median(wall)),
        "median_centre_error_m": float(np.median([r["centre_error_m"] for r in valid])) if valid else None,
        "p90_centre_error_m": float(np.percentile([r["centre_error_m"] for r in valid], 90)) if valid else None,
        "median_long_axis_error_rad": float(np.median([r["long_axis_error_rad"] for r in valid])) if valid else None,
        "median_rms_m": float(np.median([r["rms_m"] for r in valid])) if valid else None,
    }


def metadata() -> dict[str, Any]:
    def version(dist: str) -> str | None:
        try:
            return importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:  # optional peers
            return None

    cpu = ""
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        cpu = platform.processor()
    pcl = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "libpcl-dev"], capture_output=True, text=True).stdout
    return {
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "cpu": cpu,
        "cores": __import__("os").cpu_count(),
        "os": platform.platform(),
        "python": sys.version.split()[0],
        "brickfit": brickfit.__version__,
        "numpy": np.__version__,
        "opencv_python_headless": version("opencv-python-headless"),
        "pybullet": version("pybullet"),
        "open3d": version("open3d"),
        "small_gicp": version("small-gicp"),
        "scipy": version("scipy"),
        "libpcl_dev": pcl or None,
        "threads": 1,
    }


def write_json(name: str, payload: dict[str, Any], out_dir: Path = RESULTS, indent: int | None = 1) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / name
    text = json.dumps({"meta": metadata(), **payload}, indent=indent)
    if name.endswith(".gz"):
        import gzip

        path.write_bytes(gzip.compress(text.encode(), mtime=0))
    else:
        path.write_text(text)
    print(f"wrote {path}")
    return path


def pyplot():
    """matplotlib's pyplot on the headless Agg backend (a benchmark-only extra)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, name: str, title: str) -> Path:
    fig.suptitle(title)
    fig.tight_layout()
    path = RESULTS / name
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")
    return path
