"""Two bricks of one colour joined at a corner, staggered or as an L or a T: brickfit.MultiTracker
with the detector's cut where the footprint steps (MultiConfig.cut_steps, the default) and
without it (as before), on the same rendered frames, scored against the simulator's truth.

Two red MBZIRC bricks (0.30 x 0.20 x 0.20 m) touching (1 mm apart) in six layouts: side by side
staggered by half a length and by two thirds, corner to corner, end to end offset by half a
width, an L and a T; the pair turned by three yaws (0, 0.5, 1.2 rad) about the first brick at
(1.6, 0) m, seen from two eyes ((0, 0, 0.9) and (0.5, -0.8, 1.0) m, aimed at (1.6, 0, 0.1)),
640x480, Kinect-like noise (seed 0), 6 static frames (tracks are born after 3). A scene is
**good** when each brick has a valid track within 1.5 cm and 3 deg of it; a **wrong** valid
track is more than 3 cm or 10 deg from every brick. Also timed: the detector's split stage
(median over a scene's frames, per setting; the totals' median over the scenes).

    python bench/joined_bricks.py

Saves bench/results/joined_bricks.json.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import brickfit  # noqa: E402
import common  # noqa: E402
from brickfit.geometry import planar_transform  # noqa: E402
from brickfit.multi.scoring import yaw_error  # noqa: E402
from brickfit.sim import BrickScene, KinectNoise, RgbdCamera, look_at  # noqa: E402

RED = brickfit.Brick.mbzirc("red")
L, W, TOUCH = RED.length, RED.width, 0.001  # m
# the second brick's centre (in the first's frame) and its yaw relative to the first
LAYOUTS = {
    "staggered_half": (L / 2, W + TOUCH, 0.0),
    "staggered_two_thirds": (2 * L / 3, W + TOUCH, 0.0),
    "corner_to_corner": (L + TOUCH, W + TOUCH, 0.0),
    "end_to_end_offset": (L + TOUCH, W / 2, 0.0),
    "L": (L / 2 + W / 2 + TOUCH, L / 2 - W / 2, np.pi / 2),
    "T": (0.0, W / 2 + L / 2 + TOUCH, np.pi / 2),
}
YAWS = (0.0, 0.5, 1.2)  # rad
EYES = ((0.0, 0.0, 0.9), (0.5, -0.8, 1.0))  # m
CENTRE = np.array([1.6, 0.0])
FRAMES = 6
GOOD_M, GOOD_RAD = 0.015, np.radians(3.0)
WRONG_M, WRONG_RAD = 0.03, np.radians(10.0)


def render_scene(layout: tuple[float, float, float], yaw: float, eye: tuple[float, ...]) -> tuple[list, list]:
    """The frames and the two bricks' true poses (world)."""
    dx, dy, dyaw = layout
    c, s = np.cos(yaw), np.sin(yaw)
    second = CENTRE + np.array([c * dx - s * dy, s * dx + c * dy])
    cam = brickfit.CameraIntrinsics()
    rgbd = RgbdCamera(cam, noise=KinectNoise(), seed=0)
    with BrickScene() as scene:
        bodies = [scene.add_brick(RED, planar_transform(CENTRE[0], CENTRE[1], RED.height / 2, yaw)),
                  scene.add_brick(RED, planar_transform(second[0], second[1], RED.height / 2, yaw + dyaw))]
        T_world_camera = look_at(list(eye), [CENTRE[0], CENTRE[1], 0.1])
        frames = [rgbd.render(scene, T_world_camera, stamp=k / 30.0) for k in range(FRAMES)]
        truth = [scene.T_world_brick(b) for b in bodies]
    return frames, truth


def score(frames: list, truth: list, cut_steps: bool) -> dict[str, Any]:
    config = brickfit.MultiConfig(cut_steps=cut_steps)
    mt = brickfit.MultiTracker(brickfit.CameraIntrinsics(), config=config)
    split_s = []
    for fr in frames:
        tracks = mt.update(fr.rgb, fr.depth, T_world_camera=fr.T_world_camera, stamp=fr.stamp)
        split_s.append(mt.detector.times["split"])
    errors = []  # per valid track: (position error m, yaw error rad, brick) of its nearest brick
    for tr in tracks:
        if not tr.valid:
            continue
        e, j = min((float(np.linalg.norm(tr.T_world_brick[:3, 3] - T[:3, 3])), j) for j, T in enumerate(truth))
        errors.append((e, float(yaw_error(tr.T_world_brick, truth[j])), j))
    good = {j for e, y, j in errors if e <= GOOD_M and y <= GOOD_RAD}
    wrong = [(e, y) for e, y, _ in errors if e > WRONG_M or y > WRONG_RAD]
    return {"good": len(good) == len(truth), "bricks_good": len(good), "tracks": len(tracks),
            "valid_tracks": len(errors), "wrong_valid": len(wrong),
            "worst_valid_error_m": max((e for e, _, _ in errors), default=None),
            "worst_valid_yaw_error_deg": float(np.degrees(max((y for _, y, _ in errors), default=0.0))),
            "median_split_s": float(np.median(split_s))}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.parse_args(argv)
    scenes: list[dict[str, Any]] = []
    for name, layout in LAYOUTS.items():
        for yaw in YAWS:
            for eye in EYES:
                frames, truth = render_scene(layout, yaw, eye)
                row: dict[str, Any] = {"layout": name, "yaw_rad": yaw, "eye_m": list(eye)}
                for setting, cut in (("cut", True), ("no_cut", False)):
                    row[setting] = score(frames, truth, cut)
                scenes.append(row)
                print(f"{name:22s} yaw {yaw:.1f} eye {eye}: cut {row['cut']['bricks_good']}/2 good, "
                      f"{row['cut']['wrong_valid']} wrong; no cut {row['no_cut']['bricks_good']}/2, "
                      f"{row['no_cut']['wrong_valid']} wrong", flush=True)
    totals = {}
    for setting in ("cut", "no_cut"):
        rows = [s[setting] for s in scenes]
        worst = [r["worst_valid_error_m"] for r in rows if r["worst_valid_error_m"] is not None]
        totals[setting] = {"scenes": len(rows), "scenes_good": sum(r["good"] for r in rows),
                           "bricks_good": sum(r["bricks_good"] for r in rows),
                           "wrong_valid": sum(r["wrong_valid"] for r in rows),
                           "worst_valid_error_m": max(worst, default=None),
                           "median_split_s": float(np.median([r["median_split_s"] for r in rows]))}
    result = {"scenes": scenes, "totals": totals,
              "config": {"resolution": "640x480", "noise": "KinectNoise(), seed 0", "frames": FRAMES,
                         "brick": "red 0.30 x 0.20 x 0.20 m", "touching_gap_m": TOUCH, "yaws_rad": list(YAWS),
                         "eyes_m": [list(e) for e in EYES], "good": "each brick a valid track within 1.5 cm, 3 deg",
                         "wrong": "a valid track more than 3 cm or 10 deg from every brick"}}
    common.write_json("joined_bricks.json", result)
    for setting, t in totals.items():
        print(f"{setting}: {t['scenes_good']}/{t['scenes']} scenes good ({t['bricks_good']} bricks), "
              f"{t['wrong_valid']} wrong valid tracks, worst valid {t['worst_valid_error_m']}, "
              f"split {1e3 * t['median_split_s']:.2f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
