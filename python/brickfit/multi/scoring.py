"""Tracks against the simulator's truth: accuracy, wrong poses, identity switches, reacquisition.

A brick's visible fraction in a frame is its pixels in the renderer's segmentation over the
area of its whole silhouette (the convex hull of its projected corners, inside the image or
not). A track matches the nearest brick of its colour whose centre is within ``match_m``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from brickfit import _core
from brickfit.geometry import planar_yaw
from brickfit.multi.detect import silhouette
from brickfit.multi.tracker import Track

MATCH_M = 0.15          # m: a track further than this from every brick of its colour matches none
POSITION_TOL_M = 0.010  # m: the accuracy target
YAW_TOL_RAD = np.radians(3.0)
WRONG_M = 0.03          # m: a valid pose further than this from its brick is a wrong one


def visible_fractions(frame: Any, camera: _core.CameraIntrinsics, bricks: dict[int, _core.Brick]) -> dict[int, float]:
    """Per body: its pixels in frame.segmentation over its whole silhouette's area."""
    if frame.segmentation is None:
        raise ValueError("frame: expected a frame rendered with segmentation=True")
    ids, counts = np.unique(frame.segmentation, return_counts=True)
    pixels = dict(zip(ids.tolist(), counts.tolist()))
    out = {}
    for body, brick in bricks.items():
        area, _ = silhouette(camera, brick, frame.T_camera_brick[body])
        out[body] = float(min(1.0, pixels.get(body, 0) / area)) if area > 0 else 0.0
    return out


def yaw_error(T_a: npt.NDArray[np.float64], T_b: npt.NDArray[np.float64]) -> float:
    """Radians between two flat bricks' long axes (modulo pi: a box turned by pi is the same)."""
    d = planar_yaw(T_a) - planar_yaw(T_b)
    return float(abs((d + np.pi / 2) % np.pi - np.pi / 2))


@dataclass
class SequenceScore:
    frames: int = 0
    half_visible: int = 0          # (brick, frame) pairs with at least half of the brick visible
    good: int = 0                  # ... of them with a valid track within the tolerances
    valid_poses: int = 0
    wrong_valid: int = 0           # valid poses more than WRONG_M from their brick (or of no brick)
    colour_swaps: int = 0          # valid tracks nearer a brick of another colour than any of theirs
    identity_switches: int = 0
    ghosts: int = 0                # (track, frame) pairs seen but matching no brick one to one
    position_errors_m: list[float] = field(default_factory=list)  # of the good and the not good valid ones
    yaw_errors_rad: list[float] = field(default_factory=list)
    worst_valid_error_m: float = 0.0

    def summary(self) -> dict[str, Any]:
        pe = np.asarray(self.position_errors_m)
        ye = np.degrees(np.asarray(self.yaw_errors_rad))
        return {
            "frames": self.frames, "half_visible": self.half_visible, "good": self.good,
            "good_share": self.good / self.half_visible if self.half_visible else None,
            "valid_poses": self.valid_poses, "wrong_valid": self.wrong_valid, "colour_swaps": self.colour_swaps,
            "identity_switches": self.identity_switches, "ghosts": self.ghosts,
            "median_position_error_m": float(np.median(pe)) if len(pe) else None,
            "p95_position_error_m": float(np.percentile(pe, 95)) if len(pe) else None,
            "median_yaw_error_deg": float(np.median(ye)) if len(ye) else None,
            "worst_valid_error_m": self.worst_valid_error_m,
        }


class Scorer:
    """Scores a sequence's tracks frame by frame (``add``), then ``score``."""

    def __init__(self, camera: _core.CameraIntrinsics, colours: dict[int, str]) -> None:
        self.camera = camera
        self.colours = colours
        self.bricks = {b: _core.Brick.mbzirc(c) for b, c in colours.items()}
        self.result = SequenceScore()
        self._last_id: dict[int, int] = {}     # body -> the id last matched to it
        self._last_body: dict[int, int] = {}   # id -> the body last matched to it
        self.matches: list[dict[int, Optional[int]]] = []  # per frame: body -> matched track id

    def add(self, frame: Any, tracks: list[Track]) -> dict[int, float]:
        r = self.result
        r.frames += 1
        vis = visible_fractions(frame, self.camera, self.bricks)
        T_world = {b: frame.T_world_camera @ frame.T_camera_brick[b] for b in self.bricks}
        best: dict[int, tuple[float, Track]] = {}   # body -> (error, its nearest valid track)
        matched: dict[int, Optional[int]] = {b: None for b in self.bricks}
        pairs = []
        for tr in tracks:
            same = [(float(np.linalg.norm(tr.T_world_brick[:3, 3] - T_world[b][:3, 3])), b)
                    for b, c in self.colours.items() if c == tr.colour]
            other = [float(np.linalg.norm(tr.T_world_brick[:3, 3] - T_world[b][:3, 3]))
                     for b, c in self.colours.items() if c != tr.colour]
            err = min(same)[0] if same else np.inf
            if tr.valid:
                r.valid_poses += 1
                if err > WRONG_M:
                    r.wrong_valid += 1
                if other and min(other) < min(err, MATCH_M):
                    r.colour_swaps += 1
                if np.isfinite(err):
                    r.worst_valid_error_m = max(r.worst_valid_error_m, err)
            pairs += [(e, b, tr) for e, b in same if e <= MATCH_M]
        # one track per brick and one brick per track, nearest first: a second track on a
        # brick is a ghost, not a change of identity
        used_bodies, used_tracks = set(), set()
        for err, body, tr in sorted(pairs, key=lambda p: p[0]):
            if body in used_bodies or id(tr) in used_tracks:
                continue
            used_bodies.add(body)
            used_tracks.add(id(tr))
            if tr.status != "coasting":
                # identities: the id a body was last seen with, and the body an id last followed
                if body in self._last_id and self._last_id[body] != tr.id:
                    r.identity_switches += 1
                if tr.id in self._last_body and self._last_body[tr.id] != body:
                    r.identity_switches += 1
                self._last_id[body] = tr.id
                self._last_body[tr.id] = body
                matched[body] = tr.id
            if tr.valid:
                best[body] = (err, tr)
        r.ghosts += sum(1 for tr in tracks if tr.status != "coasting" and id(tr) not in used_tracks)
        for body, (err, tr) in best.items():
            r.position_errors_m.append(err)
            r.yaw_errors_rad.append(yaw_error(tr.T_world_brick, T_world[body]))
        for body, v in vis.items():
            if v < 0.5:
                continue
            r.half_visible += 1
            if body in best:
                err, tr = best[body]
                if err <= POSITION_TOL_M and yaw_error(tr.T_world_brick, T_world[body]) <= YAW_TOL_RAD:
                    r.good += 1
        self.matches.append(matched)
        return vis
