"""Bricks in one frame, every colour, split where the colour joins them (docs/multi_tracking.md).

One frame's detections: the C++ labeller classifies a grid of pixels into the colours in one
pass and labels each colour's components; each component's points, taken into the world frame
(z up, the ground at z = 0), are split

1. by layer: a brick lies on the ground or on a layer of bricks, so its top is at a multiple
   of the brick's height; a point belongs to the layer below the next multiple;
2. by gaps: within a layer, the points' footprint on the ground is rasterised at 1 cm and
   split into its connected parts (bricks that do not touch);
3. by steps: a part that is no rectangle (two bricks joined at a corner, staggered side by
   side or end to end, an L or a T) is cut in two by a line along its axes where its footprint
   steps, when both sides then tile as bricks (``MultiConfig.cut_steps``);
4. by the known cross-section: each part's smallest enclosing rectangle is tiled with the
   brick's footprint (m along its length, n across), the tiling that fits the rectangle's
   sides best; every tile is one brick hypothesis, its points those over it;

and every hypothesis is refined against the exact box (``refine_pose``, point-to-box,
depth-noise weighted; the tiling and the fits are C++, ``_core.fit_parts``) with the pose's
covariance, which says which directions the seen part leaves free (a hidden end, a cut by the image border). Bricks lie flat (roll and pitch 0 in the
world): the stockpile and wall case this is for; the single :class:`brickfit.Tracker` does
not assume it.
"""

from __future__ import annotations

import numbers
import time
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import numpy.typing as npt

from brickfit import _core

FOOTPRINT_CELL = 0.01   # m: the ground raster that splits a layer into its parts (the least; C++ footprint.cpp
                        # holds the split's other constants: layer margins, the tiling's ambiguity, cut slivers)
BORDER_SAMPLES = 3      # grid samples from the image's border: a point there may be a cut end's
PRIOR_SEEN = 0.4        # of a brick's length a part must show along the length a prior gives it
PRIOR_MARGIN = 0.3      # misfit (brick sizes) by which a part's extents overrule the prior direction
# The fits' own constants (the tiling's, the faces', the detections' floors) are C++'s:
# cpp/src/part_fit.cpp.


@dataclass
class MultiConfig:
    """The detector's and the multi-target tracker's settings (SI units)."""

    step: int = 2                 # px: the labeller's grid pitch
    min_samples: int = 30         # grid samples: smaller components are not bricks
    min_points: int = 25          # interior points with depth a hypothesis needs
    max_fit_points: int = 400     # points a hypothesis is refined with (evenly sub-sampled)
    # samples a component keeps for the split and the fits (0: all): a near brick's thousands
    # of samples tell its footprint no better. Thinned by the area each stands for (z^2), so a
    # near brick and a far one that the colour joins in the image (one behind the other) keep
    # about as many samples per square metre each (_core.thin_by_area)
    max_component_points: int = 800
    min_depth: float = 0.3        # m
    max_depth: float = 6.0        # m
    # m: a sample across which the depth's second difference exceeds depth_jump +
    # depth_jump_per_m2 z^2 is on an edge (a border sample); the second term follows the depth
    # noise, which grows with z^2
    depth_jump: float = 0.04
    depth_jump_per_m2: float = 0.01
    min_inlier_ratio: float = 0.7  # of a hypothesis's points within RefineConfig.inlier_distance
    max_position_sigma: float = 0.01   # m: a pose is trusted when every direction is this sure
    max_yaw_sigma: float = np.radians(2.0)  # rad
    occluded_below: float = 0.75  # visible fraction under which a brick is marked occluded
    # a part that is no rectangle (bricks joined at a corner, staggered, an L or a T) cut where
    # its footprint steps (C++ footprint.cpp); False: not, as before (for comparison)
    cut_steps: bool = True
    # tracking (brickfit.multi.tracker)
    gate: float = 3.0             # Mahalanobis distance (sigmas) of an association
    gate_floor: float = 0.02      # m: the least position sigma the gate assumes
    yaw_gate: float = np.radians(25.0)  # rad
    birth_frames: int = 3         # consecutive detections before a track is born
    fuse_gate: float = 4.0        # Mahalanobis distance (sigmas, no floor) beyond which a detection is an outlier
    reinit_after: int = 5         # outliers in a row after which a track restarts from the detection
    coast_s: float = 2.0          # s: a track unseen this long is dropped
    # "static": a brick stays where it is (a random walk of process_noise m/sqrt(s), rad for yaw):
    # stockpiles and walls; "constant_velocity": process_noise in m/s^2 (a carried brick)
    motion: str = "static"
    process_noise: float = 0.005
    refine: _core.RefineConfig = field(default_factory=lambda: _refine_config())

    def validate(self) -> None:
        for name in ("step", "min_samples", "min_points", "max_fit_points", "birth_frames", "reinit_after"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 1 <= value <= 10**6:
                raise ValueError(f"MultiConfig.{name}: expected an integer in [1, 1e6], got {value!r}")
        value = self.max_component_points
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not (value == 0 or 50 <= value <= 10**7):
            raise ValueError(f"MultiConfig.max_component_points: expected 0 (all) or an integer in [50, 1e7], got {value!r}")
        if self.step > 64:
            raise ValueError(f"MultiConfig.step: expected a grid pitch in [1, 64] pixels, got {self.step}")
        if not isinstance(self.refine, _core.RefineConfig):
            raise TypeError(f"MultiConfig.refine: expected a brickfit.RefineConfig, got {type(self.refine).__name__}")
        for name in ("min_depth", "max_depth", "depth_jump", "depth_jump_per_m2", "max_position_sigma", "max_yaw_sigma",
                     "gate", "fuse_gate",
                     "gate_floor", "yaw_gate", "coast_s", "process_noise"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0 < value < 1e6:
                raise ValueError(f"MultiConfig.{name}: expected a positive finite number, got {value!r}")
        for name in ("min_inlier_ratio", "occluded_below"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0 <= value <= 1:
                raise ValueError(f"MultiConfig.{name}: expected a share in [0, 1], got {value!r}")
        if not isinstance(self.cut_steps, (bool, np.bool_)):
            raise ValueError(f"MultiConfig.cut_steps: expected a bool, got {self.cut_steps!r}")
        if self.motion not in ("static", "constant_velocity"):
            raise ValueError(f"MultiConfig.motion: expected 'static' or 'constant_velocity', got {self.motion!r}")
        if self.min_depth >= self.max_depth:
            raise ValueError(f"MultiConfig.min_depth, max_depth: expected min < max, got {self.min_depth}, {self.max_depth}")


def _refine_config() -> _core.RefineConfig:
    c = _core.RefineConfig()
    c.use_silhouette = False   # a component's outline is several bricks' outline
    c.max_iterations = 10
    return c


@dataclass
class Detection:
    """One brick hypothesis that the frame's points support."""

    colour: int                    # index into the tracker's bricks
    T_world_brick: npt.NDArray[np.float64]
    T_camera_brick: npt.NDArray[np.float64]
    covariance: npt.NDArray[np.float64]  # (6, 6), brick frame [x y z rx ry rz] (RefineResult's)
    points: int                    # points it was refined with
    visible_fraction: float        # samples seen / samples of the whole brick's silhouette
    in_image_fraction: float       # of the silhouette's area inside the image
    inlier_ratio: float
    constrained: bool              # every direction within the config's sigmas (and the tiling sure)
    layer: int
    ambiguous: bool = False        # the part's tiling could be turned by 90 degrees, nothing settled it


def silhouette(camera: _core.CameraIntrinsics, brick: _core.Brick,
               T_camera_brick: npt.NDArray[np.float64]) -> tuple[float, float]:
    """The brick's projected area in pixels, and the share of it inside the image (0 when it
    is not wholly in front of the camera; C++, ``brickfit._core.silhouette``)."""
    return _core.silhouette(camera, brick, T_camera_brick)


@dataclass
class Part:
    """The points of one layer of one colour component that touch one another, and the
    rectangle (axes u1 = (cos yaw90, sin yaw90), u2 across) they fill on the ground."""

    idx: npt.NDArray[np.intp]
    layer: int
    yaw90: float               # the vertical faces' direction, modulo pi / 2
    origin: npt.NDArray[np.float64]
    extents: tuple[float, float]
    long_u1: bool
    m: int
    n: int
    ambiguous: bool
    cost_u1_less_u2: float = 0.0  # the tiling's misfit with the length along u1, less along u2
    # ends cut by the image's border (their points at it), (low u1, high u1, low u2, high u2):
    # the part may go on beyond them, so the tiling starts from the other end
    cut: tuple[bool, bool, bool, bool] = (False, False, False, False)


def parts(points_world: npt.NDArray[np.float64], normals_world: npt.NDArray[np.float64],
          brick: _core.Brick, eroded: float = 0.0, gap: float = 2 * FOOTPRINT_CELL,
          at_border: Optional[npt.NDArray[np.bool_]] = None, eye_world: Optional[npt.NDArray[np.float64]] = None,
          row_step: float = 0.0, cut_steps: bool = True) -> list[Part]:
    """One colour component's points (world frame) split by layer, by gaps and by cuts where a
    part steps, each part's rectangle and tiling (C++: ``brickfit._core.split_footprint``, docs/multi_tracking.md).
    ``eroded``: metres the interior samples leave out of the footprint's width (two grid
    steps at the part's range). ``gap``: the spacing of the samples on the ground beyond which
    parts split (it grows with range: a top face seen at a grazing angle). ``at_border``: per
    point, whether its pixel is at the image's border. ``eye_world`` and ``row_step`` (the
    grid's pitch over the focal length, radians): consecutive sampled rows lie
    ``row_step r^2 / h`` apart on a top face (r: the range, h: the eye's height over the
    face), a tenth of a metre at 5 m, so a top face's far edge is known to about that: half of
    it along the line of sight is no misfit in the tiling. ``cut_steps``: a part that is no
    rectangle (two bricks joined at a corner, staggered, an L or a T) is cut in two where its
    footprint steps, when both sides then tile as bricks."""
    found = _core.split_footprint(points_world, normals_world, brick, eroded, gap, at_border, eye_world, row_step,
                                  cut_steps)
    return [Part(idx, layer, yaw90, np.array(origin), extents, long_u1, m, n, ambiguous, cost, cut)
            for idx, layer, yaw90, origin, extents, long_u1, m, n, ambiguous, cost, cut in found]


def long_axis_from_prior(part: Part, prior_yaws: list[float]) -> Optional[bool]:
    """For an ambiguous part: True / False when a prior yaw (a track's, or a part's that is
    not ambiguous: stockpile rows lie parallel) says the length lies along u1 / u2; None when
    there is none."""
    if not prior_yaws:
        return None
    d = np.array([(y - part.yaw90 + np.pi / 2) % np.pi - np.pi / 2 for y in prior_yaws])  # u1's misfit, mod pi
    votes_u1 = int(np.sum(np.abs(d) < np.pi / 8))
    votes_u2 = int(np.sum(np.abs(np.abs(d) - np.pi / 2) < np.pi / 8))
    if votes_u1 == votes_u2:
        return None
    return votes_u1 > votes_u2


class Detector:
    """Every brick of the given colours in a frame (one labelling pass, then the splits)."""

    def __init__(self, camera: _core.CameraIntrinsics, bricks: list[_core.Brick], config: MultiConfig) -> None:
        self.camera = camera
        self.bricks = bricks
        self.config = config
        self.labeller = _core.ColourLabeller([b.hsv for b in bricks])
        self.components: list[_core.ColourComponent] = []
        # the last frame's back-projected samples of each component (camera frame), all of them
        self.points_camera: list[npt.NDArray[np.float32]] = []
        self.times: dict[str, float] = {}

    def detect(self, rgb: npt.NDArray[np.uint8], depth: npt.NDArray[np.float32],
               T_world_camera: npt.NDArray[np.float64],
               prior_yaws: Optional[dict[int, list[float]]] = None) -> list[Detection]:
        """This frame's bricks. ``prior_yaws``: per colour, the yaws (world, radians) of the
        bricks tracked so far, which settle a part whose tiling is ambiguous."""
        cfg = self.config
        t0 = time.perf_counter()
        self.components = self.labeller.label(rgb, cfg.step, cfg.min_samples)
        t1 = time.perf_counter()
        R, t = T_world_camera[:3, :3], T_world_camera[:3, 3]
        T_camera_world = np.linalg.inv(T_world_camera)
        # pass 1: every colour's points (all its components together: a highlight or an
        # occluder cuts a brick's pixels apart, not its points) split into parts (layers,
        # gaps on the ground, rectangles, tilings)
        per_colour: dict[int, list[tuple[np.ndarray, ...]]] = {}
        self._weights: dict[int, npt.NDArray[np.float64]] = {}
        self._scale: dict[int, float] = {}
        self.points_camera = []
        for k, comp in enumerate(self.components):
            pts, interior, pixels, normals = self.labeller.points(k, depth, self.camera, cfg.min_depth,
                                                                 cfg.max_depth, cfg.depth_jump, cfg.depth_jump_per_m2)
            self.points_camera.append(pts)
            u, v = pixels % self.camera.width, pixels // self.camera.width
            weight = np.ones(len(pts))  # the grid samples each kept one stands for
            if cfg.max_component_points and len(pts) > cfg.max_component_points:
                # thinned by the area each sample stands for (z^2), each weighted step / z^2
                keep, weight = _core.thin_by_area(pts[:, 2], cfg.max_component_points)
                pts, interior, pixels, normals, u, v = (a[keep] for a in (pts, interior, pixels, normals, u, v))
            edge = BORDER_SAMPLES * cfg.step
            at_border = (u < edge) | (v < edge) | (u >= self.camera.width - edge) | (v >= self.camera.height - edge)
            per_colour.setdefault(comp.colour, []).append((pts, interior, normals, at_border, weight))
        found = []
        for colour, pieces in per_colour.items():
            pts = np.concatenate([p[0] for p in pieces])
            interior = np.concatenate([p[1] for p in pieces])
            normals = np.concatenate([p[2] for p in pieces])
            at_border = np.concatenate([p[3] for p in pieces])
            # the grid samples each kept one stands for (the visible fraction counts them)
            self._weights[colour] = np.concatenate([p[4] for p in pieces])
            inner = np.flatnonzero(interior)
            if len(inner) < cfg.min_points:
                continue
            # every sample over the interior ones (the border ones counted in proportion)
            w = self._weights[colour]
            self._scale[colour] = float(w.sum()) / max(1.0, float(w[inner].sum()))
            brick = self.bricks[colour]
            world = pts[inner].astype(np.float64) @ R.T + t
            z = float(np.partition(pts[inner, 2], len(inner) // 2)[len(inner) // 2])  # the median
            eroded = 2.0 * cfg.step * z / self.camera.fx
            # consecutive sampled rows of a top face lie step z^2 / (f h) apart on the ground
            # (h: the eye's height over it): parts closer than 2.5 of that join
            h = max(0.3, t[2] - brick.height)
            gap = float(np.clip(2.5 * cfg.step * z * z / (self.camera.fy * h), 0.03, 0.15))
            normals_w = normals[inner].astype(np.float64) @ R.T
            found.append((colour, brick, pts, inner, world, normals_w,
                          parts(world, normals_w, brick, eroded, gap, at_border[inner], t,
                                cfg.step / self.camera.fy, cfg.cut_steps)))
        # the long axes that no ambiguity clouds: stockpile rows (and walls) lie parallel
        frame_yaws = [p.yaw90 + (0.0 if p.long_u1 else np.pi / 2) for *_, ps in found for p in ps
                      if not p.ambiguous and p.m * p.n >= 1 and len(p.idx) >= cfg.min_points]
        t2 = time.perf_counter()
        detections: list[Detection] = []
        fit_config = self._fit_config()
        for colour, brick, pts, inner, world, normals_w, ps in found:
            jobs, sure = [], []
            for part in ps:
                # The length's direction: the tracked bricks' of this colour say it first, else
                # the parts of this frame that are not ambiguous (rows lie parallel), unless the
                # part's own extents contradict them clearly; with none, the part's tiling,
                # unsure when the other way fits it as well.
                long_u1: Optional[bool] = long_axis_from_prior(part, (prior_yaws or {}).get(colour, []))
                from_track = long_u1 is not None
                if long_u1 is None:
                    long_u1 = long_axis_from_prior(part, frame_yaws)
                if long_u1 is not None:
                    # the prior's tiling must be plausible: the part's extent along the prior's
                    # length at least PRIOR_SEEN of a brick (or its end at the image's border)
                    against = part.cost_u1_less_u2 if long_u1 else -part.cost_u1_less_u2
                    e_long = part.extents[0] if long_u1 else part.extents[1]
                    cut = any(part.cut[0:2] if long_u1 else part.cut[2:4])
                    # (a part cut by the image's border has extents that cannot overrule a track)
                    overruled = against > PRIOR_MARGIN and not (from_track and any(part.cut))
                    if overruled or (e_long < PRIOR_SEEN * brick.length and not cut):
                        long_u1 = None
                sure.append(long_u1 is not None or not part.ambiguous)
                covered = any(q.layer == part.layer + 1 and len(q.idx) >= cfg.min_points for q in ps)
                jobs.append(((part.idx, part.layer, part.yaw90, part.origin, part.extents, part.long_u1, part.m,
                              part.n, part.cut), long_u1, covered))
            # the tiles as brick hypotheses, a row of whole bricks fitted as one box, every other
            # tile alone, each trusted only along the faces it saw (C++: part_fit.hpp)
            fitted = _core.fit_parts(pts, self._weights[colour], self._scale[colour], inner, world, normals_w, jobs,
                                     brick, self.camera, T_world_camera, fit_config)
            for part, sure_yaw, row in zip(ps, sure, fitted):
                for T_world_brick, T_camera_brick, cov, points, fraction, in_image, inlier_ratio, constrained in row:
                    detections.append(Detection(colour, T_world_brick, T_camera_brick, cov, points, fraction, in_image,
                                                inlier_ratio, constrained and sure_yaw, part.layer, not sure_yaw))
        detections = self._merge(detections)
        t3 = time.perf_counter()
        self.times = {"label": t1 - t0, "split": t2 - t1, "fit": t3 - t2}
        return detections

    def _merge(self, detections: list[Detection]) -> list[Detection]:
        """One brick seen in pieces (on both sides of an occluder) gives overlapping boxes of
        one colour: the one with the most points stays."""
        kept: list[Detection] = []
        for d in sorted(detections, key=lambda d: -d.points):
            brick = self.bricks[d.colour]
            if any(k.colour == d.colour and _core.boxes_overlap(k.T_world_brick, d.T_world_brick, brick) for k in kept):
                continue
            kept.append(d)
        return kept

    def _fit_config(self) -> _core.PartFitConfig:
        cfg = self.config
        c = _core.PartFitConfig()
        c.step, c.min_points, c.max_fit_points = cfg.step, cfg.min_points, cfg.max_fit_points
        c.min_inlier_ratio, c.max_position_sigma, c.max_yaw_sigma = (cfg.min_inlier_ratio, cfg.max_position_sigma,
                                                                     cfg.max_yaw_sigma)
        c.refine = cfg.refine
        return c
