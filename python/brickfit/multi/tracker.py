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
from brickfit.geometry import as_transform, camera_mount, planar_transform, planar_yaw, require_number
from brickfit.multi.assignment import INFEASIBLE, linear_sum_assignment
from brickfit.multi.detect import Detection, Detector, MultiConfig, _boxes_overlap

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


_DIAG4 = (np.arange(4), np.arange(4))
_EYE3 = np.eye(3)


def _mahalanobis3(S: npt.NDArray[np.float64], r: npt.NDArray[np.float64]) -> float:
    """r' S^-1 r for a symmetric positive definite 3x3 S (its Cholesky factor, by hand: the
    association evaluates it for every gated pair, where numpy's solve costs more than it)."""
    d0 = float(S[0, 0])
    if not d0 > 0.0:
        return float("inf")  # not positive definite: no pair (the gate's verdict)
    l00 = d0 ** 0.5
    l10, l20 = S[1, 0] / l00, S[2, 0] / l00
    d1 = float(S[1, 1] - l10 * l10)
    if not d1 > 0.0:
        return float("inf")
    l11 = d1 ** 0.5
    l21 = (S[2, 1] - l20 * l10) / l11
    d2 = float(S[2, 2] - l20 * l20 - l21 * l21)
    if not d2 > 0.0:
        return float("inf")
    l22 = d2 ** 0.5
    y0 = r[0] / l00
    y1 = (r[1] - l10 * y0) / l11
    y2 = (r[2] - l20 * y0 - l21 * y1) / l22
    return float(y0 * y0 + y1 * y1 + y2 * y2)


class _Filter:
    """[x, y, z, yaw] (world frame) and their rates, yaw modulo pi (a box's symmetry): a random
    walk ("static": the rates stay 0) or constant velocity."""

    def __init__(self, z: npt.NDArray[np.float64], R: npt.NDArray[np.float64], q: float, static: bool) -> None:
        self.x = np.concatenate([z, np.zeros(4)])
        self.P = np.zeros((8, 8))
        self.P[:4, :4] = R
        if not static:
            self.P[4:, 4:] = np.diag([0.05**2] * 3 + [np.radians(5.0) ** 2])
        self.q = q
        self.static = static

    def predict(self, dt: float) -> None:
        if dt <= 0.0:
            return
        if self.static:
            self.P[_DIAG4] += self.q**2 * dt
            return
        F = np.eye(8)
        F[:4, 4:] = dt * np.eye(4)
        self.x = F @ self.x
        q2 = self.q**2
        Q = np.zeros((8, 8))
        Q[:4, :4] = q2 * dt**3 / 3 * np.eye(4)
        Q[:4, 4:] = Q[4:, :4] = q2 * dt**2 / 2 * np.eye(4)
        Q[4:, 4:] = q2 * dt * np.eye(4)
        self.P = F @ self.P @ F.T + Q

    def residual(self, z: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        r = z - self.x[:4]
        r[3] = (r[3] + np.pi / 2) % np.pi - np.pi / 2
        return r

    def update(self, z: npt.NDArray[np.float64], R: npt.NDArray[np.float64]) -> None:
        r = self.residual(z)
        S = self.P[:4, :4] + R
        K = np.linalg.solve(S, self.P[:4, :]).T
        self.x = self.x + K @ r
        self.P = self.P - K @ self.P[:4, :]
        self.P = 0.5 * (self.P + self.P.T)


@dataclass
class _State:
    colour: int
    filter: _Filter
    hits: int = 1
    id: int = -1              # -1 until born
    last_seen: float = 0.0
    age: int = 0
    rotation_var: tuple[float, float] = (0.0, 0.0)  # the last detection's rx, ry variances
    outliers: int = 0         # detections in a row left out by the matching step
    fused: bool = False       # this frame's detection went into the filter
    constrained_seen: bool = False  # a detection that fixed every direction went in once
    needs_whole: bool = False  # restarted: trusted again only after a whole brick in view went in
    displaced: int = 0        # frames in a row an unmatched detection lay over this unseen track
    detection: Optional[Detection] = None           # this frame's, or None


def _measurement(d: Detection, yaw: Optional[float] = None) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """[x, y, z, yaw] in the world and its covariance, from a detection's brick-frame one.
    ``yaw``: the track's, for a detection that leaves a direction free (a part of a brick): its
    free direction is taken along the track's axes, not its own (a part's yaw is the least sure
    of its angles, and a free direction turned by a few degrees would pull the track across)."""
    cov = d.covariance  # finite and bounded (Detector._detection)
    z = np.array([*d.T_world_brick[:3, 3], planar_yaw(d.T_world_brick)])
    R_wb = d.T_world_brick[:3, :3] if yaw is None or d.constrained else planar_transform(0, 0, 0, yaw)[:3, :3]
    R = np.zeros((4, 4))
    R[:3, :3] = R_wb @ cov[:3, :3] @ R_wb.T + _EYE3 * 1e-6
    R[3, 3] = cov[5, 5] + np.radians(0.2) ** 2
    if yaw is not None and not d.constrained:
        R[3, 3] = max(R[3, 3], np.radians(10.0) ** 2)
    return z, R


class MultiTracker:
    """Every brick of the given colours in RGB-D frames, each with a stable identity.

    ``camera``: the intrinsics (the frames' size). ``bricks``: one :class:`brickfit.Brick` per
    colour tracked (their HSV windows and sizes; where windows overlap the first wins).
    ``T_world_camera``: the camera's pose used for frames that come without one (default: the
    thesis's mount, 0.70 m above the ground, pitched 45 degrees down). The world frame has z
    up and the ground at z = 0; bricks lie flat on it or on other bricks.

    ``update(rgb, depth, T_world_camera=None, stamp=None)`` returns this frame's confirmed tracks
    (:class:`Track`); ``reset()`` forgets them all. ``times`` holds the last update's stage
    times (seconds): label, split, fit, associate.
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
        self.reset()

    def reset(self) -> None:
        """Forgets every track; identities start again from 0."""
        self._states: list[_State] = []
        self._next_id = 0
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
        for s in self._states:
            s.filter.predict(dt)
            s.detection = None
            s.fused = False
        priors: dict[int, list[float]] = {}
        for s in self._states:
            # a track's yaw settles a part's tiling only once a detection that fixed its
            # direction went in (one born of ambiguous parts would keep its own guess alive)
            if s.id >= 0 and s.constrained_seen:
                priors.setdefault(s.colour, []).append(float(s.filter.x[3]))
        self.detections = detections = self.detector.detect(rgb, depth, T_wc, priors)
        t0 = time.perf_counter()
        self._associate(detections, stamp)
        out = self._report(T_wc, stamp)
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

    def _associate(self, detections: list[Detection], stamp: float) -> None:
        cfg = self.config
        measured = [_measurement(d) for d in detections]
        states = self._states
        cost = np.full((len(states), len(detections)), INFEASIBLE)
        floor = np.eye(3) * cfg.gate_floor**2
        # A pair whose position residual r passes the gate has r' S^-1 r <= gate^2, so |r|^2 <=
        # gate^2 trace(S) (S's largest eigenvalue is at most its trace; trace(R) does not depend
        # on the yaw R is turned by): the pairs beyond that are left out before any solve, the
        # gate's own verdict on them.
        if states and detections:
            x_s = np.array([s.filter.x[:3] for s in states])
            tr_s = np.array([np.trace(s.filter.P[:3, :3]) for s in states])
            z_d = np.array([m[0][:3] for m in measured])
            tr_d = np.array([np.trace(m[1][:3, :3]) for m in measured])
            colour_s = np.array([s.colour for s in states])
            colour_d = np.array([d.colour for d in detections])
            r2 = ((x_s[:, None, :] - z_d[None, :, :]) ** 2).sum(axis=2)
            bound = cfg.gate**2 * (tr_s[:, None] + tr_d[None, :] + 3 * cfg.gate_floor**2)
            pairs = np.argwhere((colour_s[:, None] == colour_d[None, :]) & (r2 <= bound))
        else:
            pairs = np.zeros((0, 2), dtype=np.intp)
        pair_measured: dict[tuple[int, int], tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]] = {}
        for i, j in pairs:
            s, d = states[i], detections[j]
            z, R = measured[j] if d.constrained else _measurement(d, float(s.filter.x[3]))
            pair_measured[int(i), int(j)] = (z, R)
            r = s.filter.residual(z)
            if abs(r[3]) > cfg.yaw_gate:
                continue
            d2 = _mahalanobis3(s.filter.P[:3, :3] + R[:3, :3] + floor, r)
            if not d2 <= cfg.gate**2:  # (NaN from a covariance not positive definite: no pair)
                continue
            # a detection goes to a born track before a tentative one
            cost[i, j] = d2 + (0.0 if s.id >= 0 else cfg.gate**2)
        matched_d = set()
        for i, j in linear_sum_assignment(cost):
            s, d = states[i], detections[j]
            z, R = pair_measured[int(i), int(j)]  # (a pair the assignment takes passed the gate)
            # the thesis's matching step (eq. 7-11) for a brick that stays put: a detection far
            # from a settled track, by both their covariances (no floor), is an outlier and left
            # out; as many in a row as reinit_after say the track is what was wrong: it restarts
            r = s.filter.residual(z)
            S = s.filter.P[:4, :4] + R
            s.fused = True
            if s.id >= 0 and float(r @ np.linalg.solve(S, r)) > cfg.fuse_gate**2:
                s.outliers += 1
                if s.outliers < cfg.reinit_after:
                    s.fused = False  # seen (its identity kept), not trusted this frame
                else:
                    # restarted from it: the thesis's re-initialisation, after reinit_after
                    # detections in a row agreed with one another and not with the track; it
                    # is trusted again once a constrained one goes in (below: this one, if it is)
                    s.filter = _Filter(z, R, cfg.process_noise, cfg.motion == "static")
                    s.outliers = 0
                    s.constrained_seen = False
            else:
                s.outliers = 0
                s.filter.update(z, R)
            if s.fused and d.constrained and (not s.needs_whole or self._whole(d)):
                s.constrained_seen, s.needs_whole = True, False
            s.displaced = 0
            s.hits += 1
            s.last_seen = stamp
            s.detection = d
            s.rotation_var = (float(d.covariance[3, 3]), float(d.covariance[4, 4]))
            matched_d.add(j)
        kept = []
        for s in states:
            if s.detection is None and (s.id < 0 or stamp - s.last_seen > cfg.coast_s):
                continue  # a tentative track missed, or a born one unseen too long
            kept.append(s)
        # births: detections that no track took and that no track of their colour already covers
        boxes = {id(s): planar_transform(*s.filter.x[:4]) for s in kept}
        for j, d in enumerate(detections):
            if j in matched_d:
                continue
            over = [s for s in kept if s.colour == d.colour
                    and _boxes_overlap(boxes[id(s)], d.T_world_brick, self.bricks[d.colour])]
            if over:
                # one brick seen twice: no birth. But a born track that sees nothing of its own
                # while this detection persists over it, reinit_after frames in a row, is where
                # the brick was: it restarts from the detection (a pushed brick keeps its id)
                s = over[0]
                if s.id >= 0 and s.detection is None:
                    s.displaced += 1
                    if s.displaced >= cfg.reinit_after:
                        z, R = measured[j]
                        s.filter = _Filter(z, R, cfg.process_noise, cfg.motion == "static")
                        boxes[id(s)] = planar_transform(*s.filter.x[:4])
                        s.detection, s.fused, s.last_seen, s.displaced = d, True, stamp, 0
                        # trusted again only from a whole brick in view: a part cut by the
                        # border or hidden by a neighbour is too easily tiled wrongly to vouch
                        # for a track by itself (it waits for a whole one to be valid)
                        s.constrained_seen = self._whole(d)
                        s.needs_whole = not s.constrained_seen
                continue
            z, R = measured[j]
            st = _State(d.colour, _Filter(z, R, cfg.process_noise, cfg.motion == "static"), last_seen=stamp, detection=d,
                        fused=True, constrained_seen=d.constrained)
            st.rotation_var = (float(d.covariance[3, 3]), float(d.covariance[4, 4]))
            kept.append(st)
            boxes[id(st)] = planar_transform(*st.filter.x[:4])
        self._states = self._one_track_per_brick(kept)

    def _whole(self, d: Detection) -> bool:
        """A constrained detection of a whole brick in view (not truncated, not occluded)."""
        return bool(d.constrained and d.in_image_fraction >= 0.95 and d.visible_fraction >= self.config.occluded_below)

    def _one_track_per_brick(self, states: list[_State]) -> list[_State]:
        """Two tracks of one colour whose boxes overlap by more than half a footprint are one
        brick seen twice (tilings turned differently far away, a track restarted beside
        another): a born one before a tentative one, then one trusted before (identities a
        user follows are kept), then the one seen this frame, then the one seen more often."""
        order = sorted(states, key=lambda s: (s.id < 0, not s.constrained_seen, s.detection is None, -s.hits))
        kept: list[tuple[_State, npt.NDArray[np.float64]]] = []
        for s in order:
            T_s = planar_transform(*s.filter.x[:4])
            if not any(k.colour == s.colour and _boxes_overlap(T, T_s, self.bricks[s.colour], 0.5) for k, T in kept):
                kept.append((s, T_s))
        return [s for s, _ in kept]

    def _report(self, T_world_camera: npt.NDArray[np.float64], stamp: float) -> list[Track]:
        cfg = self.config
        T_camera_world = np.linalg.inv(T_world_camera)
        out = []
        for s in self._states:
            born_now = False
            if s.id < 0:
                if s.hits < cfg.birth_frames:
                    continue
                s.id, self._next_id = self._next_id, self._next_id + 1
                born_now = True
            s.age += 1
            x, y, z, yaw = s.filter.x[:4]
            T_world_brick = planar_transform(x, y, z, yaw)
            R_wb = T_world_brick[:3, :3]
            cov = np.zeros((6, 6))
            cov[:3, :3] = R_wb.T @ s.filter.P[:3, :3] @ R_wb
            cov[3, 3], cov[4, 4] = s.rotation_var
            cov[5, 5] = s.filter.P[3, 3]
            d = s.detection
            sig = np.sqrt(np.maximum(np.diag(cov), 0.0))
            sure = bool(sig[:3].max() <= cfg.max_position_sigma and sig[5] <= cfg.max_yaw_sigma)
            if d is None:
                status: Status = "coasting"
            elif born_now:
                status = "new"
            elif d.in_image_fraction < 0.95:
                status = "truncated"
            elif d.visible_fraction < cfg.occluded_below or not d.constrained:
                status = "occluded"
            else:
                status = "tracked"
            # trusted: seen and fused this frame, every direction sure, and once fixed by a
            # detection that fixed every direction itself (not by ambiguous parts alone)
            valid = d is not None and s.fused and s.constrained_seen and sure
            out.append(Track(s.id, self.bricks[s.colour].name, valid, T_camera_world @ T_world_brick,
                             T_world_brick, cov, status, d.visible_fraction if d is not None else 0.0, stamp, s.age))
        out.sort(key=lambda t: t.id)
        return out
