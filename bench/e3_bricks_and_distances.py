"""E3, beyond the thesis: the detection protocol for the four MBZIRC bricks at 1, 2 and 3 m,
at three yaws, kf (5 static frames) and init. The long bricks do not fit the view at 1 m;
this records what the tracker does then (valid or not, and how wrong).

    python bench/e3_bricks_and_distances.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.sim.protocols import detection_sequence  # noqa: E402

COLOURS = brickfit.COLOURS
DISTANCES = (1.0, 2.0, 3.0)
YAWS_DEG = (0.0, 45.0, 90.0)
FRAMES = 5


def visible_share(frame, truth, brick) -> float:
    """Share of the brick's 8 corners that project inside the image."""
    from brickfit.draw import box_corners, project
    corners = box_corners(brick) @ truth[:3, :3].T + truth[:3, 3]
    uv = project(corners, brickfit.CameraIntrinsics())
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < 640) & (uv[:, 1] >= 0) & (uv[:, 1] < 480)
    return float(inside.mean())


def main() -> None:
    rows = []
    print(f"{'colour':>7} {'dist':>5} {'yaw':>5} {'corners in view':>15} | {'kf valid':>8} {'c mm':>7} {'a deg':>6} {'rms mm':>6} | "
          f"{'init valid':>10} {'c mm':>7} {'a deg':>6}")
    for colour in COLOURS:
        brick = brickfit.Brick.mbzirc(colour)
        for dist in DISTANCES:
            for yaw in YAWS_DEG:
                r = common.render(detection_sequence(np.radians(yaw), frames=FRAMES, brick=brick, distance=dist,
                                                     seed=int(100 * dist + yaw)))
                row = {"colour": colour, "distance_m": dist, "yaw_deg": yaw,
                       "corners_in_view": visible_share(r.frames[0], r.truths[0], brick)}
                for mode in ("kf", "init"):
                    tracker = brickfit.Tracker(brickfit.CameraIntrinsics(), brick, mode=mode)
                    recs = common.run_tracker(tracker, r) if mode == "kf" else common.run_tracker(tracker, r, [0])
                    last = recs[-1]
                    row[mode] = {"valid": last["valid"], "valid_frames": sum(x["valid"] for x in recs),
                                 "status": last["status"], "rms_m": last["rms_m"],
                                 "centre_error_m": last.get("centre_error_m"),
                                 "long_axis_error_rad": last.get("long_axis_error_rad"),
                                 "median_wall_s": float(np.median([x["wall_s"] for x in recs]))}
                rows.append(row)

                def cell(m):
                    x = row[m]
                    c = f"{x['centre_error_m'] * 1e3:7.1f}" if x["valid"] else f"{'-':>7}"
                    a = f"{np.degrees(x['long_axis_error_rad']):6.2f}" if x["valid"] else f"{'-':>6}"
                    return c, a, x
                kc, ka, k = cell("kf")
                ic, ia, i = cell("init")
                print(f"{colour:>7} {dist:5.1f} {yaw:5.0f} {row['corners_in_view']:15.2f} | "
                      f"{k['valid_frames']:>6}/{FRAMES} {kc} {ka} {k['rms_m'] * 1e3:6.1f} | {str(i['valid']):>10} {ic} {ia}"
                      f"{'' if k['valid'] else '  (' + k['status'] + ')'}", flush=True)
    common.write_json("e3_bricks_and_distances.json", {"rows": rows})


if __name__ == "__main__":
    main()
