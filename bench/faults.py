"""The tracker under sensor, scene and lighting faults (brickfit.sim.faults), against the truth.

One rendered approach (the red brick with its plate, 2.0 m to 0.6 m at 0.5 m/s, 30 frames/s,
640x480, Kinect-like noise, seed 11); every fault is applied to it (seeded) and tracked from
the start by the default tracker, by the default with the thesis's colour thresholds (value >=
50), and by the thesis's method (its thresholds, refinement off). Per fault:
the share of frames valid, the share "good" (valid and within 10 mm and 3 deg of the truth),
the largest error of a valid pose, and the valid poses more than 3 cm off ("confidently
wrong"). For the occlusion (1 s) and the run of 10 all-zero depth frames: the frames after it
ends until the first good one. Targets (issue 9): >= 95 % good over brightness x0.4-x1.8 and
the colour casts; recovery within 3 frames; never a valid pose more than 3 cm off.

    python bench/faults.py [--out bench/results/faults.json]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.sim import faults  # noqa: E402
from brickfit.sim.protocols import approach_sequence  # noqa: E402
from brickfit.sim.scene import PLATE_SHARE  # noqa: E402

GOOD_M, GOOD_RAD, WRONG_M = 0.010, np.radians(3.0), 0.03
EVENT_START, OCCLUSION_FRAMES, ZERO_FRAMES = 25, 30, 10

PER_FRAME = {
    "none": faults.brightness(1.0),
    "depth dropout 10 %": faults.depth_dropout(0.10),
    "depth dropout 30 %": faults.depth_dropout(0.30),
    "depth dropout 60 %": faults.depth_dropout(0.60),
    "IR shadow 4 px": faults.ir_shadow(4),
    "IR shadow 10 px": faults.ir_shadow(10),
    "flying pixels 1 px": faults.flying_pixels(1),
    "flying pixels 3 px": faults.flying_pixels(3),
    "misregistration 1 px": faults.misregistration(1, 0),
    "misregistration 2 px": faults.misregistration(2, 1),
    "misregistration 3 px": faults.misregistration(3, 0),
    "motion blur 5 px": faults.motion_blur(5, 0.3),
    "motion blur 15 px": faults.motion_blur(15, 0.3),
    "brightness x0.35": faults.brightness(0.35),
    "brightness x0.4": faults.brightness(0.4),
    "brightness x0.6": faults.brightness(0.6),
    "brightness x1.4": faults.brightness(1.4),
    "brightness x1.8": faults.brightness(1.8),
    "brightness x2.0": faults.brightness(2.0),
    "colour cast -1500 K": faults.colour_cast(-1500.0),
    "colour cast +1500 K": faults.colour_cast(1500.0),
    "hard shadow": faults.hard_shadow(0.35),
    "specular highlight": faults.specular_highlight(0.15),
}
# The lighting faults again on what a real camera sees of a painted brick (faults.painted_foam).
for _name in ["none", "brightness x0.35", "brightness x0.4", "brightness x0.6", "brightness x1.4", "brightness x1.8",
              "brightness x2.0", "colour cast -1500 K", "colour cast +1500 K", "hard shadow", "specular highlight"]:
    PER_FRAME[f"painted: {_name}"] = faults.chain(faults.painted_foam(), PER_FRAME[_name])
LIGHTING_TARGET = [f"{p}{n}" for p in ("", "painted: ") for n in (
    "brightness x0.4", "brightness x0.6", "brightness x1.4", "brightness x1.8", "colour cast -1500 K",
    "colour cast +1500 K")]


def configs() -> dict[str, brickfit.TrackerConfig]:
    """The default; the default with the thesis's colour thresholds (value >= 50); the thesis's
    method (its thresholds and its registration alone, refinement off)."""
    thesis_thresholds = brickfit.TrackerConfig()
    thesis_thresholds.thesis_thresholds = True
    thesis = brickfit.TrackerConfig()
    thesis.thesis_thresholds = True
    thesis.refine.enabled = False
    return {"default": brickfit.TrackerConfig(), "thesis_thresholds": thesis_thresholds, "thesis": thesis}


def track(frames, truths, config, camera, brick) -> list[dict]:
    tracker = brickfit.Tracker(camera, brick, config=config)
    rows = []
    for f, T in zip(frames, truths):
        est = tracker.update(f.rgb, f.depth, f.T_world_camera, f.stamp)
        row = {"valid": bool(est.valid), "status": est.status}
        if est.valid and T is not None:
            row["centre_m"] = brickfit.centre_error(est.pose, T)
            row["axis_rad"] = brickfit.long_axis_error(est.pose, T)
        rows.append(row)
    return rows


def good(row: dict) -> bool:
    return row["valid"] and row.get("centre_m", 1.0) <= GOOD_M and row.get("axis_rad", 1.0) <= GOOD_RAD


def summary(rows: list[dict], counted: list[bool] | None = None) -> dict:
    counted = counted or [True] * len(rows)
    use = [r for r, c in zip(rows, counted) if c]
    errors = [r["centre_m"] for r in use if "centre_m" in r]
    return {"frames": len(use), "valid_share": float(np.mean([r["valid"] for r in use])),
            "good_share": float(np.mean([good(r) for r in use])),
            "max_valid_error_m": float(max(errors)) if errors else None,
            "confidently_wrong": int(sum(e > WRONG_M for e in errors))}


def recovery(rows: list[dict], end: int) -> int | None:
    """Frames after the event's last frame until the first good one (None: never)."""
    for k in range(end, len(rows)):
        if good(rows[k]):
            return k - end
    return None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.parse_args()
    camera, brick = brickfit.CameraIntrinsics(), brickfit.Brick.mbzirc("red")
    r = common.render(approach_sequence(seed=11, plate=PLATE_SHARE), "approach")
    frames, truths = r.frames, r.truths
    out: dict = {"per_frame": {}, "sequence": {}}
    t0 = time.perf_counter()
    for name, fault in PER_FRAME.items():
        faulty = faults.apply_to_frames(frames, truths, fault, camera, brick, seed=5)
        out["per_frame"][name] = {c: summary(track(faulty, truths, cfg, camera, brick)) for c, cfg in configs().items()}
        d = out["per_frame"][name]["default"]
        print(f"{name:24s} default: good {d['good_share']:6.1%} valid {d['valid_share']:6.1%} "
              f"max {1e3 * (d['max_valid_error_m'] or 0):5.1f} mm wrong {d['confidently_wrong']} | thesis thresholds: "
              f"good {out['per_frame'][name]['thesis_thresholds']['good_share']:6.1%}", flush=True)
    # Sequence faults.
    every10 = faults.apply_to_frames(frames, truths, faults.zero_depth(), camera, brick)
    one_zero = [every10[k] if k % 10 == 5 else frames[k] for k in range(len(frames))]
    dropped_idx = faults.kept_after_drops(len(frames), seed=3)
    zero_frames = [k % 10 == 5 for k in range(len(frames))]
    events = {
        "zero depth, 1 frame in 10": (one_zero, truths, None),
        "dropped frames (gaps of 2-5)": ([frames[k] for k in dropped_idx], [truths[k] for k in dropped_idx], None),
        "occluded 1 s": (faults.occlude(frames, EVENT_START, OCCLUSION_FRAMES, camera, brick, truths),
                         truths, EVENT_START + OCCLUSION_FRAMES),
        "10 frames of zero depth": (faults.zero_depth_run(frames, EVENT_START, ZERO_FRAMES), truths,
                                    EVENT_START + ZERO_FRAMES),
    }
    for name, (seq, seq_truths, end) in events.items():
        out["sequence"][name] = {}
        for c, cfg in configs().items():
            rows = track(seq, seq_truths, cfg, camera, brick)
            counted = [not z for z in zero_frames] if name.startswith("zero depth, 1") else [True] * len(rows)
            if end is not None:  # the event's own frames are not counted: nothing is to be seen
                counted = [not (EVENT_START <= k < end) for k in range(len(rows))]
            s = summary(rows, counted)
            if end is not None:
                s["recovery_frames"] = recovery(rows, end)
                s["valid_during_event"] = int(sum(rows[k]["valid"] for k in range(EVENT_START, end)))
            out["sequence"][name][c] = s
        d = out["sequence"][name]["default"]
        print(f"{name:28s} default: good {d['good_share']:6.1%} max {1e3 * (d['max_valid_error_m'] or 0):5.1f} mm "
              f"wrong {d['confidently_wrong']} recovery {d.get('recovery_frames', '-')}", flush=True)
    lighting = [out["per_frame"][n]["default"]["good_share"] for n in LIGHTING_TARGET]
    wrong = sum(v[c]["confidently_wrong"] for part in ("per_frame", "sequence") for v in out[part].values()
                for c in ("default",))
    rec = [out["sequence"][n]["default"]["recovery_frames"] for n in ("occluded 1 s", "10 frames of zero depth")]
    out["targets"] = {
        "lighting_min_good_share": float(min(lighting)), "lighting_target_met": bool(min(lighting) >= 0.95),
        "recovery_frames": rec, "recovery_target_met": bool(all(v is not None and v <= 3 for v in rec)),
        "confidently_wrong_default": int(wrong), "never_wrong_target_met": wrong == 0,
    }
    out["setup"] = {"sequence": "approach 2.0 m to 0.6 m at 0.5 m/s, red brick with plate, yaw 30 deg, seed 11",
                    "resolution": "640x480", "fault_seed": 5, "frames": len(frames),
                    "good": "valid, centre within 10 mm and long axis within 3 deg", "wrong": "valid, > 3 cm off",
                    "wall_s": time.perf_counter() - t0}
    print(out["targets"])
    common.write_json("faults.json", out)


if __name__ == "__main__":
    main()
