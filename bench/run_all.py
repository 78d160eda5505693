"""Runs every Python benchmark (E1-E3, the tracking rate, the peers) and writes the report.

    python bench/run_all.py          # after `make bench-cpp` for the C++ figures

Progress goes to the terminal; JSON, PNG and REPORT.md go to bench/results/.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCRIPTS = ["tracking_rate.py", "stage_table.py", "roofline.py", "e1_detection.py", "e2_approach.py", "e3_bricks_and_distances.py", "sway_approach.py",
           "peers.py",
           "report.py"]


def main() -> int:
    t_all = time.perf_counter()
    seconds = {}
    for i, script in enumerate(SCRIPTS, 1):
        print(f"\n=== [{i}/{len(SCRIPTS)}] {script} ===", flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call([sys.executable, str(HERE / script)])
        seconds[script] = round(time.perf_counter() - t0, 1)
        print(f"=== {script}: {'ok' if rc == 0 else f'failed ({rc})'} in {seconds[script]:.0f} s", flush=True)
        if rc != 0:
            return rc
    total = time.perf_counter() - t_all
    (HERE / "results" / "run_all.json").write_text(json.dumps({"seconds": seconds, "total_s": round(total, 1)}, indent=1))
    print(f"\nall benchmarks done in {total / 60:.1f} min; see {HERE / 'results' / 'REPORT.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
