"""Bricks in one frame, every colour, split where the colour joins them (docs/multi_tracking.md).

One frame's detections: the C++ labeller classifies a grid of pixels into the colours in one
pass and labels each colour's components; each component's points, taken into the world frame
(z up, the ground at z = 0), are split

1. by layer: a brick lies on the ground or on a layer of bricks, so its top is at a multiple
   of the brick's height; a point belongs to the layer below the next multiple;
2. by gaps: within a layer, the points' footprint on the ground is rasterised at 1 cm and
   split into its connected parts (bricks that do not touch);
3. by the known cross-section: each part's smallest enclosing rectangle is tiled with the
   brick's footprint (m along its length, n across), the tiling that fits the rectangle's
   sides best; every tile is one brick hypothesis, its points those over it;

and every hypothesis is refined against the exact box (``refine_pose``, point-to-box,
depth-noise weighted) with the pose's covariance, which says which directions the seen part
leaves free (a hidden end, a cut by the image border). Bricks lie flat (roll and pitch 0 in the
world): the stockpile and wall case this is for; the single :class:`brickfit.Tracker` does
not assume it.
"""

from __future__ import annotations

import numbers
import time
from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np
import numpy.typing as npt

from brickfit import _core
from brickfit.geometry import planar_transform, planar_yaw

FOOTPRINT_CELL = 0.01   # m: the ground raster that splits a layer into its parts (the least; C++ footprint.cpp
                        # holds the split's other constants: layer margins, the tiling's ambiguity, cut slivers)
BORDER_SAMPLES = 3      # grid samples from the image's border: a point there may be a cut end's
PRIOR_SEEN = 0.4        # of a brick's length a part must show along the length a prior gives it
PRIOR_MARGIN = 0.3      # misfit (brick sizes) by which a part's extents overrule the prior direction
TILE_SIGMA = 0.004      # m: the least uncertainty of a centre that the tiling of a row fixes
PART_SLACK = 0.03       # m, plus 3 % of the size: a tile this much shorter than a brick is the whole brick
POSITION_FLOOR = 0.003  # m: the least position sigma a detection claims (depth noise is correlated)
DEPTH_FLOOR_SHARE = 0.5  # ... and at least this share of the depth noise at the brick's range
YAW_FLOOR = np.radians(0.5)
# A vertical face of the box fixes the fit along its normal only when its points were seen:
# at least FACE_POINTS within FACE_BAND of its plane, below the top face and off the other
# axis's faces. Without them the interior points stop a grid step short of the box's edges and
# the box slides between them at no cost: the depth fit's covariance, from a piecewise cost,
# does not know it (a brick between touching neighbours, a row's far side).
FACE_POINTS = 8
FACE_BAND = 0.03        # m
FREE_VARIANCE = 1e6     # m^2: a direction nothing fixed (capped by Detector._detection)
FAR_SIDE_FADE = 0.25    # cosine to the line of sight under which an axis's far side fades out (_extent_guess)


def _slack(size: float) -> float:
    """How much shorter than whole bricks a side may be and still be whole bricks (PART_SLACK)."""
    return PART_SLACK + 0.03 * size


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


def _trimmed_range(s: npt.NDArray[np.float64], share: float = 0.005) -> tuple[float, float]:
    """The values' range without the outermost ``share`` at each end (depth noise's outliers)."""
    k = int(share * (len(s) - 1))
    if k == 0:
        return float(s.min()), float(s.max())
    part = np.partition(s, (k, len(s) - 1 - k))
    return float(part[k]), float(part[len(s) - 1 - k])


def parts(points_world: npt.NDArray[np.float64], normals_world: npt.NDArray[np.float64],
          brick: _core.Brick, eroded: float = 0.0, gap: float = 2 * FOOTPRINT_CELL,
          at_border: Optional[npt.NDArray[np.bool_]] = None, eye_world: Optional[npt.NDArray[np.float64]] = None,
          row_step: float = 0.0) -> list[Part]:
    """One colour component's points (world frame) split by layer and by gaps, each part's
    rectangle and tiling (C++: ``brickfit._core.split_footprint``, docs/multi_tracking.md).
    ``eroded``: metres the interior samples leave out of the footprint's width (two grid
    steps at the part's range). ``gap``: the spacing of the samples on the ground beyond which
    parts split (it grows with range: a top face seen at a grazing angle). ``at_border``: per
    point, whether its pixel is at the image's border. ``eye_world`` and ``row_step`` (the
    grid's pitch over the focal length, radians): consecutive sampled rows lie
    ``row_step r^2 / h`` apart on a top face (r: the range, h: the eye's height over the
    face), a tenth of a metre at 5 m, so a top face's far edge is known to about that: half of
    it along the line of sight is no misfit in the tiling."""
    found = _core.split_footprint(points_world, normals_world, brick, eroded, gap, at_border, eye_world, row_step)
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


def tile_hypotheses(part: Part, points_world: npt.NDArray[np.float64], brick: _core.Brick,
                    eye_world: npt.NDArray[np.float64],
                    long_u1: Optional[bool] = None, covered: bool = False
                    ) -> list[tuple[npt.NDArray[np.float64], npt.NDArray[np.intp], tuple[float, float],
                                    tuple[float, float]]]:
    """The part's tiles as brick hypotheses: (T_world_brick guess, indices of their points,
    how sure the tiling is of the centre along the brick's length and across it, one sigma in
    metres: a part whose side is whole bricks long fixes their centres along it, to the misfit;
    inf where the side is a part of a brick's; and the standard deviation of where a part's
    brick lies along the sides it is shorter than the brick, 0 along whole ones)."""
    u1 = np.array([np.cos(part.yaw90), np.sin(part.yaw90)])
    u2 = np.array([-u1[1], u1[0]])
    e1, e2 = part.extents
    m, n = part.m, part.n
    if long_u1 is None:
        long_u1 = part.long_u1
    elif long_u1 != part.long_u1:
        cut1, cut2 = part.cut[0] or part.cut[1], part.cut[2] or part.cut[3]
        m = _core.brick_count(e1 if long_u1 else e2, brick.length, cut1 if long_u1 else cut2)
        n = _core.brick_count(e2 if long_u1 else e1, brick.width, cut2 if long_u1 else cut1)
    u_long, u_across = (u1, u2) if long_u1 else (u2, u1)
    e_long, e_across = (e1, e2) if long_u1 else (e2, e1)
    idx = part.idx
    # A side that is whole bricks long (to within _slack each) is tiled with the bricks'
    # own size, centred on the side (its two ends are measured with the same noise, so its
    # middle is surer than either end); a shorter one is shared out among its tiles.
    # An end cut by the image's border is not the part's end: the tiles start from the other.
    origin = np.array(part.origin, dtype=np.float64)
    tile_long, tile_across = max(e_long / m, 1e-6), max(e_across / n, 1e-6)
    cut_long = part.cut[0:2] if long_u1 else part.cut[2:4]      # (low, high) ends along the length
    cut_across = part.cut[2:4] if long_u1 else part.cut[0:2]
    for k, (extent, count, size, cut) in enumerate(((e_long, m, brick.length, cut_long),
                                                     (e_across, n, brick.width, cut_across))):
        u = u_long if k == 0 else u_across
        whole = abs(extent - count * size) < _slack(size) * count
        if not (whole or any(cut)):
            continue
        if cut[0] and not cut[1]:
            shift = extent - count * size   # anchored at the high end
        elif cut[1] and not cut[0]:
            shift = 0.0                     # anchored at the low end
        else:
            shift = (extent - count * size) / 2
        origin += shift * u
        if k == 0:
            tile_long = size
        else:
            tile_across = size
    rel = points_world[idx, :2] - origin
    s_long, s_across = rel @ u_long, rel @ u_across
    i_long = np.clip(np.floor(s_long / tile_long), 0, m - 1).astype(np.int64)
    i_across = np.clip(np.floor(s_across / tile_across), 0, n - 1).astype(np.int64)
    yaw = float(np.arctan2(u_long[1], u_long[0]))
    z = (part.layer + 0.5) * brick.height
    miss_long, miss_across = abs(e_long - m * brick.length) / m, abs(e_across - n * brick.width) / n
    sigma = (max(TILE_SIGMA, miss_long) if miss_long < _slack(brick.length) else np.inf,
             max(TILE_SIGMA, miss_across) if miss_across < _slack(brick.width) else np.inf)
    out = []
    for i in range(m):
        for j in range(n):
            sel = idx[(i_long == i) & (i_across == j)]
            if len(sel) < 3:
                continue
            centre = origin + (i + 0.5) * tile_long * u_long + (j + 0.5) * tile_across * u_across
            # A tile shorter than the brick is a part of it. Under a next layer (``covered``),
            # along an axis that points at the eye (a top face hidden under the next layer
            # leaves the near face) the brick's centre lies half a brick behind the seen side. Across the line of sight the
            # hidden side is unknown: the centre is anywhere the brick still covers the seen
            # part, uniformly, a standard deviation of slack / sqrt(12) (the local fit's
            # covariance cannot know it).
            to_eye = eye_world[:2] - centre
            to_eye = to_eye / max(1e-9, float(np.linalg.norm(to_eye)))
            slack = [0.0, 0.0]  # along the length, across
            for k, (u, tile, size) in enumerate(((u_long, tile_long, brick.length), (u_across, tile_across, brick.width))):
                if tile >= size - _slack(size):
                    continue
                if covered and tile < 0.6 * size and abs(float(to_eye @ u)) > 0.5:
                    centre = centre - np.sign(to_eye @ u) * (size - tile) / 2 * u
                else:
                    slack[k] = (size - tile) / np.sqrt(12.0)
            tile_sigma = (sigma[0] if not slack[0] else np.inf, sigma[1] if not slack[1] else np.inf)
            out.append((planar_transform(centre[0], centre[1], z, yaw), sel, tile_sigma, (slack[0], slack[1])))
    return out


def _boxes_overlap(T_a: npt.NDArray[np.float64], T_b: npt.NDArray[np.float64], brick: _core.Brick,
                   share: float = 0.25) -> bool:
    """Whether two boxes of the brick's size overlap by more than ``share`` of a footprint
    (each measured in the other's frame, the larger taken): two boxes of one brick, not two
    bricks side by side or end to end, which touch but do not overlap."""
    d = T_b[:3, 3] - T_a[:3, 3]
    if float(d @ d) >= brick.length**2 + brick.width**2 + (0.5 * brick.height) ** 2:
        return False  # (then either the heights differ by half a brick or the footprints miss)
    best = 0.0
    for T1, T2 in ((T_a, T_b), (T_b, T_a)):
        rel = T1[:3, :3].T @ (T2[:3, 3] - T1[:3, 3])
        if abs(rel[2]) >= 0.5 * brick.height:
            return False
        best = max(best, max(0.0, 1.0 - abs(rel[0]) / brick.length) * max(0.0, 1.0 - abs(rel[1]) / brick.width))
    return best > share


def _on_layer(T_world_fit: npt.NDArray[np.float64], layer: int, brick: _core.Brick) -> Optional[npt.NDArray[np.float64]]:
    """A fitted pose put where a brick can lie: flat (the fit's roll and pitch, free where few
    points were seen, set to 0) on the ground or on a layer (its centre at (layer + 1/2) height);
    None when the fit is further than a quarter height from there (it explains no brick)."""
    z = (layer + 0.5) * brick.height
    if not abs(T_world_fit[2, 3] - z) < brick.height / 4:
        return None
    return planar_transform(T_world_fit[0, 3], T_world_fit[1, 3], z, planar_yaw(T_world_fit))


def face_support(T_world_box: npt.NDArray[np.float64], size: tuple[float, float, float],
                 points_world: npt.NDArray[np.float64], normals_world: npt.NDArray[np.float64],
                 eye_world: npt.NDArray[np.float64]) -> tuple[bool, bool]:
    """Whether the box's vertical face that looks at the eye, along its x (length) and along
    its y, was seen (FACE_POINTS): only then does the depth fix the box along that axis."""
    R, c = T_world_box[:3, :3], T_world_box[:3, 3]
    P = (points_world - c) @ R       # box frame
    N = normals_world @ R            # zero where none was taken
    to_eye = R.T @ (eye_world - c)
    half = np.asarray(size) / 2.0
    below_top = P[:, 2] < half[2] - 0.02
    out = []
    for j, o in ((0, 1), (1, 0)):
        s = 1.0 if to_eye[j] >= 0 else -1.0
        on = (below_top & (np.abs(P[:, j] - s * half[j]) < FACE_BAND) & (np.abs(P[:, o]) < half[o] - 0.02)
              & (np.abs(N[:, o]) < 0.8))
        out.append(int(on.sum()) >= FACE_POINTS)
    return out[0], out[1]


def _extent_guess(T_world_fit: npt.NDArray[np.float64], T_world_guess: npt.NDArray[np.float64],
                  support: tuple[bool, bool], points_world: npt.NDArray[np.float64],
                  eye_world: npt.NDArray[np.float64], pixel_angle: float, height: float) -> npt.NDArray[np.float64]:
    """The tiling's guess with its place along each axis that no seen face fixes replaced by
    the middle of the points' extent along the fit's axes (less the outermost 0.5 %). On the
    side facing the eye the face's points, even grazing ones, reach the edge; on the far side
    the last interior sample of the top face lies one sample short of it: that side is
    extended by the spacing of the samples there (``pixel_angle``: the grid's pitch over the
    focal length; across the line of sight r of it, along it r^2 / h, r the range and h the
    eye's height over the top of a box ``height`` high)."""
    T = T_world_guess.copy()
    R, c = T_world_fit[:3, :3], T_world_fit[:3, 3]
    P = (points_world - c) @ R
    view = c - eye_world
    r = float(np.linalg.norm(view))
    h = max(0.1, float(eye_world[2]) - (float(c[2]) + height / 2))  # the eye over the top face
    ground = view[:2] / max(1e-9, float(np.linalg.norm(view[:2])))
    for j in (0, 1):
        u = R[:, j]
        if support[j] or len(P) < 3:
            continue
        lo, hi = _trimmed_range(P[:, j])
        along = float(u[:2] @ ground)  # > 0: the +j side is the far one
        # the spacing of the samples along u there; an axis across the line of sight has no far
        # side (both of its faces grazing alike): the extension fades to 0 towards it
        spacing = pixel_angle * r * float(np.hypot((1.0 - along * along) ** 0.5, along * r / h))
        spacing *= min(1.0, abs(along) / FAR_SIDE_FADE)
        if along > 0:
            hi += spacing
        else:
            lo -= spacing
        T[:3, 3] += (c + 0.5 * (lo + hi) * u - T[:3, 3]) @ u * u
    return T


def _free_where_unseen(cov: npt.NDArray[np.float64], support: tuple[bool, bool]) -> npt.NDArray[np.float64]:
    """The fit's covariance with the directions no seen face fixes made free (FREE_VARIANCE)."""
    cov = cov.copy()
    for j in (0, 1):
        if not support[j]:
            cov[j, :] = 0.0
            cov[:, j] = 0.0
            cov[j, j] = FREE_VARIANCE
    return cov


def _fuse_with_tiling(T_world_fit: npt.NDArray[np.float64], cov: npt.NDArray[np.float64],
                      T_world_tile: npt.NDArray[np.float64], tile_sigma: tuple[float, float]
                      ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Along the brick's length (x) and across it (y) the depth may leave a fit free (a side
    face hidden by the touching neighbour, an end face seen grazing) where the tiling of the
    part fixes the centre: the two fused, each weighted by its information."""
    offset = T_world_fit[:3, :3].T @ (T_world_tile[:3, 3] - T_world_fit[:3, 3])  # brick frame
    cov = cov.copy()
    delta = np.zeros(3)
    for j in (0, 1):
        var_r, var_t = cov[j, j], tile_sigma[j] ** 2
        if not np.isfinite(var_t) or not np.isfinite(var_r) or var_r <= 0:
            continue
        w = var_r / (var_r + var_t)  # the tile's weight
        delta[j] = w * offset[j]
        cov[j, :] *= np.sqrt(1.0 - w)
        cov[:, j] *= np.sqrt(1.0 - w)
    T = T_world_fit.copy()
    T[:3, 3] += T[:3, :3] @ delta
    return T, cov


@dataclass
class _TileFit:
    """One tile's fit and its tiling (Detector.detect's per-tile path)."""

    T_world_fit: npt.NDArray[np.float64]
    covariance: npt.NDArray[np.float64]
    support: tuple[bool, bool]
    inlier_ratio: float
    points: int
    T_world_guess: npt.NDArray[np.float64]
    sel: npt.NDArray[np.intp]
    tile_sigma: tuple[float, float]
    slack: tuple[float, float]


def _share_row_offsets(fits: list[_TileFit]) -> list[_TileFit]:
    """The tiles of one part lie whole bricks apart: where the depth fixed some of them along
    an axis (their outer face seen) and not others (between touching neighbours), the others'
    tiles take the seen ones' offset from their tiles, the weighted mean of the others' (each
    tile leaves itself out: its own fit is fused with its tile after). A tile's extent-based
    place is a few centimetres off where the part's outer face is a noisy grazing one."""
    if len(fits) < 2:
        return fits
    out = []
    for k, f in enumerate(fits):
        guess, sigma = f.T_world_guess.copy(), list(f.tile_sigma)
        for j in (0, 1):
            if not np.isfinite(f.tile_sigma[j]):
                continue  # a part of a brick along j: its tile is not a whole brick's place
            u = f.T_world_guess[:3, j]
            num = den = 0.0
            for i, g in enumerate(fits):
                if i == k or not g.support[j] or not np.isfinite(g.tile_sigma[j]):
                    continue
                var = max(float(g.covariance[j, j]), TILE_SIGMA**2)
                num += float((g.T_world_fit[:3, 3] - g.T_world_guess[:3, 3]) @ u) / var
                den += 1.0 / var
            if den > 0.0:
                guess[:3, 3] += (num / den) * u
                sigma[j] = float(np.sqrt(1.0 / den + TILE_SIGMA**2))  # and the spacing's own error
        out.append(replace(f, T_world_guess=guess, tile_sigma=(sigma[0], sigma[1])))
    return out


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
                                cfg.step / self.camera.fy)))
        # the long axes that no ambiguity clouds: stockpile rows (and walls) lie parallel
        frame_yaws = [p.yaw90 + (0.0 if p.long_u1 else np.pi / 2) for *_, ps in found for p in ps
                      if not p.ambiguous and p.m * p.n >= 1 and len(p.idx) >= cfg.min_points]
        t2 = time.perf_counter()
        detections: list[Detection] = []
        for colour, brick, pts, inner, world, normals_w, ps in found:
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
                sure_yaw = long_u1 is not None or not part.ambiguous
                covered = any(q.layer == part.layer + 1 and len(q.idx) >= cfg.min_points for q in ps)
                tiles = tile_hypotheses(part, world, brick, t, long_u1, covered)
                row = self._fit_row(part, tiles, brick, colour, pts, inner, world, normals_w, long_u1, T_world_camera,
                                    T_camera_world)
                if row is not None:
                    for d in row:
                        d.constrained = d.constrained and sure_yaw
                        d.ambiguous = not sure_yaw
                    detections.extend(row)
                    continue
                fits = []
                for T_world_guess, sel, tile_sigma, slack in tiles:
                    if len(sel) < cfg.min_points:
                        continue
                    f = self._refine_tile(brick, pts, inner, world, normals_w, T_world_guess, sel, tile_sigma, slack,
                                          T_world_camera, T_camera_world, part.layer)
                    if f is not None:
                        fits.append(f)
                for f in _share_row_offsets(fits):
                    T_world_brick, cov = _fuse_with_tiling(f.T_world_fit, f.covariance, f.T_world_guess, f.tile_sigma)
                    d = self._detection(brick, colour, pts, inner, inner[f.sel], T_camera_world @ T_world_brick,
                                        T_world_camera, cov, f.points, f.inlier_ratio, part.layer, f.slack)
                    d.constrained = d.constrained and sure_yaw
                    d.ambiguous = not sure_yaw
                    detections.append(d)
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
            if any(k.colour == d.colour and _boxes_overlap(k.T_world_brick, d.T_world_brick, brick) for k in kept):
                continue
            kept.append(d)
        return kept

    def _fit_row(self, part: Part, tiles: list, brick: _core.Brick, colour: int, pts: npt.NDArray[np.float32],
                 inner: npt.NDArray[np.intp], world: npt.NDArray[np.float64], normals_w: npt.NDArray[np.float64],
                 long_u1: Optional[bool],
                 T_world_camera: npt.NDArray[np.float64],
                 T_camera_world: npt.NDArray[np.float64]) -> Optional[list[Detection]]:
        """A part that is whole bricks side by side (or end to end), every side a whole number
        of bricks long (to _slack each) and no end at the image's border: the row fitted as one
        box of their joint size (its touching faces are hidden, its outer faces fix it), each
        brick's pose the row's, offset by its place in it. None when the part is not such a
        row (a part of one, one cut by the border, or one brick)."""
        cfg = self.config
        # (the part's tiles: a row's sides are whole bricks, so the under-a-layer shift, which
        # only moves tiles shorter than 0.6 of a brick, never touches them)
        if len(tiles) < 2 or any(sl[0] or sl[1] for *_, sl in tiles):
            return None
        lu1 = part.long_u1 if long_u1 is None else long_u1
        e_long, e_across = part.extents if lu1 else part.extents[::-1]
        m = max(1, int(round(e_long / brick.length)))
        n = max(1, int(round(e_across / brick.width)))
        if (m * n < 2 or any(part.cut) or abs(e_long - m * brick.length) > _slack(brick.length) * m
                or abs(e_across - n * brick.width) > _slack(brick.width) * n):
            return None
        row = _core.Brick(brick.name, m * brick.length, n * brick.width, brick.height, brick.mass, brick.hsv)  # mass unused
        u1 = np.array([np.cos(part.yaw90), np.sin(part.yaw90)])
        u2 = np.array([-u1[1], u1[0]])
        u_long, u_across = (u1, u2) if lu1 else (u2, u1)
        e1, e2 = part.extents
        centre = part.origin + e1 / 2 * u1 + e2 / 2 * u2
        T_world_row_guess = planar_transform(centre[0], centre[1], (part.layer + 0.5) * brick.height,
                                      float(np.arctan2(u_long[1], u_long[0])))
        members_all = inner[part.idx]
        fit = members_all[:: max(1, len(members_all) // (2 * cfg.max_fit_points))]
        res = _core.refine_pose(pts[fit], np.zeros((0, 2), np.float32), row, self.camera,
                                T_camera_world @ T_world_row_guess, cfg.refine)
        if not res.ok or res.inlier_ratio < cfg.min_inlier_ratio:
            return None
        T_fit = T_world_camera @ np.asarray(res.T_camera_brick)
        T_world_row = _on_layer(T_fit, part.layer, brick)
        if T_world_row is None:
            return None
        miss_long, miss_across = abs(e_long - m * brick.length), abs(e_across - n * brick.width)
        row_sigma = (max(TILE_SIGMA, miss_long), max(TILE_SIGMA, miss_across))
        support = face_support(T_world_row, (row.length, row.width, row.height), world[part.idx], normals_w[part.idx],
                               T_world_camera[:3, 3])
        # where no face fixed the fit, the row lies over its points' extent, measured along the
        # fit's own axes (the part's rectangle is turned by its vertical faces' few-degree
        # error, which moves the centre of a part with a hidden corner by centimetres)
        T_world_row_guess = _extent_guess(T_world_row, T_world_row_guess, support, world[part.idx],
                                          T_world_camera[:3, 3], cfg.step / self.camera.fx, row.height)
        T_world_row, cov_row = _fuse_with_tiling(T_world_row, _free_where_unseen(np.array(res.covariance), support),
                                                 T_world_row_guess, row_sigma)
        sig_yaw = float(np.sqrt(max(cov_row[5, 5], 0.0)))
        # the points of each brick: those over its place in the row
        rel = (world[part.idx, :2] - T_world_row[:2, 3]) @ T_world_row[:2, :2]  # row frame (x along the length)
        i_long = np.clip(np.floor(rel[:, 0] / brick.length + m / 2), 0, m - 1).astype(np.int64)
        i_across = np.clip(np.floor(rel[:, 1] / brick.width + n / 2), 0, n - 1).astype(np.int64)
        out = []
        for i in range(m):
            for j in range(n):
                members = members_all[(i_long == i) & (i_across == j)]
                if len(members) < cfg.min_points:
                    continue
                offset = np.array([(i + 0.5 - m / 2) * brick.length, (j + 0.5 - n / 2) * brick.width, 0.0])
                T_world_brick = T_world_row.copy()
                T_world_brick[:3, 3] += T_world_row[:3, :3] @ offset
                T_camera_brick = T_camera_world @ T_world_brick
                cov = cov_row.copy()
                # the row's yaw uncertainty moves a brick off its centre by its lever arm
                cov[0, 0] += (offset[1] * sig_yaw) ** 2
                cov[1, 1] += (offset[0] * sig_yaw) ** 2
                out.append(self._detection(brick, colour, pts, inner, members, T_camera_brick, T_world_camera, cov,
                                           len(fit), float(res.inlier_ratio), part.layer, (0.0, 0.0)))
        return out

    def _refine_tile(self, brick: _core.Brick, pts: npt.NDArray[np.float32], inner: npt.NDArray[np.intp],
                     world: npt.NDArray[np.float64], normals_w: npt.NDArray[np.float64],
                     T_world_guess: npt.NDArray[np.float64], sel: npt.NDArray[np.intp], tile_sigma: tuple[float, float],
                     slack: tuple[float, float], T_world_camera: npt.NDArray[np.float64],
                     T_camera_world: npt.NDArray[np.float64], layer: int) -> Optional[_TileFit]:
        """One tile's points (``sel``, into the part's interior ones) refined against one brick,
        the fit's covariance with the directions no seen face fixes made free; None when the fit
        fails or explains no brick."""
        cfg = self.config
        members = inner[sel]
        fit = members[:: max(1, len(members) // cfg.max_fit_points)]
        guess = T_camera_world @ T_world_guess
        res = _core.refine_pose(pts[fit], np.zeros((0, 2), np.float32), brick, self.camera, guess, cfg.refine)
        if not res.ok or res.inlier_ratio < cfg.min_inlier_ratio:
            return None
        T_fit = T_world_camera @ np.asarray(res.T_camera_brick)
        T_world_fit = _on_layer(T_fit, layer, brick)
        if T_world_fit is None:
            return None
        support = face_support(T_world_fit, (brick.length, brick.width, brick.height), world[sel], normals_w[sel],
                               T_world_camera[:3, 3])
        return _TileFit(T_world_fit, _free_where_unseen(np.array(res.covariance), support), support,
                        float(res.inlier_ratio), len(fit), T_world_guess, sel, tile_sigma, slack)

    def _detection(self, brick: _core.Brick, colour: int, pts: npt.NDArray[np.float32], inner: npt.NDArray[np.intp],
                   members: npt.NDArray[np.intp], T_camera_brick: npt.NDArray[np.float64],
                   T_world_camera: npt.NDArray[np.float64], cov: npt.NDArray[np.float64], points: int,
                   inlier_ratio: float, layer: int, slack: tuple[float, float]) -> Detection:
        cfg = self.config
        # no direction surer than the part's slack along it, nor than the floors; and none
        # less sure than the seen points allow: the centre is within a brick's length of them
        # (a fit's unbounded variance would only make the filter's equations ill-conditioned)
        cov = np.where(np.isfinite(cov), cov, 0.0)
        cap = (2.0 * brick.length) ** 2
        # the floor grows with the depth noise at the brick's range (its errors are correlated
        # over the brick's points: averaging them does not take it away)
        z = float(T_camera_brick[2, 3])
        sigma_z = cfg.refine.depth_sigma_a + cfg.refine.depth_sigma_b * (z - 0.4) ** 2
        position_floor = max(POSITION_FLOOR, DEPTH_FLOOR_SHARE * sigma_z)
        for j, floor in ((0, slack[0]), (1, slack[1]), (2, 0.0)):
            if not cov[j, j] < cap:
                cov[j, :] = 0.0
                cov[:, j] = 0.0
                cov[j, j] = cap
            cov[j, j] = max(cov[j, j], floor**2, position_floor**2)
        for j in (3, 4, 5):
            if not cov[j, j] < (np.pi / 2) ** 2:
                cov[j, :] = 0.0
                cov[:, j] = 0.0
                cov[j, j] = (np.pi / 2) ** 2
        cov[5, 5] = max(cov[5, 5], YAW_FLOOR**2)
        # the tile's samples (border ones in proportion) over the whole brick's silhouette
        area, in_image = silhouette(self.camera, brick, T_camera_brick)
        expected = area / (cfg.step * cfg.step)
        w = self._weights[colour]
        seen = float(w[members].sum()) * self._scale[colour]
        fraction = float(min(1.0, seen / expected)) if expected > 0 else 0.0
        sig = np.sqrt(np.maximum(np.diag(cov), 0.0))
        constrained = bool(np.all(np.isfinite(sig)) and sig[:3].max() <= cfg.max_position_sigma
                           and sig[5] <= cfg.max_yaw_sigma)
        return Detection(colour, T_world_camera @ T_camera_brick, T_camera_brick, cov, points, fraction, in_image,
                         inlier_ratio, constrained, layer)
