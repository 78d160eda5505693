"""The wall's base as the strategy sees it: the purple plate, found by its colour, gives the
wall frame ``T_odom_wall`` (docs/wall.md, docs/frames.md).

The base lies flat on the ground, so each of its pixels is back-projected by intersecting the
pixel's ray with the plate's plane (z = its thickness in the odometry frame, where z is
sensed, not dead-reckoned): no depth noise enters, only the pixel's quantisation and the
camera's pose. Of the rgb segment only its **near edge** (the long side towards the robot, the
wall frame's y = 0; with a blue brick held, its far edge, y = 0.4 m: ``fit(edge="far")``) and
its **ends** (x = 0 at the corner, x = 4 m) are used, from the plate's outline against bare
ground (:func:`outline`: sub-pixel, between a plate pixel and a ground pixel; an outline
against the held brick or the robot is not the plate's): the laid bricks cover its middle
(they are 0.2 m wide on a 0.4 m plate) and may hide its far edge, never its near one.

The fit, in the frame of the current estimate (x along the segment, y across): the near edge
is, in each 5 cm bin along x, the smallest y of the plate's points; a straight line through
those minima (least squares, then again without the bins more than 1.5 cm off) gives the
direction and the offset across; the end nearest the slot, seen when the near-edge strip
stops short of the image's border, gives the position along. Frames given while the base
stands still are pooled (:meth:`WallEstimator.start_survey`), so that the arm may turn the camera
from the end to the slot.
"""

from __future__ import annotations

from typing import Optional

import cv2
import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.geometry import planar_transform, planar_yaw, transform_points
from brickfit.pipeline import segment
from brickfit.strategy.interface import CameraFrame

BASE_HSV = brickfit.HsvRange(125, 155, 100, 255, 40, 255)  # the base's purple (brickfit.sim.wall.BASE_RGBA)
BASE_THICKNESS = 0.003   # m (brickfit.sim.wall)
SEGMENT_LENGTH = 4.0     # m
SEGMENT_WIDTH = 0.4      # m
FAR_FROM = 0.7           # m along: the far edge is used from here on (before, the orange segment goes on)
BIN = 0.05               # m along the segment, for the near edge
EDGE_INLIER = 0.015      # m: bins this far from the first line are left out of the second
MIN_EDGE_BINS = 6        # bins with points: fewer and the frame's line is not used
MIN_INLIERS = 12         # bins on the near edge's line: fewer and the fit is refused
MIN_EXTENT = 0.6         # m along the segment the line's bins must span
BORDER = 6               # px: a strip reaching this close to the image's border may go on beyond it
END_WINDOW = 0.8         # m: an end is looked for this far either side of where the estimate has it

MIN_BLOB = 30            # px: smaller purple blobs are left out
GROUND_SAT = 40          # bare ground's saturation is below this (0-255)
GROUND_HUE = (15, 45)    # and its hue (OpenCV's 0-180) within this
EDGE_BAND = 0.015        # m: in a bin, the outline points within this of the nearest are the near edge's


def plane_points(u: npt.NDArray[np.float64], v: npt.NDArray[np.float64], camera: brickfit.CameraIntrinsics,
                 T_odom_camera: npt.NDArray[np.float64], z: float = BASE_THICKNESS
                 ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """Image points (u, v, pixels, sub-pixel) on the plane at height ``z`` (odometry frame), as
    (N, 2) x, y; and for each whether it lies within BORDER px of the image's border."""
    rays = np.stack([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, np.ones(u.size)])
    d = T_odom_camera[:3, :3] @ rays
    o = T_odom_camera[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (z - o[2]) / d[2]
    ok = np.isfinite(t) & (t > 0) & (t < 8.0)
    p = o[:2, None] + d[:2] * t
    border = (u < BORDER) | (v < BORDER) | (u >= camera.width - BORDER) | (v >= camera.height - BORDER)
    return p.T[ok], border[ok]


def outline(plate: npt.NDArray[np.bool_], ground: npt.NDArray[np.bool_]
            ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The plate's outline against bare ground, sub-pixel: the midpoint (u, v) between each
    two pixels side by side or one above the other, one of the plate and one of the ground (an
    outline against the held brick, the robot or the image's border is not the plate's). The
    boundary lies between their centres: a plate pixel's own centre lies up to a pixel inside
    it, which from the placing stand-off's grazing view is 1-2 cm on the ground (the fit was
    1.1-2.0 cm across towards the far side in builds, seeds 0-1)."""
    across = (plate[:, :-1] & ground[:, 1:]) | (ground[:, :-1] & plate[:, 1:])
    down = (plate[:-1] & ground[1:]) | (ground[:-1] & plate[1:])
    va, ua = np.nonzero(across)
    vd, ud = np.nonzero(down)
    return np.concatenate([ua + 0.5, ud]).astype(np.float64), np.concatenate([va, vd + 0.5]).astype(np.float64)


def plate_mask(hsv: npt.NDArray[np.uint8], min_pixels: int = MIN_BLOB) -> npt.NDArray[np.bool_]:
    """Every pixel of the base's purple (OpenCV HSV), in blobs of at least ``min_pixels``: not
    only the largest component, as the brick segmentation takes (the held brick, the laid bricks
    and the robot cut the plate's image into pieces)."""
    lo = (BASE_HSV.hue_min, BASE_HSV.sat_min, BASE_HSV.val_min)
    hi = (BASE_HSV.hue_max, BASE_HSV.sat_max, BASE_HSV.val_max)
    raw = cv2.inRange(hsv, lo, hi)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(raw, connectivity=8)
    keep = np.zeros(n, dtype=bool)
    keep[1:] = stats[1:, cv2.CC_STAT_AREA] >= min_pixels
    return keep[labels]


def bare_ground(hsv: npt.NDArray[np.uint8]) -> npt.NDArray[np.bool_]:
    """Pixels of bare ground: grey (low saturation), neither dark nor bright, of a warm grey
    (the arena's floor, brickfit.sim.scene.GROUND_RGBA, hue 30): the arm's links and the
    magnet are a bluish grey (hue 120, as unsaturated), and an outline against them, in
    front of the plate, is not the plate's."""
    h, sat, val = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    return (sat < GROUND_SAT) & (val > 50) & (val < 220) & (h >= GROUND_HUE[0]) & (h <= GROUND_HUE[1])


def robust_line(points: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """y = a x + b through (N, 2) points: of the lines through every pair, the one most points
    lie within EDGE_INLIER of, then least squares on those. Returns ((a, b), inliers)."""
    n = len(points)
    best = np.zeros(n, dtype=bool)
    for i in range(n):
        for j in range(i + 1, n):
            dx = points[j, 0] - points[i, 0]
            if abs(dx) < 2 * BIN:
                continue
            a = (points[j, 1] - points[i, 1]) / dx
            b = points[i, 1] - a * points[i, 0]
            inl = np.abs(a * points[:, 0] + b - points[:, 1]) < EDGE_INLIER
            if inl.sum() > best.sum():
                best = inl
    if best.sum() < 2:
        return np.zeros(2), best
    line = np.polyfit(points[best, 0], points[best, 1], 1)
    return line, np.abs(np.polyval(line, points[:, 0]) - points[:, 1]) < EDGE_INLIER


def end_position(r: npt.NDArray[np.float64], end: float, window: float = END_WINDOW) -> Optional[float]:
    """Where the rgb segment ends (x, in a frame whose x axis is its near edge), from outline
    points ``r``: its short edge there (per 5 cm across the segment, y 0.05-0.35 m, the
    smallest x at the corner, ``end`` 0, the largest at the free end, 4 m; their median). At
    the corner that edge goes on as the orange segment's outer edge, but the orange segment's
    *inner* edge lies 0.4 m further in (x = 0.4 from y = 0.4 on) and is the one seen when the
    outer is hidden: only the rgb segment's own width is used. Looked for within ``window`` of
    ``end``. None when too little is seen."""
    sel = r[(r[:, 1] > 0.05) & (r[:, 1] < 0.35) & (np.abs(r[:, 0] - end) < window)]
    pick = np.min if end == 0.0 else np.max
    if len(sel) < 20:
        return None
    bins = np.floor(sel[:, 1] / BIN).astype(np.int64)
    values = [float(pick(sel[bins == k, 0])) for k in np.unique(bins)]
    if len(values) < 3:
        return None
    return float(np.median(values))


class WallEstimator:
    """The wall frame in the odometry frame, from the base's purple pixels (module docstring).
    ``T_odom_wall``: the current estimate (the prior until a survey succeeds)."""

    def __init__(self, camera: brickfit.CameraIntrinsics, T_odom_wall_prior: npt.ArrayLike) -> None:
        self.camera = camera
        self.T_odom_wall = np.array(T_odom_wall_prior, dtype=np.float64)
        self.surveys = 0
        self.last_fit: dict[str, object] = {}
        self._points: list[npt.NDArray[np.float64]] = []
        self._border: list[npt.NDArray[np.bool_]] = []
        self.mask_: Optional[npt.NDArray[np.bool_]] = None

    def start_survey(self) -> None:
        """Forgets the pooled points: the frames from now on are of one standstill."""
        self._points, self._border = [], []

    def observe(self, frame: Optional[CameraFrame]) -> int:
        """Pools the plate's pixels of ``frame``; returns how many."""
        if frame is None:
            return 0
        hsv = cv2.cvtColor(np.ascontiguousarray(frame.rgb), cv2.COLOR_RGB2HSV)
        self.mask_ = plate_mask(hsv)
        if not self.mask_.any():
            return 0
        u, v = outline(self.mask_, bare_ground(hsv))
        p, border = plane_points(u, v, self.camera, frame.T_odom_camera)
        self._points.append(p)
        self._border.append(border)
        return int(len(p))

    def pooled(self) -> int:
        return int(sum(len(p) for p in self._points))

    def fit(self, end: Optional[float] = None, edge: str = "near", end_window: float = END_WINDOW) -> bool:
        """Fits the pooled points (module docstring) and, when it holds, updates
        ``T_odom_wall``. ``end``: the wall frame's x of the end to fix the position along the
        segment with (0 or SEGMENT_LENGTH), looked for within ``end_window`` of where the
        estimate has it; None keeps the position along. ``edge``: "near",
        or "far" (the long side away from the robot, y = SEGMENT_WIDTH, from FAR_FROM along:
        a held 1.2 m brick hides the near one from the placing stand-off; the same fit with
        y mirrored). Returns whether the edge was found (``last_fit`` says what was seen)."""
        if edge not in ("near", "far"):
            raise ValueError(f"edge: expected 'near' or 'far', got {edge!r}")
        edge_name = edge
        if not self._points:
            self.last_fit = {"edge_bins": 0}
            return False
        p_odom = np.concatenate(self._points)
        border = np.concatenate(self._border)
        T_wall_odom = np.linalg.inv(self.T_odom_wall)
        q = (T_wall_odom[:2, :2] @ p_odom.T).T + T_wall_odom[:2, 3]
        # the rgb segment near the current estimate (the orange one lies beyond y = 0.4)
        q_all = q
        if edge_name == "far":  # mirrored: the far edge is the near one of y' = SEGMENT_WIDTH - y
            q = np.column_stack([q[:, 0], SEGMENT_WIDTH - q[:, 1]])
        lo = FAR_FROM if edge_name == "far" else -0.5
        keep = (q[:, 1] > -0.5) & (q[:, 1] < 0.35) & (q[:, 0] > lo) & (q[:, 0] < SEGMENT_LENGTH + 0.5)
        q, border = q[keep], border[keep]
        if len(q) < 50:
            self.last_fit = {"edge_bins": 0}
            return False
        bins = np.floor(q[:, 0] / BIN).astype(np.int64)
        order = np.lexsort((q[:, 1], bins))
        first = np.ones(len(order), dtype=bool)
        first[1:] = bins[order][1:] != bins[order][:-1]
        # per bin, the near edge: the median of the outline points within EDGE_BAND of the
        # nearest one (the rendered outline is a few pixels wide); a bin whose nearest point is
        # at the image's border is left out (the edge may be beyond)
        sq, sb, sbins = q[order], border[order], bins[order]
        starts = np.flatnonzero(first)
        ends = np.append(starts[1:], len(order))
        rows = []
        for a, b in zip(starts, ends):
            if sb[a]:
                continue
            ys = sq[a:b, 1]
            band = ys < ys[0] + EDGE_BAND
            rows.append((float(np.median(sq[a:b, 0][band])), float(np.median(ys[band]))))
        edge = np.array(rows).reshape(-1, 2)
        if len(edge) < MIN_EDGE_BINS:
            self.last_fit = {"edge_bins": int(len(edge))}
            return False
        line, inlier = robust_line(edge)
        extent = float(np.ptp(edge[inlier, 0])) if inlier.any() else 0.0
        if inlier.sum() < MIN_INLIERS or extent < MIN_EXTENT:
            self.last_fit = {"edge_bins": int(len(edge)), "edge_inliers": int(inlier.sum()), "extent_m": extent}
            return False
        slope, offset = float(line[0]), float(line[1])
        if edge_name == "far":  # y = SEGMENT_WIDTH - (slope x + offset): the wall frame's line is y = -slope x - offset
            slope, offset = -slope, -offset
        angle = float(np.arctan(slope))
        # the wall frame turned by angle and shifted across by the line's offset at x = 0
        correction = planar_transform(0.0, offset, 0.0, angle)
        shift_along = 0.0
        end_seen = None
        if end is not None:
            Ci = np.linalg.inv(correction)
            r = (Ci[:2, :2] @ q_all.T).T + Ci[:2, 3]
            end_seen = end_position(r, end, end_window)
            if end_seen is not None:
                shift_along = end_seen - end
        correction = correction @ planar_transform(shift_along, 0.0, 0.0, 0.0)
        self.T_odom_wall = self.T_odom_wall @ correction
        self.surveys += 1
        self.last_fit = {"edge": edge_name, "edge_bins": int(len(edge)), "edge_inliers": int(inlier.sum()), "angle_rad": angle,
                         "offset_m": offset, "end_seen": end_seen, "shift_along_m": shift_along,
                         "yaw_rad": planar_yaw(self.T_odom_wall)}
        return True

    def slot_in_odom(self, T_wall_slot: npt.ArrayLike) -> npt.NDArray[np.float64]:
        return self.T_odom_wall @ np.asarray(T_wall_slot, dtype=np.float64)


NEIGHBOUR_MIN_POINTS = 40   # points within END_BAND of the facing end: fewer and it is not used
END_BAND = 0.03             # m: the facing end's points, this near the extreme one
END_PERCENTILE = 98.0       # of the points' x along: the facing end (the extreme one is noise)


def neighbour_points(frame: CameraFrame, camera: brickfit.CameraIntrinsics, brick: brickfit.Brick,
                     hide: Optional[npt.ArrayLike] = None) -> npt.NDArray[np.float64]:
    """The points of ``brick``'s colour in ``frame`` (its largest component, the border eroded
    as the tracker does), in the odometry frame; with ``hide`` (pixel corners, (N, 2): the
    held brick's outline, :func:`held_outline`) the convex hull of those pixels is left out
    first. Without it a held brick of the neighbour's colour, nearer the camera and larger in
    the image, was the component taken: a red neighbour's end was "seen" 0.68 m off in every
    frame of three surveys (build seed 7; the truth 0.41 m)."""
    rgb = frame.rgb
    if hide is not None:
        rgb = rgb.copy()
        cv2.fillConvexPoly(rgb, cv2.convexHull(np.round(np.asarray(hide, dtype=np.float64)).astype(np.int32)),
                           (0, 0, 0))
    seg = segment(rgb, brick, frame.depth, camera, max_points=0)
    if not seg.found or len(seg.points) == 0:
        return np.zeros((0, 3))
    pts = np.asarray(seg.points, dtype=np.float64)
    return transform_points(frame.T_odom_camera, pts[np.all(np.isfinite(pts), axis=1)])


def held_outline(T_camera_brick: npt.ArrayLike, size: tuple[float, float, float], camera: brickfit.CameraIntrinsics,
                 margin: float = 0.02) -> Optional[npt.NDArray[np.float64]]:
    """The pixels of a held brick's box corners (``size``: length, width, height; ``margin``
    m added on every side) seen from the camera (``T_camera_brick``), for
    :func:`neighbour_points`'s ``hide``; None when a corner lies behind the camera or within
    5 cm of it (the box's outline is then not its corners' hull)."""
    half = np.asarray(size, dtype=np.float64) / 2 + margin
    corners = np.array([[sx * half[0], sy * half[1], sz * half[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    p = transform_points(np.asarray(T_camera_brick, dtype=np.float64), corners)
    if np.any(p[:, 2] < 0.05):
        return None
    return np.column_stack([camera.fx * p[:, 0] / p[:, 2] + camera.cx, camera.fy * p[:, 1] / p[:, 2] + camera.cy])


def neighbour_shift(points_odom: npt.ArrayLike, T_odom_wall: npt.ArrayLike, T_wall_neighbour: npt.ArrayLike,
                    length: float, side: int, height: float = 0.2, reach: float = 0.15) -> Optional[float]:
    """How far along the segment (m, wall frame x) a laid brick's end facing the next slot
    lies from where the wall estimate puts it: the brick's slot ``T_wall_neighbour`` (its
    centre), its ``length`` and ``height``, the facing end on ``side`` (+1: its larger x). From
    its points (odometry frame) over its footprint (across within 0.12 m of its slot, from 1 cm
    above its bottom to 5 cm above its top, along within
    ``reach`` beyond its ends): the facing end is their END_PERCENTILE along. None when fewer than
    NEIGHBOUR_MIN_POINTS lie within END_BAND of it, or when it lies within END_BAND of the
    window's edge (the brick cut by the window). The next brick is placed relative to it
    where the segment's end cannot be seen (a blue brick held)."""
    p = np.asarray(points_odom, dtype=np.float64).reshape(-1, 3)
    if len(p) == 0:
        return None
    T_wall_odom = np.linalg.inv(np.asarray(T_odom_wall, dtype=np.float64))
    q = p @ T_wall_odom[:3, :3].T + T_wall_odom[:3, 3]
    slot = np.asarray(T_wall_neighbour, dtype=np.float64)[:3, 3]
    keep = ((np.abs(q[:, 1] - slot[1]) < 0.12) & (q[:, 2] > slot[2] - height / 2 + 0.01)
            & (q[:, 2] < slot[2] + height / 2 + 0.05)
            & (np.abs(q[:, 0] - slot[0]) < length / 2 + reach))
    x = side * q[keep, 0]
    if len(x) < NEIGHBOUR_MIN_POINTS:
        return None
    end = float(np.percentile(x, END_PERCENTILE))
    if int(np.sum(x > end - END_BAND)) < NEIGHBOUR_MIN_POINTS:
        return None
    if side * slot[0] + length / 2 + reach - end < END_BAND:
        return None  # at the window's edge: the brick goes on beyond it, its end unseen
    return side * (end - (side * slot[0] + length / 2))
