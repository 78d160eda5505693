"""Heap allocations per kf update in steady state, by library (brickfit's own, PCL's, OpenCV's),
and per stage alone: runs the C++ counter (cpp/tests/test_allocations.cpp, the C allocator
interposed) and saves its figures to bench/results/allocations.json.

    python bench/allocations.py [--binary build/core/cpp/tests/brickfit_allocation_tests]

Build it first: make test-cpp (or cmake --build build/core --target brickfit_allocation_tests).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import common  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--binary", default=str(HERE.parent / "build/core/cpp/tests/brickfit_allocation_tests"))
    args = ap.parse_args()
    if not Path(args.binary).exists():
        sys.exit(f"--binary: {args.binary} does not exist; build it with `make test-cpp`")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "allocations.json"
        proc = subprocess.run([args.binary], env={**os.environ, "BRICKFIT_ALLOCATIONS_JSON": str(out)},
                              capture_output=True, text=True)
        print(proc.stdout[-2000:])
        if proc.returncode != 0 or not out.exists():
            sys.exit(f"the allocation counter failed (rc {proc.returncode}):\n{proc.stderr[-2000:]}")
        per_call = json.loads(out.read_text())
    common.write_json("allocations.json", {
        "benchmark": "heap allocations per call in steady state (malloc family interposed), 640x480 ray-cast "
                     "frames of the red brick at 1 m (cpp/tests/test_allocations.cpp)",
        "per_call": per_call,
        "attribution": "by a thread-local tag the core sets around PCL's registration calls and OpenCV's calls; "
                       "allocations on other threads while counting are OpenCV's worker pool"})


if __name__ == "__main__":
    main()
