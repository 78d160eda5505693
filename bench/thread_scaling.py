"""Throughput of independent trackers in Python threads (the GIL is released in update()).

T threads, each with its own kf tracker, each running the same rendered 640x480 approach
sequence (2.0 m to 0.6 m, Kinect-like noise) `--repeat` times; total estimates per second
against one thread running the same work alone, measured in the same run, alternating
(1, 2, 4 threads, then again) so that the machine's drift hits all alike. Also checks that
every threaded tracker gives bit-identical poses to the one-thread run.

    python bench/thread_scaling.py [--repeat 3] [--rounds 3] [--threads 1,2,4]
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.sim.protocols import approach_sequence  # noqa: E402


def work(frames, repeat: int) -> list[bytes]:
    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"))
    poses = []
    for r in range(repeat):
        tracker.reset()
        for k, f in enumerate(frames):
            poses.append(tracker.update(f.rgb, f.depth, f.T_world_camera, r * 100.0 + f.stamp).pose.tobytes())
    return poses


def timed(frames, repeat: int, threads: int) -> tuple[float, list[list[bytes]]]:
    out: list = [None] * threads
    start = threading.Barrier(threads + 1)

    def run(i: int) -> None:
        start.wait()
        out[i] = work(frames, repeat)

    pool = [threading.Thread(target=run, args=(i,)) for i in range(threads)]
    for t in pool:
        t.start()
    start.wait()
    t0 = time.perf_counter()
    for t in pool:
        t.join()
    return time.perf_counter() - t0, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="passes over the sequence per thread")
    ap.add_argument("--rounds", type=int, default=3, help="times each thread count is measured")
    ap.add_argument("--threads", default="1,2,4")
    args = ap.parse_args()
    counts = [int(v) for v in args.threads.split(",")]
    frames = common.render(approach_sequence(seed=7), "approach").frames
    reference = work(frames, args.repeat)
    walls: dict[int, list[float]] = {n: [] for n in counts}
    identical = True
    for _ in range(args.rounds):
        for n in counts:
            wall, poses = timed(frames, args.repeat, n)
            walls[n].append(wall)
            identical &= all(p == reference for p in poses)
    per_thread = len(frames) * args.repeat
    rows = {}
    base = None
    for n in counts:
        rate = n * per_thread / float(np.median(walls[n]))
        base = base if base is not None else rate
        rows[str(n)] = {"threads": n, "estimates": n * per_thread, "median_wall_s": float(np.median(walls[n])),
                        "estimates_per_s": rate, "speedup_vs_1": rate / base}
        print(f"{n} threads: {rate:7.0f} estimates/s in total, {rate / base:4.2f}x one thread "
              f"(median of {args.rounds} rounds, {n * per_thread} estimates each)")
    print(f"poses bit-identical to the one-thread run in every thread and round: {identical}")
    common.write_json("thread_scaling.json", {
        "benchmark": "independent kf trackers in Python threads, 640x480 approach sequence (seed 7)",
        "cpu_count": os.cpu_count(), "rounds": args.rounds, "repeat": args.repeat, "frames": len(frames),
        "bit_identical": bool(identical), "rows": rows})
    if not identical:
        sys.exit("threaded trackers differ from the one-thread run")


if __name__ == "__main__":
    main()
