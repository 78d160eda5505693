"""The strategy's view of one brick picked out of a stockpile: every brick of the target's
colour tracked with its identity (:class:`brickfit.MultiTracker`), one of them chosen and
followed by its id.

The thesis's tracker follows the largest component of one colour; in a stockpile the touching
bricks of a row are one component, and its pose would be no brick's. Here the multi-brick
tracker (of every colour: the other rows settle a row's direction) splits them, and the
estimator chooses **the nearest free brick**: a valid track of the colour with no other track
on it (a brick whose top is covered cannot be gripped), in the highest layer, nearest to the
camera, and where there is one, none with a higher brick standing beside it. It holds to
that id; it chooses again when the chosen track has not been valid for ``lost_timeout`` (lost,
or seen but not trusted while further than NEAR_RANGE), when another brick is seen on top of
it, or after :meth:`restart`. What it offers the strategy is
:class:`~brickfit.strategy.perception.BrickEstimator`'s: ``T_odom_brick``, ``converged``,
``lost``, ``grasp_point``.
"""

from __future__ import annotations

from typing import Optional

import numpy as np
import numpy.typing as npt

import brickfit
from brickfit.geometry import along_across
from brickfit.strategy.config import StrategyConfig
from brickfit.strategy.interface import CameraFrame
from brickfit.strategy.perception import BrickEstimator

SWITCH_DISTANCE = 1.2  # m, camera to the chosen brick (ground plane): closer, the choice holds
SWITCH_MARGIN = 0.1    # m nearer, for a brick of the same layer to take over
LAYER_STEP = 0.5       # of a brick's height: centres this much higher are a higher layer
# m, camera to the chosen brick's centre: nearer, the depth sensor (no data within 0.5 m) sees
# only the far part of it and its neighbours, and a track's pose there can jump by a brick
# (measured: 20 cm, red seed 89); the reach goes on from the last pose taken farther out, as
# the thesis's tracker gives none that near either.
FREEZE_RANGE = 0.65
# m: nearer than NEAR_RANGE the camera sees the chosen brick in part (its neighbours fill the
# view); a pose there that lies more than MAX_JUMP (ground plane) from the last one taken of
# the same track is not taken (a brick of the pile does not move while the robot comes; seed
# 89's track jumped 18 cm at 0.65 m on an occluded view). Farther out every valid pose is taken.
NEAR_RANGE = 1.0
MAX_JUMP = 0.05


def lies_on(T_world_above: npt.NDArray[np.float64], T_world_below: npt.NDArray[np.float64],
            below: brickfit.Brick) -> bool:
    """Whether a brick at ``T_world_above`` lies on the brick ``below`` at ``T_world_below``:
    its centre higher by more than half that brick's height and, in the ground plane, within
    its footprint (half its length and half its width, in its own axes)."""
    along, across = _along_across(T_world_below, T_world_above[:2, 3])
    return bool(T_world_above[2, 3] - T_world_below[2, 3] > 0.5 * below.height
                and along < 0.5 * below.length and across < 0.5 * below.width)


def _axis(T_world_brick: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The brick's length direction on the ground (unit)."""
    return T_world_brick[:2, 0] / max(float(np.linalg.norm(T_world_brick[:2, 0])), 1e-9)


def _along_across(T_world_brick: npt.NDArray[np.float64], xy: npt.NDArray[np.float64]) -> tuple[float, float]:
    """How far ``xy`` (ground plane) lies from the brick's centre along its length and across it."""
    along, across = along_across(T_world_brick[:2, 3], T_world_brick[:2, 0], xy)
    return abs(along), abs(across)


def preferred(poses: list[npt.NDArray[np.float64]], xy: npt.ArrayLike, brick: brickfit.Brick) -> int:
    """Of free bricks' poses (T_world_brick), the index of the one to take: the highest layer's
    (centres within LAYER_STEP of a brick's height of the highest), and of those the nearest to
    ``xy`` in the ground plane."""
    top = max(float(T[2, 3]) for T in poses)
    p = np.asarray(xy, dtype=np.float64)[:2]
    candidates = [k for k, T in enumerate(poses) if T[2, 3] > top - LAYER_STEP * brick.height]
    return min(candidates, key=lambda k: float(np.linalg.norm(poses[k][:2, 3] - p)))


BESIDE_MARGIN = 0.05  # m: a higher brick's footprint this near a brick's is beside it


def beside_higher(track: brickfit.Track, others: list[brickfit.Track], sizes: dict[str, brickfit.Brick]) -> bool:
    """Whether a brick of a higher layer (centre higher by half a height) stands beside
    ``track``: its footprint within BESIDE_MARGIN of the track's. Lifting a brick that touches
    a stacked one drags that one up with it (the second layer's green brick moved 2-5 cm in
    four of 100 green trials that took the brick beside its support)."""
    me = sizes[track.colour]
    axis = _axis(track.T_world_brick)
    for o in others:
        if o.id == track.id or o.T_world_brick[2, 3] <= track.T_world_brick[2, 3] + 0.5 * me.height:
            continue
        b = sizes[o.colour]
        along, across = _along_across(track.T_world_brick, o.T_world_brick[:2, 3])
        c = abs(float(_axis(o.T_world_brick) @ axis))
        s = float(np.sqrt(max(0.0, 1.0 - c * c)))
        half_along = 0.5 * (c * b.length + s * b.width)   # the other's footprint along the track's axes
        half_across = 0.5 * (s * b.length + c * b.width)
        if (along < 0.5 * me.length + half_along + BESIDE_MARGIN
                and across < 0.5 * me.width + half_across + BESIDE_MARGIN):
            return True
    return False


def covered(track: brickfit.Track, others: list[brickfit.Track], brick: brickfit.Brick) -> bool:
    """Whether another of the tracks lies on ``track`` (:func:`lies_on`)."""
    return any(o.id != track.id and lies_on(o.T_world_brick, track.T_world_brick, brick) for o in others)


class PileEstimator(BrickEstimator):
    """Tracks every brick of ``brick``'s colour and follows the chosen one (module docstring).
    ``target_id``: the chosen track's id (None before a choice); ``choices``: how many times a
    target was chosen (1 when the first choice held to the end)."""

    def __init__(self, camera: brickfit.CameraIntrinsics, brick: brickfit.Brick, config: StrategyConfig) -> None:
        super().__init__(camera, brick, config)
        self.brick = brick
        self.target_id: Optional[int] = None
        self.choices = 0
        self.tracks: list[brickfit.Track] = []
        self._target_last_seen = -np.inf
        self._taken_id: Optional[int] = None  # the track the last pose taken came from
        # (centre xy, radius) in the odometry frame: only bricks within it are chosen (None: any);
        # a wall build sets it to the pile's prior, so that a brick already laid is not taken
        self.region: Optional[tuple[npt.NDArray[np.float64], float]] = None
        self.sizes = {b.name: b for b in self.tracker.bricks}  # every tracked colour's brick, by name

    def make_tracker(self, camera: brickfit.CameraIntrinsics, brick: brickfit.Brick) -> brickfit.MultiTracker:
        # every colour, not only the target's: a stockpile's rows lie parallel, and the other
        # colours' rows settle the direction of a row whose own footprint cannot (three green
        # bricks side by side make a 0.6 m square, tiled as well either way: its tracks were
        # seldom valid, and green seeds 42 and 84 timed out in the search); a brick of another
        # colour lying on the target covers it too
        bricks = [brick if c == brick.name else brickfit.Brick.mbzirc(c) for c in brickfit.COLOURS]
        if brick.name not in brickfit.COLOURS:
            bricks.insert(0, brick)
        return brickfit.MultiTracker(camera, bricks=bricks)

    def update(self, frame: Optional[CameraFrame], time: float) -> None:
        if frame is None or not self.running:
            return
        self.tracks = tracks = self.tracker.update(frame.rgb, frame.depth, frame.T_odom_camera, frame.stamp)
        self.tracker_s.append(float(sum(self.tracker.times.values())))
        mine = next((t for t in tracks if t.id == self.target_id), None)
        if mine is not None and covered(mine, tracks, self.brick):
            mine = None  # a brick lies on it: not the one to grip
            self._unchoose()
        # not valid for lost_timeout: another brick is chosen, when the chosen track is lost or
        # still further than NEAR_RANGE (a chosen track kept in view but never valid again held
        # the robot in the search for good: green seeds 16 and 20, the middle brick of a row of
        # three); nearer, partial views are expected and the choice holds
        far = mine is None or float(np.linalg.norm(mine.T_world_brick[:3, 3] - frame.T_odom_camera[:3, 3])) > NEAR_RANGE
        if self.target_id is not None and far and time - self._target_last_seen > self.cfg.lost_timeout:
            mine = None
            self._unchoose()
        camera_xy = frame.T_odom_camera[:2, 3]
        if self.target_id is None:
            mine = self._choose(tracks, camera_xy)
        elif mine is not None and np.linalg.norm(mine.T_world_brick[:2, 3] - camera_xy) > SWITCH_DISTANCE:
            mine = self._better(mine, tracks, camera_xy)
        elif mine is not None and far:
            # a higher brick seen beside the chosen one after the choice (its track is born a
            # few frames later): another without one is taken while the camera is not yet near
            # (green seed 32 took the brick beside the stack, chosen at its third frame)
            best = self._best_free(tracks, camera_xy)
            if best is not None and best.id != mine.id and self._clear_over(mine, best, tracks):
                mine = self._adopt(best)
        valid = mine is not None and mine.valid
        if valid and self.T_odom_brick is not None:
            near = float(np.linalg.norm(mine.T_world_brick[:3, 3] - frame.T_odom_camera[:3, 3]))
            jump = float(np.linalg.norm(mine.T_world_brick[:2, 3] - self.T_odom_brick[:2, 3]))
            if near < FREEZE_RANGE or (near < NEAR_RANGE and mine.id == self._taken_id and jump > MAX_JUMP):
                valid = False  # too near to trust: the last pose stands
        self.valid.append(valid)
        if mine is not None and mine.valid:
            self._target_last_seen = time
        if valid:
            self._taken_id = mine.id
            self.T_odom_brick = mine.T_world_brick.copy()
            self.last_valid_t = time
            self.recent.append((*self.T_odom_brick[:2, 3], self.yaw()))

    def _best_free(self, tracks: list[brickfit.Track], camera_xy: npt.NDArray[np.float64]) -> Optional[brickfit.Track]:
        """Of the valid tracks of the target's colour no other lies on, the one the rule takes
        (:func:`preferred`), among those with no higher brick beside them (:func:`beside_higher`)
        when there are any."""
        free = [t for t in tracks if t.colour == self.brick.name and t.valid and not covered(t, tracks, self.brick)
                and self.in_region(t)]
        clear = [t for t in free if not beside_higher(t, tracks, self.sizes)]
        pool = clear or free
        return pool[preferred([t.T_world_brick for t in pool], camera_xy, self.brick)] if pool else None

    def in_region(self, track: brickfit.Track) -> bool:
        if self.region is None:
            return True
        centre, radius = self.region
        return bool(np.linalg.norm(track.T_world_brick[:2, 3] - centre) <= radius)

    def _adopt(self, track: brickfit.Track) -> brickfit.Track:
        self.target_id = track.id
        self.choices += 1
        self.recent.clear()
        return track

    def _choose(self, tracks: list[brickfit.Track], camera_xy: npt.NDArray[np.float64]) -> Optional[brickfit.Track]:
        best = self._best_free(tracks, camera_xy)
        return None if best is None else self._adopt(best)

    def _better(self, mine: brickfit.Track, tracks: list[brickfit.Track],
                camera_xy: npt.NDArray[np.float64]) -> brickfit.Track:
        """The chosen track, or a better one by the rule: higher by a layer, or of the same
        layer and nearer by more than SWITCH_MARGIN."""
        best = self._best_free(tracks, camera_xy)
        if best is None or best.id == mine.id:
            return mine
        step = LAYER_STEP * self.brick.height
        higher = best.T_world_brick[2, 3] > mine.T_world_brick[2, 3] + step
        # (not to a lower brick: the chosen one, invalid this frame, is not among the free)
        nearer = (best.T_world_brick[2, 3] >= mine.T_world_brick[2, 3] - step
                  and np.linalg.norm(mine.T_world_brick[:2, 3] - camera_xy)
                  - np.linalg.norm(best.T_world_brick[:2, 3] - camera_xy) > SWITCH_MARGIN)
        return self._adopt(best) if higher or nearer or self._clear_over(mine, best, tracks) else mine

    def _clear_over(self, mine: brickfit.Track, best: brickfit.Track, tracks: list[brickfit.Track]) -> bool:
        """Whether ``best`` has no higher brick beside it and ``mine`` has (:func:`beside_higher`)."""
        return beside_higher(mine, tracks, self.sizes) and not beside_higher(best, tracks, self.sizes)

    def _unchoose(self) -> None:
        self.target_id = None
        self.recent.clear()
        self._target_last_seen = -np.inf

    def restart(self) -> None:
        """Forgets every track and the choice (the pile may have moved): the next frames choose
        again. The last pose stays as the place to look."""
        super().restart()
        self._unchoose()
        self._taken_id = None  # the ids start again: none is the last pose's
        self.reinitialisations += 1

    def mask(self) -> Optional[npt.NDArray[np.bool_]]:
        """No single mask: the multi-brick tracker's detections are drawn by their boxes."""
        return None

    def scene_points(self) -> npt.NDArray[np.float64]:
        """The points the detector back-projected this frame, every component of the colour
        (camera frame): for the view."""
        pts = self.tracker.detector.points_camera
        return np.concatenate(pts).astype(np.float64) if pts else np.zeros((0, 3))
