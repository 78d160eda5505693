"""A roofline-style statement for one kf estimate: the bytes and operations it needs, what this
machine's core allows for them, and how far the tracker is from that.

Measured here, one thread: the core's streaming bandwidth (numpy copy of 256 MB), the rate of
independent random cache-line fetches (numpy gather over 256 MB, one 8-byte load per 64-byte
line), and float32 matrix-multiply throughput (OpenBLAS, one thread: the vector units' peak).
Per estimate, from the tracker's own counters on rendered 640x480 frames (red brick, yaw 30 deg,
1.0 m and 0.6 m, kf, after the filter settled): pixels classified, points, ICP iterations,
refinement steps and outline pixels; operation counts per unit from the code (the constants
below, each derived in its comment). Saves bench/results/roofline.json.

    python bench/roofline.py [--frames 20]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: one thread, as the tracker
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.sim.protocols import detection_sequence  # noqa: E402

# Operations (floating-point or integer, each add, multiply, compare or load counted once) per
# unit of work, read off the implementation:
CLASSIFY_OPS = 10          # a pixel: 3 loads, block index (5 shifts/ors), code lookup, test
ICP_OPS = 110              # a point and iteration: 4x4 transform (28), three face grids (3 x 22: index,
#                            clamp, round, distance), the correspondence's copy (6), Umeyama's sums (10)
REFINE_POINT_OPS = 120     # a point and linearisation: to the brick frame (18), closest visible face
#                            (3 x 12), Huber weight and cost (10), up to 3 rows of 1 + 3 + 6 + 4 MACs (2 ops each)
REFINE_EDGE_OPS = 90       # an outline pixel and linearisation: nearest of <= 6 hull edges (6 x 10),
#                            6 derivative rows (18), 21 MACs of w J^T J, gradient (12)
REFINE_POSE_OPS = 2500     # a linearisation's fixed part: 7 projections of 8 corners, hull, 6x6 LDLT
FILTER_OPS = 12 ** 3 * 6   # predict and update: a few 12x12 products and a 6x6 inverse


def peaks() -> dict:
    n = 1 << 25  # 32 Mi float64 = 256 MB
    a = np.ones(n)
    b = np.empty_like(a)
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        np.copyto(b, a)
        best = min(best, time.perf_counter() - t0)
    bandwidth = 2 * a.nbytes / best  # read + write
    rng = np.random.default_rng(0)
    idx = rng.integers(0, n // 8, 1 << 22) * 8  # one element per 64-byte line, random lines
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        a.take(idx).sum()
        best = min(best, time.perf_counter() - t0)
    line_fetch = best / idx.size
    m = np.ones((1024, 1024), np.float32)
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        m @ m
        best = min(best, time.perf_counter() - t0)
    flops = 2 * 1024 ** 3 / best
    return {"stream_bandwidth_B_per_s": bandwidth, "random_line_fetch_s": line_fetch,
            "float32_gemm_flop_per_s": flops}


def work(distance: float, frames: int) -> dict:
    r = common.render(detection_sequence(np.radians(30.0), frames=frames + 5, distance=distance, seed=400))
    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"))
    budget = tracker.config.segmentation_budget
    rows = []
    for rep in range(5):
        tracker.reset()
        for k, f in enumerate(r.frames):
            t0 = time.perf_counter()
            est = tracker.update(f.rgb, f.depth, f.T_world_camera, rep * 100.0 + f.stamp)
            wall = time.perf_counter() - t0
            if k >= 5 and est.valid and not est.reinitialized:
                x, y, w, h = est.roi
                rows.append({"wall_s": wall, "classified": est.classified_pixels, "points": est.point_count,
                             "icp_iterations": est.iterations, "refine_steps": est.refine_iterations,
                             "outline": est.outline_points, "roi_area": w * h})
    med = {k: float(np.median([x[k] for x in rows])) for k in rows[0]}
    step = max(1, math.ceil(math.sqrt(med["roi_area"] / budget))) if budget else 1
    linearisations = med["refine_steps"] + 1  # one per step (more when a step is halved) and the first
    ops = (med["classified"] * CLASSIFY_OPS + med["points"] * med["icp_iterations"] * ICP_OPS
           + linearisations * (med["points"] * REFINE_POINT_OPS + med["outline"] * REFINE_EDGE_OPS + REFINE_POSE_OPS)
           + FILTER_OPS)
    useful_bytes = 3 * med["classified"] + 4 * med["points"]
    # Cache lines: the sampled rows are read in full where samples are closer than a line (3 B
    # per pixel, 64 B lines); each point's depth is a line of its own once points are 16 px apart.
    colour_lines = med["classified"] * min(1.0, 3 * step / 64)
    depth_lines = med["points"]
    return {"distance_m": distance, **med, "grid_step_px": step, "operations": ops, "useful_bytes": useful_bytes,
            "cache_lines": colour_lines + depth_lines, "median_wall_s": med["wall_s"], "estimates": len(rows)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=20)
    args = ap.parse_args()
    hw = peaks()
    print(f"this core: stream {hw['stream_bandwidth_B_per_s'] / 1e9:.1f} GB/s, random line fetch "
          f"{hw['random_line_fetch_s'] * 1e9:.1f} ns (independent), float32 GEMM "
          f"{hw['float32_gemm_flop_per_s'] / 1e9:.1f} GFLOP/s", flush=True)
    rows = []
    for d in (1.0, 0.6):
        w = work(d, args.frames)
        t_bytes = w["cache_lines"] * 64 / hw["stream_bandwidth_B_per_s"]
        t_lines = w["cache_lines"] * hw["random_line_fetch_s"]
        t_ops = w["operations"] / hw["float32_gemm_flop_per_s"]
        w.update({"floor_bandwidth_s": t_bytes, "floor_line_fetches_s": t_lines, "floor_operations_s": t_ops,
                  "floor_s": max(t_lines, t_ops), "from_the_floor": w["median_wall_s"] / max(t_lines, t_ops)})
        rows.append(w)
        print(f"{d:.1f} m: {w['classified']:.0f} pixels classified (grid step {w['grid_step_px']} px), "
              f"{w['points']:.0f} points, ICP {w['icp_iterations']:.0f} iterations, {w['refine_steps']:.0f} "
              f"refinement steps -> {w['operations'] / 1e6:.2f} Mop, {w['useful_bytes'] / 1e3:.1f} kB needed, "
              f"{w['cache_lines']:.0f} cache lines; floors: lines {t_lines * 1e6:.1f} us, bandwidth "
              f"{t_bytes * 1e6:.1f} us, operations {t_ops * 1e6:.1f} us; measured {w['median_wall_s'] * 1e6:.0f} us "
              f"= {w['from_the_floor']:.0f}x the floor", flush=True)
    common.write_json("roofline.json", {
        "protocol": {"image": "640x480", "frames": args.frames, "repeat": 5, "seed": 400, "threads": 1},
        "ops_per_unit": {"classify_pixel": CLASSIFY_OPS, "icp_point_iteration": ICP_OPS,
                         "refine_point": REFINE_POINT_OPS, "refine_edge_pixel": REFINE_EDGE_OPS,
                         "refine_linearisation": REFINE_POSE_OPS, "filter": FILTER_OPS},
        "hardware": hw, "estimates": rows})


if __name__ == "__main__":
    main()
