"""The multi-target tracker: one filter per brick, global association, birth and coasting.

Every brick is filtered in the world frame (z up, the ground at z = 0) over its position and
yaw (a random walk by default, MultiConfig.motion; constant velocity optionally), so that
static bricks stay put while the camera moves.
Each frame's detections (:mod:`brickfit.multi.detect`) are associated with the tracks'
predictions by the Hungarian method over Mahalanobis distances (gated by distance, yaw and
colour); an unmatched detection starts a tentative track, born (given an id) after
``birth_frames`` consecutive detections; a confirmed track that is not seen coasts on its
prediction for ``coast_s`` seconds and takes back its identity when a detection reappears
within the gate. A detection's covariance weights its update, so a part of a brick that
leaves a direction free (a hidden end) does not move the track along it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal, Optional

import numpy as np
import numpy.typing as npt

from brickfit import _core
from brickfit.geometry import as_transform, camera_mount, require_number
from brickfit.multi.detect import Detection, Detector, MultiConfig

Status = Literal["tracked", "occluded", "truncated", "coasting", "new"]
DEFAULT_CAMERA_HEIGHT = 0.70  # m: the thesis's camera mount, used when no T_world_camera is given


@dataclass
class Track:
    """One brick's track in one frame (see :class:`MultiTracker`)."""

    id: int                     # stable for the life of the track
    colour: str                 # the brick's name: "red" | "green" | "blue" | "orange"
    valid: bool                 # a trusted pose this frame (seen, every direction within the config's sigmas)
    pose: npt.NDArray[np.float64]           # (4, 4) T_camera_brick
    T_world_brick: npt.NDArray[np.float64]  # (4, 4)
    covariance: npt.NDArray[np.float64]     # (6, 6), brick frame [x y z rx ry rz], metres and radians
    status: Status
    visible_fraction: float     # of the brick's silhouette seen this frame (0 when coasting)
    stamp: float                # s
    age: int                    # frames since birth

    @property
    def sigma(self) -> npt.NDArray[np.float64]:
        """Standard deviations of the pose, brick frame [x y z rx ry rz]."""
        return np.sqrt(np.maximum(np.diag(self.covariance), 0.0))


class MultiTracker:
    """Every brick of the given colours in RGB-D frames, each with a stable identity.

    ``camera``: the intrinsics (the frames' size). ``bricks``: one :class:`brickfit.Brick` per
    colour tracked (their HSV windows and sizes; where windows overlap the first wins).
    ``T_world_camera``: the camera's pose used for frames that come without one (default: the
    thesis's mount, 0.70 m above the ground, pitched 45 degrees down). The world frame has z
    up and the ground at z = 0; bricks lie flat on it or on other bricks.

    ``update(rgb, depth, T_world_camera=None, stamp=None)`` returns this frame's confirmed tracks
    (:class:`Track`); ``reset()`` forgets them all. ``times`` holds the last update's stage
    times (seconds): label, split, fit, associate. ``config`` is read when the tracker is made
    (make another to change it). The association, the filters, births and coasting are C++
    (``multi_target.cpp``); the detector is :mod:`brickfit.multi.detect`.
    """

    def __init__(self, camera: _core.CameraIntrinsics, bricks: Optional[list[_core.Brick]] = None,
                 config: Optional[MultiConfig] = None, T_world_camera: Optional[npt.ArrayLike] = None) -> None:
        if not isinstance(camera, _core.CameraIntrinsics):
            raise TypeError(f"camera: expected a brickfit.CameraIntrinsics, got {type(camera).__name__}")
        if bricks is None:
            bricks = [_core.Brick.mbzirc(c) for c in _core.COLOURS]
        if isinstance(bricks, _core.Brick) or not isinstance(bricks, (list, tuple)) or not bricks:
            raise TypeError(f"bricks: expected a non-empty list of brickfit.Brick, got {bricks!r}")
        for k, b in enumerate(bricks):
            if not isinstance(b, _core.Brick):
                raise TypeError(f"bricks[{k}]: expected a brickfit.Brick, got {type(b).__name__}")
        if len(bricks) > 8:
            raise ValueError(f"bricks: expected at most 8 colours, got {len(bricks)}")
        self.config = config if config is not None else MultiConfig()
        if not isinstance(self.config, MultiConfig):
            raise TypeError(f"config: expected a MultiConfig, got {type(self.config).__name__}")
        self.config.validate()
        self.camera = camera
        self.bricks = list(bricks)
        self.detector = Detector(camera, self.bricks, self.config)
        if T_world_camera is None:
            self.default_T_world_camera = camera_mount(DEFAULT_CAMERA_HEIGHT, np.pi / 4)
        else:
            self.default_T_world_camera = as_transform(T_world_camera, "T_world_camera")
        self.times: dict[str, float] = {}
        self.detections: list[Detection] = []
        self._targets = _core.MultiTargetTracker([(b.length, b.width, b.height) for b in self.bricks],
                                                 _target_config(self.config))
        self.reset()

    def reset(self) -> None:
        """Forgets every track; identities start again from 0."""
        self._targets.reset()
        self._stamp: Optional[float] = None
        self._frames = 0

    def update(self, rgb: npt.NDArray[np.uint8], depth: npt.NDArray[np.float32],
               T_world_camera: Optional[npt.ArrayLike] = None, stamp: Optional[float] = None) -> list[Track]:
        """This frame's tracks. ``stamp`` in seconds, increasing (default: 30 Hz frames)."""
        rgb, depth = self._check_frame(rgb, depth)
        T_wc = self.default_T_world_camera if T_world_camera is None else as_transform(T_world_camera, "T_world_camera")
        if stamp is None:
            stamp = (self._stamp + 1.0 / 30.0) if self._stamp is not None else 0.0
        require_number(stamp, "stamp", what="time in seconds")
        stamp = float(stamp)
        if self._stamp is not None and stamp < self._stamp:
            raise ValueError(f"stamp: expected a time >= the previous frame's {self._stamp}, got {stamp}")
        dt = 0.0 if self._stamp is None else stamp - self._stamp
        self._stamp = stamp
        self._frames += 1
        targets = self._targets
        targets.predict(dt)
        # a track's yaw settles a part's tiling only once a detection that fixed its direction
        # went in (one born of ambiguous parts would keep its own guess alive)
        priors = {colour: yaws for colour, yaws in enumerate(targets.prior_yaws()) if yaws}
        self.detections = detections = self.detector.detect(rgb, depth, T_wc, priors)
        t0 = time.perf_counter()
        targets.associate(np.array([d.colour for d in detections], dtype=np.int64),
                          np.array([d.T_world_brick for d in detections]).reshape(-1, 4, 4),
                          np.array([d.covariance for d in detections]).reshape(-1, 6, 6),
                          np.array([d.constrained for d in detections], dtype=np.float64),
                          np.array([d.in_image_fraction for d in detections], dtype=np.float64),
                          np.array([d.visible_fraction for d in detections], dtype=np.float64), stamp)
        out = [Track(id_, self.bricks[colour].name, valid, T_camera_brick, T_world_brick, cov, status, visible, stamp, age)
               for id_, colour, valid, T_camera_brick, T_world_brick, cov, status, visible, age, _ in
               targets.report(T_wc)]
        self.times = dict(self.detector.times, associate=time.perf_counter() - t0)
        return out

    def _check_frame(self, rgb: object, depth: object) -> tuple[npt.NDArray[np.uint8], npt.NDArray[np.float32]]:
        h, w = self.camera.height, self.camera.width
        if not isinstance(rgb, np.ndarray) or rgb.dtype != np.uint8 or rgb.shape != (h, w, 3):
            got = f"{rgb.dtype} array of shape {rgb.shape}" if isinstance(rgb, np.ndarray) else type(rgb).__name__
            raise ValueError(f"rgb: expected a uint8 array of shape ({h}, {w}, 3), got {got}")
        if (not isinstance(depth, np.ndarray) or depth.shape != (h, w)
                or not np.issubdtype(depth.dtype, np.floating)):
            got = f"{depth.dtype} array of shape {depth.shape}" if isinstance(depth, np.ndarray) else type(depth).__name__
            raise ValueError(f"depth: expected a float32 array of shape ({h}, {w}) in metres, got {got}")
        return rgb, np.ascontiguousarray(depth, dtype=np.float32)


def _target_config(cfg: MultiConfig) -> _core.MultiTargetConfig:
    """The C++ multi-target tracker's settings, MultiConfig's tracking ones."""
    c = _core.MultiTargetConfig()
    for name in ("gate", "gate_floor", "yaw_gate", "birth_frames", "fuse_gate", "reinit_after", "coast_s",
                 "process_noise", "max_position_sigma", "max_yaw_sigma", "occluded_below"):
        setattr(c, name, getattr(cfg, name))
    c.static_motion = cfg.motion == "static"
    return c
