"""Runs every Python benchmark (E1-E3, the tracking rate, the peers) and writes the report.

    python bench/run_all.py          # after `make bench-cpp` for the C++ figures

Progress goes to the terminal; JSON, PNG and REPORT.md go to bench/results/.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCRIPTS = ["tracking_rate.py", "e1_detection.py", "e2_approach.py", "e3_bricks_and_distances.py", "sway_approach.py",
           "peers.py",
           "report.py"]


def main() -> int:
    t_all = time.perf_counter()
    for i, script in enumerate(SCRIPTS, 1):
        print(f"\n=== [{i}/{len(SCRIPTS)}] {script} ===", flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call([sys.executable, str(HERE / script)])
        print(f"=== {script}: {'ok' if rc == 0 else f'failed ({rc})'} in {time.perf_counter() - t0:.0f} s", flush=True)
        if rc != 0:
            return rc
    print(f"\nall benchmarks done in {(time.perf_counter() - t_all) / 60:.1f} min; see {HERE / 'results' / 'REPORT.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
