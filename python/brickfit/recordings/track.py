"""``brickfit track INPUT --out DIR``: the trackers over a recording, standard trajectories out.

Writes ``DIR/tracks.jsonl`` (a line per frame: its stamp and every brick's id, colour, validity,
status, pose as translation + quaternion (x, y, z, w) in the camera's optical frame, covariance
in the brick frame), one TUM trajectory per brick ``DIR/<id>_<colour>.tum`` (``timestamp tx ty
tz qx qy qz qw``, the brick in the camera's optical frame, valid poses only: what evo and SLAM
tools read), ``DIR/summary.json`` (frames, topics, camera, rate and the stage breakdown) and,
with ``video``, ``DIR/tracks.avi``."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any, Optional, Sequence

import cv2
import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.geometry import camera_mount
from brickfit.progress import progress_line
from brickfit.draw import draw_tracks
from brickfit.recordings.readers import RecordingError, RgbdFrame, open_recording
from brickfit.viewer import RerunView, open_view


def quaternion_xyzw(R: npt.NDArray[np.float64]) -> list[float]:
    """A rotation matrix as a unit quaternion (x, y, z, w), w >= 0."""
    w = np.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    q = np.array([x, y, z, w])
    return (q / np.linalg.norm(q)).tolist()


TRACK_MODES: tuple[str, ...] = ("multi",) + tuple(brickfit.MODES)


class SingleTrackers:
    """One thesis tracker (``brickfit.Tracker`` in ``mode``) per colour, giving what
    MultiTracker gives: a ``brickfit.Track`` per colour whose brick was found this frame, its
    id the colour's index in the list, status ``tracked`` when valid, else the core's reason
    (``fit_rejected``, ``truncated``, ``too_few_points``, ``not_converged``)."""

    def __init__(self, camera: brickfit.CameraIntrinsics, bricks: Sequence[brickfit.Brick], mode: str,
                 T_world_camera: npt.NDArray[np.float64]) -> None:
        self.trackers = [brickfit.Tracker(camera, b, mode=mode) for b in bricks]  # type: ignore[arg-type]
        self.T_world_camera = T_world_camera

    def update(self, rgb: npt.NDArray[np.uint8], depth: npt.NDArray[np.float32], stamp: float) -> list[brickfit.Track]:
        out = []
        for k, tr in enumerate(self.trackers):
            est = tr.update(rgb, depth, self.T_world_camera, stamp)
            if est.status == "no_brick":
                continue
            pose = np.asarray(est.pose)
            out.append(brickfit.Track(id=k, colour=tr.brick.name, valid=bool(est.valid), pose=pose,
                                      T_world_brick=self.T_world_camera @ pose,
                                      covariance=np.asarray(est.pose_covariance),
                                      status="tracked" if est.valid else est.status,  # type: ignore[arg-type]
                                      visible_fraction=float("nan"), stamp=stamp, age=0))
        return out


def make_tracker(camera: brickfit.CameraIntrinsics, bricks: Sequence[brickfit.Brick], mode: str,
                 T_world_camera: npt.NDArray[np.float64]) -> Any:
    """What ``run_track`` tracks with in ``mode`` (TRACK_MODES): a MultiTracker for "multi",
    else SingleTrackers (brickfit.Tracker names a bad mode); either has ``update(rgb, depth,
    stamp=...)`` giving brickfit.Tracks."""
    if mode == "multi":
        return brickfit.MultiTracker(camera, list(bricks), T_world_camera=T_world_camera)
    return SingleTrackers(camera, bricks, mode, T_world_camera)


def _log_frame(view: RerunView, k: int, frame: RgbdFrame, tracker: Any, tracks: Sequence[brickfit.Track],
               bricks: dict[str, brickfit.Brick], T_world_camera: npt.NDArray[np.float64],
               camera: brickfit.CameraIntrinsics, update_s: float) -> None:
    view.set_time(frame.stamp, k)
    if isinstance(tracker, SingleTrackers):  # each colour's segmented pixels and fitted points
        mask = np.zeros((camera.height, camera.width), np.uint8)
        for c, t in enumerate(tracker.trackers, 1):
            mask[t.mask()] = c
        pts = np.concatenate([t.scene_points() for t in tracker.trackers]).reshape(-1, 3)
    else:  # the labeller's grid of colours (1 + the colour's index), and every component's samples
        det, step = tracker.detector, tracker.config.step
        mask = np.repeat(np.repeat(det.labeller.codes(), step, axis=0), step, axis=1)[:camera.height, :camera.width]
        pts = np.concatenate(det.points_camera or [np.zeros((0, 3), np.float32)])
    view.points(pts, T_world_camera)
    view.camera(camera, T_world_camera, frame.rgb, frame.depth, mask)
    view.tracks(tracks, bricks, T_world_camera)
    for t in tracks:  # each brick's position over time, in the camera's optical frame (as the TUM files)
        if t.valid:
            for axis, v in zip("xyz", t.pose[:3, 3]):
                view.scalar(f"bricks/{t.id}_{t.colour}/{axis}_m", float(v))
    view.scalar("bricks/valid", sum(t.valid for t in tracks))
    view.scalar("bricks/all", len(tracks))
    view.scalar("update_ms", 1e3 * update_s)


def _progress(done: int, total: int, elapsed: float, tracks: Sequence[brickfit.Track]) -> None:
    progress_line(done, total, elapsed, "frames", f"{done / max(elapsed, 1e-9):.0f} frames/s, {len(tracks)} bricks "
                  f"({sum(t.valid for t in tracks)} valid)")


def run_track(path: str, out: str, colours: Sequence[str] = tuple(brickfit.COLOURS), every: int = 1,
              rgb_topic: Optional[str] = None, depth_topic: Optional[str] = None, info_topic: Optional[str] = None,
              intrinsics: Optional[tuple[float, float, float, float]] = None, camera_height: float = 0.7,
              camera_pitch_deg: float = 45.0, video: bool = False, progress: bool = True,
              mode: str = "multi", rerun: bool = False, rerun_save: Optional[str] = None) -> dict:
    """Tracks every brick of ``colours`` in the recording at ``path``: ``mode`` "multi"
    (brickfit.MultiTracker: every brick of each colour, with identities) or one of the thesis
    tracker's modes (``brickfit.MODES``: the largest brick of each colour, one
    brickfit.Tracker per colour). The camera's pose is its mount (``camera_height`` m above
    the ground, pitched down by ``camera_pitch_deg``: the world frame the trackers need for the
    ground). Frames up to an error in the recording are processed and written; the error is
    raised after. Returns the summary (also ``DIR/summary.json``), with the seconds per frame
    of each stage (``stages_s``: read, decode, track, write). ``rerun`` spawns a rerun viewer,
    ``rerun_save`` writes an .rrd file (brickfit.viewer; not counted in the stages)."""
    for c in colours:
        if c not in brickfit.COLOURS:
            raise ValueError(f"colours: expected names among {list(brickfit.COLOURS)}, got {c!r}")
    if not colours:
        raise ValueError("colours: expected at least one colour")
    if not (isinstance(every, int) and every >= 1):
        raise ValueError(f"every: expected an integer >= 1, got {every!r}")
    if mode not in TRACK_MODES:
        raise ValueError(f"mode: expected one of {TRACK_MODES}, got {mode!r}")
    view = open_view("brickfit track", rerun, rerun_save)  # first: a missing rerun-sdk opens nothing
    try:
        rec = open_recording(path, rgb_topic, depth_topic, info_topic, intrinsics)
    except BaseException:
        if view is not None:
            view.close()
        raise
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    bricks = [brickfit.Brick.mbzirc(c) for c in colours]
    T_world_camera = camera_mount(camera_height, np.radians(camera_pitch_deg))
    tracker = make_tracker(rec.camera, bricks, mode, T_world_camera)
    by_name = {b.name: b for b in bricks}
    trajectories: dict[str, list[str]] = {}
    writer, frames, times, error = None, 0, [], None
    tracks: Sequence[brickfit.Track] = []
    t_write = 0.0
    t_start = time.perf_counter()
    try:
        with open(out_dir / "tracks.jsonl", "w") as log:
            for k, frame in enumerate(rec.frames(every)):
                t0 = time.perf_counter()
                tracks = tracker.update(frame.rgb, frame.depth, stamp=frame.stamp)
                t1 = time.perf_counter()
                times.append(t1 - t0)
                frames += 1
                rows = []
                for tr in tracks:
                    q = quaternion_xyzw(tr.pose[:3, :3])
                    t = tr.pose[:3, 3].tolist()
                    rows.append({"id": tr.id, "colour": tr.colour, "valid": tr.valid, "status": tr.status,
                                 "translation": t, "quaternion_xyzw": q, "covariance": tr.covariance.tolist(),
                                 "visible_fraction": tr.visible_fraction if np.isfinite(tr.visible_fraction) else None})
                    if tr.valid:
                        trajectories.setdefault(f"{tr.id}_{tr.colour}", []).append(
                            f"{frame.stamp:.6f} " + " ".join(f"{v:.6f}" for v in t + q))
                log.write(json.dumps({"stamp": frame.stamp, "bricks": rows}) + "\n")
                t_write += time.perf_counter() - t1
                if view is not None:
                    _log_frame(view, k, frame, tracker, tracks, by_name, T_world_camera, rec.camera, t1 - t0)
                if video:
                    if writer is None:
                        writer = cv2.VideoWriter(str(out_dir / "tracks.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 30.0,
                                                 (rec.camera.width, rec.camera.height))
                    pic = draw_tracks(frame.rgb, rec.camera, tracks, {b.name: b for b in bricks},
                                      [f"{frame.stamp:.3f} s, {len(tracks)} bricks"])
                    writer.write(cv2.cvtColor(pic, cv2.COLOR_RGB2BGR))
                if progress and frames % 30 == 1:
                    _progress(every * k + 1, rec.colour_frames, time.perf_counter() - t_start, tracks)
    except RecordingError as e:
        error = e
    finally:
        wall = time.perf_counter() - t_start
        if progress:
            _progress(rec.colour_frames if error is None else every * frames, rec.colour_frames, wall, tracks)
            print(file=sys.stderr)
        if writer is not None:
            writer.release()
        if view is not None:
            view.close()
        rec.close()
    for name, lines in trajectories.items():
        (out_dir / f"{name}.tum").write_text("# timestamp tx ty tz qx qy qz qw (brick in the camera's optical frame)\n"
                                             + "\n".join(lines) + "\n")
    summary = {"input": str(path), "source": rec.source, "frames": frames, "bricks": sorted(trajectories),
               "camera": {"fx": rec.camera.fx, "fy": rec.camera.fy, "cx": rec.camera.cx, "cy": rec.camera.cy,
                          "width": rec.camera.width, "height": rec.camera.height},
               "mode": mode, "median_update_s": float(np.median(times)) if times else None,
               "wall_s": wall, "frames_per_s": frames / wall if wall > 0 else None,
               "stages_s": {"read": rec.timing["read"] / max(frames, 1), "decode": rec.timing["decode"] / max(frames, 1),
                            "track": float(np.sum(times)) / max(frames, 1), "write": t_write / max(frames, 1)},
               "error": None if error is None else str(error)}
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    if error is not None:
        raise error
    return summary
