"""Recomputes a wall sweep's summary.json and top_view.png from its builds.jsonl (for a sweep
stopped before its end, or after a change to the summary): the same figures as
``brickfit wall`` writes (brickfit.wallbuild.runner.summarise, top_view).

    python bench/wall_summary.py bench/results/wall/red_green_layer_6
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from brickfit.wallbuild.runner import summarise, top_view


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path)
    args = ap.parse_args()
    records = sorted((json.loads(line) for line in (args.folder / "builds.jsonl").read_text().splitlines() if line),
                     key=lambda r: r["seed"])
    summary = {**summarise(records), "seeds": [r["seed"] for r in records],
               "recomputed_from": "builds.jsonl (bench/wall_summary.py)"}
    (args.folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    top_view(records, args.folder / "top_view.png")
    keys = ("builds", "builds_complete", "bricks_requested", "bricks_placed", "bricks_within_tolerance",
            "median_placement_error_m", "max_placement_error_m", "median_time_per_brick_s", "bricks_released",
            "max_released_error_m")
    print(json.dumps({k: summary[k] for k in keys}, indent=1))


if __name__ == "__main__":
    main()
