"""Every mode's poses and statuses on fixed rendered sequences: a fingerprint of the tracker's
behaviour, to check that a refactor changed nothing.

    python bench/tracker_fingerprint.py before.npz               # on the old commit
    python bench/tracker_fingerprint.py after.npz --compare before.npz

Sequences: the approach (2.0 m to 0.6 m, 85 frames, seed 1) and five yaws (-80, -30, 0, 45, 90
degrees) of the detection set-up, 4 frames each (seed 2), 640x480; modes single, init, kf.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
from brickfit.sim import protocols  # noqa: E402
from common import render  # noqa: E402


def fingerprint(thesis_thresholds: bool = False) -> dict[str, np.ndarray]:
    seqs = {"approach": render(protocols.approach_sequence(seed=1))}
    for yaw in (-80, -30, 0, 45, 90):
        seqs[f"yaw{yaw}"] = render(protocols.detection_sequence(np.radians(yaw), frames=4, seed=2))
    out = {}
    for name, r in seqs.items():
        for mode in brickfit.MODES:
            cfg = brickfit.TrackerConfig()
            if thesis_thresholds:  # (a build from before the option had only those)
                cfg.thesis_thresholds = True
            t = brickfit.Tracker(brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red"), mode=mode, config=cfg)
            poses, status = [], []
            for f in r.frames:
                e = t.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
                poses.append(e.pose)
                status.append(f"{e.status}:{e.valid}:{e.reinitialized}:{e.iterations}")
            out[f"{name}/{mode}/pose"] = np.array(poses)
            out[f"{name}/{mode}/status"] = np.array(status)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="the .npz to write")
    ap.add_argument("--compare", help="an earlier .npz: report the differences")
    ap.add_argument("--thesis-thresholds", action="store_true",
                    help="TrackerConfig.thesis_thresholds = True (to compare with a build from before it)")
    args = ap.parse_args()
    now = fingerprint(args.thesis_thresholds)
    np.savez(args.out, **now)
    print(f"wrote {args.out}: {len(now) // 2} sequence-mode runs")
    if not args.compare:
        return 0
    old = np.load(args.compare)
    if set(old.files) != set(now):
        print("different runs:", sorted(set(old.files) ^ set(now)))
        return 1
    status_diffs = [k for k in now if k.endswith("/status") and not (old[k] == now[k]).all()]
    pose_diff = max(float(np.abs(old[k] - now[k]).max()) for k in now if k.endswith("/pose"))
    print(f"status differences: {status_diffs or 'none'}; largest pose difference: {pose_diff:g}")
    return 0 if not status_diffs and pose_diff == 0.0 else 1


if __name__ == "__main__":
    sys.exit(main())
