"""How well the strategy sees the wall's base (brickfit.strategy.wall_perception): the wall
frame estimated from rendered views against the truth.

Per seed: the base laid at a seeded yaw, a camera 0.9 m up and 0.55 m out from the near edge
(where the placing stand-off puts the wrist camera) looks at the corner end and then at a
seeded slot (x 0.3-1.8 m), two frames each, 640x480 with Kinect-like noise; the prior is off
by up to 10 cm and 3 degrees. No held brick in view (the build's own figures are in
bench/results/wall/). Saves bench/results/wall_perception.json.

    python bench/wall_perception.py [--seeds 20]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
from brickfit.wallbuild.survey_check import survey_from_standoff  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    rows = [survey_from_standoff(s) for s in range(args.seeds)]
    ok = [r for r in rows if r["fitted"]]
    absmax = (lambda k: float(max(abs(r[k]) for r in ok)) if ok else None)
    absmed = (lambda k: float(np.median([abs(r[k]) for r in ok])) if ok else None)
    payload = {"seeds": args.seeds, "resolution": "640x480", "fitted": len(ok),
               "end_seen": sum(r["end_seen"] for r in rows),
               "median_abs_along_m": absmed("along_m"), "max_abs_along_m": absmax("along_m"),
               "median_abs_across_m": absmed("across_m"), "max_abs_across_m": absmax("across_m"),
               "median_abs_yaw_deg": None if not ok else float(np.degrees(absmed("yaw_rad"))),
               "max_abs_yaw_deg": None if not ok else float(np.degrees(absmax("yaw_rad"))), "rows": rows}
    path = common.write_json("wall_perception.json", payload)
    print(f"fitted {len(ok)}/{args.seeds}, end seen {payload['end_seen']}; along median/max "
          f"{payload['median_abs_along_m'] * 1000:.1f}/{payload['max_abs_along_m'] * 1000:.1f} mm, across "
          f"{payload['median_abs_across_m'] * 1000:.1f}/{payload['max_abs_across_m'] * 1000:.1f} mm, yaw "
          f"{payload['median_abs_yaw_deg']:.2f}/{payload['max_abs_yaw_deg']:.2f} deg -> {path}")


if __name__ == "__main__":
    main()
