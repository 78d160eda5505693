"""Grasp trials on Ray (brickfit trials --backend ray): how the wall time of a 40-trial sweep
scales from 1 to 2 workers on this machine, beside the local process pool with 2 workers, and
whether every backend gave the same records (less the wall-clock fields).

Each run is ``run_trials`` of the improved (nonstop) strategy, 640x480, odometry drift 0.02,
seeds from 4000, on a local Ray started for the run (as ``brickfit trials --backend ray``
without ``--ray-address`` does; its start is in the wall time).

    python bench/ray_scaling.py [--n 40]

Saves bench/results/ray_scaling.json.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
from brickfit.trials import TrialConfig, run_trials  # noqa: E402
from sweep_speed import differing_fields, read_records  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=40)
    ap.add_argument("--seed", type=int, default=4000)
    args = ap.parse_args()
    runs = [("ray", 1), ("ray", 2), ("local", 2)]
    result: dict = {"n": args.n, "first_seed": args.seed, "resolution": "640x480", "strategy": "nonstop",
                    "odometry_drift": 0.02, "runs": {}}
    with tempfile.TemporaryDirectory() as tmp:
        seen = {}
        for backend, workers in runs:
            name = f"{backend}_{workers}"
            print(f"{name}: {args.n} trials ...", flush=True)
            t0 = time.perf_counter()
            summary = run_trials(args.n, "nonstop", args.seed, str(Path(tmp) / name), workers,
                                 TrialConfig(odometry_drift=0.02), progress=True, backend=backend)
            wall = time.perf_counter() - t0
            seen[name] = read_records(Path(tmp) / name)
            result["runs"][name] = {"backend": backend, "workers": workers, "wall_s": wall,
                                    "successes": summary["successes"]}
            print(f"{name}: {wall:.0f} s, {summary['successes']}/{args.n} lifted", flush=True)
        first = seen["ray_1"]
        result["records_identical"] = {name: sum(s in first and not differing_fields(first[s], r)
                                                 for s, r in recs.items()) for name, recs in seen.items()}
    r = result["runs"]
    result["speedup_ray_1_to_2"] = r["ray_1"]["wall_s"] / r["ray_2"]["wall_s"]
    result["ray_2_vs_local_2"] = r["ray_2"]["wall_s"] / r["local_2"]["wall_s"]
    print(f"Ray 1 -> 2 workers: {result['speedup_ray_1_to_2']:.2f}x; Ray 2 workers / local pool 2 workers: "
          f"{result['ray_2_vs_local_2']:.2f}; records identical to Ray 1 worker's: {result['records_identical']}")
    common.write_json("ray_scaling.json", result)


if __name__ == "__main__":
    main()
