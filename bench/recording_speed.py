"""`brickfit track` over a recording: the whole pipeline (read, decode, track, write) in frames per
second on one core, with its stage breakdown, and the recorded-then-tracked poses against the
in-memory tracker's on the same frames.

The recording: the package's sample scene (brickfit.recordings.writer.sample_frames: a red and a
blue brick, the camera 0.7 m high pitched 45 degrees down, 640x480, Kinect-like noise, seed 0)
for ``--seconds`` at 30 Hz, written as a ROS 2 bag with MCAP storage, colour rgb8 and depth
16UC1 (millimetres), as a RealSense driver publishes them. Tracked by ``run_track`` in ``kf``
mode (the thesis's tracker, one per colour) and ``multi`` mode (brickfit.MultiTracker), each
``--repeats`` times; the median run is kept. The in-memory run tracks the rendered frames with
their depth quantised as the driver does (round to millimetres, times float32 0.001: the frames
the recording holds), so the two must agree to the last bit.

Target (the recordings issue): >= 300 frames/s for the whole pipeline on one core from a ROS 2
MCAP with 16UC1 depth; decoding not dominating; poses equal to the in-memory tracker's within
1e-6 m.

    python bench/recording_speed.py [--seconds 5] [--repeats 3]

Saves bench/results/recording_speed.json.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.recordings.track import make_tracker, run_track  # noqa: E402
from brickfit.recordings.writer import depth_millimetres, frame_messages, sample_frames, write_bag  # noqa: E402
from brickfit.geometry import camera_mount  # noqa: E402

COLOURS = ("red", "blue")


def in_memory_poses(camera, frames, mode: str) -> list[dict[tuple[int, str], np.ndarray]]:
    """Per frame, {(id, colour): T_camera_brick} of the valid tracks, tracked from memory."""
    bricks = [brickfit.Brick.mbzirc(c) for c in COLOURS]
    T_wc = camera_mount(0.7, np.radians(45.0))
    tracker = make_tracker(camera, bricks, mode, T_wc)
    out = []
    for f in frames:
        # the recording's depth, decoded as brickfit.recordings.readers.depth_image decodes 16UC1
        depth = np.multiply(depth_millimetres(f.depth), np.float32(0.001), dtype=np.float32)
        tracks = tracker.update(f.rgb, depth, stamp=f.stamp)
        out.append({(t.id, t.colour): np.asarray(t.pose) for t in tracks if t.valid})
    return out


def recorded_poses(out_dir: Path) -> list[dict[tuple[int, str], np.ndarray]]:
    out = []
    for line in (out_dir / "tracks.jsonl").read_text().splitlines():
        out.append({(b["id"], b["colour"]): np.array(b["translation"]) for b in json.loads(line)["bricks"] if b["valid"]})
    return out


def compare(memory, recorded) -> dict:
    worst, pairs, mismatched = 0.0, 0, 0
    for m, r in zip(memory, recorded):
        if set(m) != set(r):
            mismatched += 1
            continue
        for key, T in m.items():
            worst = max(worst, float(np.linalg.norm(T[:3, 3] - r[key])))
            pairs += 1
    return {"frames": len(memory), "frames_compared": len(recorded), "poses_compared": pairs,
            "frames_with_other_tracks": mismatched, "max_translation_difference_m": worst}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    print(f"rendering {args.seconds:g} s of the sample scene at 30 Hz ...", flush=True)
    camera, frames = sample_frames(args.seconds, 30.0, seed=0)
    payload: dict = {"frames": len(frames), "resolution": "640x480",
                     "recording": "ROS 2 bag, MCAP storage, rgb8 + 16UC1 depth + camera info", "colours": COLOURS,
                     "modes": {}}
    with tempfile.TemporaryDirectory() as tmp:
        bag = write_bag(Path(tmp) / "rec", frame_messages(frames, camera, "rgb8", "16UC1"), "mcap")
        size = sum(p.stat().st_size for p in Path(bag).rglob("*") if p.is_file())
        payload["recording_bytes"] = size
        print(f"wrote {len(frames)} frames, {size / 1e6:.0f} MB", flush=True)
        for mode in ("kf", "multi"):
            runs = []
            for rep in range(args.repeats):
                out = Path(tmp) / f"out_{mode}_{rep}"
                runs.append((run_track(str(bag), str(out), COLOURS, mode=mode, progress=False), out))
            runs.sort(key=lambda r: r[0]["frames_per_s"])
            summary, out = runs[len(runs) // 2]
            st = summary["stages_s"]
            total = sum(st.values())
            same = compare(in_memory_poses(camera, frames, mode), recorded_poses(out))
            payload["modes"][mode] = {
                "frames_per_s": summary["frames_per_s"], "frames_per_s_runs": [r[0]["frames_per_s"] for r in runs],
                "stages_ms": {k: 1e3 * v for k, v in st.items()},
                "decode_share": (st["read"] + st["decode"]) / total, "bricks": summary["bricks"],
                "versus_in_memory": same}
            print(f"{mode:>5}: {summary['frames_per_s']:.0f} frames/s (median of {args.repeats}); ms per frame: "
                  + ", ".join(f"{k} {1e3 * v:.2f}" for k, v in st.items())
                  + f"; read + decode {100 * (st['read'] + st['decode']) / total:.0f} %; against memory: "
                  f"{same['poses_compared']} poses, max difference {same['max_translation_difference_m']:.1e} m, "
                  f"{same['frames_with_other_tracks']} frames with other tracks", flush=True)
    common.write_json("recording_speed.json", payload)


if __name__ == "__main__":
    main()
